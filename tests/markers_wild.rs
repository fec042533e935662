//! Any lab's markers (issue 25): real trials relabelled as other labs write them, and written in
//! other file layouts, give the same model as the original: every centre within 1 mm in every
//! frame. Labels are read by their parts (`model::grammar`), TRC headers with runs of tabs as
//! OpenSim reads them, subject heights in the file's units.

mod common;

use std::path::PathBuf;

use common::{data, C3dSpec, Value};
use locoproof::io::{self, OpenOptions};
use locoproof::model::landmarks::{self, LabelClass};
use locoproof::model::pipeline::{self, Model, ModelOptions};
use locoproof::trial::{Side, Trial};

fn open(path: &std::path::Path) -> Trial {
    io::open(path, &OpenOptions::default()).unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("locoproof-markers-wild-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Every centre of `a` is in `b`, within 1 mm in every frame (missing in both where missing).
fn same_centres(a: &Model, b: &Model, what: &str) {
    assert_eq!(a.centres.frames, b.centres.frames, "{what}: frames");
    assert!(!a.centres.names.is_empty(), "{what}: no centres");
    let mut compared = 0usize;
    for name in &a.centres.names {
        let (ta, tb) = (
            a.centres.trajectory(name).unwrap(),
            b.centres
                .trajectory(name)
                .unwrap_or_else(|| panic!("{what}: centre {name} missing")),
        );
        for (f, (pa, pb)) in ta.iter().zip(tb).enumerate() {
            if pa.is_nan() || pb.is_nan() {
                assert_eq!(pa.is_nan(), pb.is_nan(), "{what}: {name} frame {f}");
                continue;
            }
            assert!(
                pa.distance(*pb) < 1e-3,
                "{what}: {name} frame {f}: {pa} vs {pb}"
            );
            compared += 1;
        }
    }
    assert!(
        compared > a.centres.frames,
        "{what}: {compared} samples compared"
    );
    assert_eq!(
        a.centres.names.len(),
        b.centres.names.len(),
        "{what}: centres"
    );
}

fn build(t: &Trial) -> Model {
    pipeline::build(t, &ModelOptions::default()).unwrap()
}

/// The trial with its labels renamed by `f` (None: kept), written to a C3D file by locoproof's
/// points writer and read back.
fn relabelled_c3d(t: &Trial, name: &str, f: impl Fn(&str) -> Option<String>) -> Trial {
    let mut r = t.clone();
    let mut renamed = 0;
    for l in &mut r.markers.labels {
        if let Some(n) = f(l) {
            *l = n;
            renamed += 1;
        }
    }
    assert!(renamed >= 2, "{name}: nothing renamed");
    let path = scratch(name);
    let mut bytes = Vec::new();
    io::c3d::write_points(&r, &mut bytes).unwrap();
    std::fs::write(&path, bytes).unwrap();
    open(&path)
}

fn role_of(label: &str) -> (String, Side) {
    match landmarks::classify(label) {
        LabelClass::Landmark { role, side, .. } => (role, side),
        c => panic!("{label}: {c:?}"),
    }
}

/// walking2's epicondyle markers (`RLFC`, `RMFC`) as lateral/medial epicondyles (`RLEPI`,
/// `RMEPI`) and as Vicon's cluster-calibration knee labels (`RKNL`, `RKNM`): the same knees.
#[test]
fn epicondyle_and_knee_spellings_of_walking2() {
    let t = open(&data("walking2.c3d"));
    let original = build(&t);
    for (name, lat, med) in [("epi.c3d", "LEPI", "MEPI"), ("knl.c3d", "KNL", "KNM")] {
        let r = relabelled_c3d(&t, name, |l| {
            let (side, rest) = l.split_at(1);
            match rest {
                "LFC" => Some(format!("{side}{lat}")),
                "MFC" => Some(format!("{side}{med}")),
                _ => None,
            }
        });
        assert_eq!(
            role_of(&format!("R{lat}")),
            ("knee_lat".into(), Side::Right)
        );
        assert_eq!(role_of(&format!("L{med}")), ("knee_med".into(), Side::Left));
        let m = build(&r);
        assert!(
            m.found
                .as_ref()
                .unwrap()
                .labels
                .iter()
                .any(|f| f.label == format!("L{lat}") && f.how.contains("its parts")),
            "{name}: how"
        );
        same_centres(&original, &m, name);
    }
}

/// Helen Hayes toes dotted (`R.TO`), and every label of the trial behind a subject prefix
/// (`Sub01:R.TO`, `Sub01:RASI`): the same model as TYPE-2a's own labels.
#[test]
fn dotted_toes_and_subject_prefixes_of_a_helen_hayes_trial() {
    let t = open(&data("corpus/sample_10__TYPE-2a.c3d"));
    let original = build(&t);
    let dotted = |l: &str| match l {
        "RTOE" => Some("R.TO".to_string()),
        "LTOE" => Some("L.TO".to_string()),
        _ => None,
    };
    let r = relabelled_c3d(&t, "dotted.c3d", dotted);
    assert_eq!(role_of("R.TO"), ("toe".into(), Side::Right));
    same_centres(&original, &build(&r), "dotted toes");
    let p = relabelled_c3d(&t, "prefixed.c3d", |l| {
        Some(format!(
            "Sub01:{}",
            dotted(l).unwrap_or_else(|| l.to_string())
        ))
    });
    same_centres(&original, &build(&p), "subject prefix");
}

/// A refusal lists every label it saw and why each did not fit, and the roles missing with
/// their nearest candidates.
#[test]
fn a_refusal_says_why_each_label_fits_no_role() {
    let mut t = open(&data("walking2.c3d"));
    for l in &mut t.markers.labels {
        if l.ends_with("LFC") || l.ends_with("MFC") || l.ends_with("KJC") {
            *l = if l.starts_with('L') {
                "LKNEX".to_string()
            } else {
                "RKAX".to_string()
            };
        }
    }
    let e = pipeline::build(&t, &ModelOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("right leg: knee"), "{e}");
    // A label that begins as a knee's spelling is the nearest candidate for the missing knee.
    assert!(e.contains("a lateral marker) (nearest: LKNEX)"), "{e}");
    assert!(e.contains("labels seen:"), "{e}");
    assert!(
        e.contains("RKAX (as right 'kax' is no spelling and no word of the vocabulary)"),
        "{e}"
    );
    assert!(
        e.contains("RASI (asis right: right + the table's spelling 'asi')"),
        "{e}"
    );
    assert!(e.contains("RTH1 ("), "{e}");
}

/// subject01's TRC with its header keys and values separated by runs of tabs and padded with
/// spaces, as OpenSim's own example files are written. OpenSim 4.6 (`pip install opensim`,
/// `opensim.TimeSeriesTableVec3` on this very layout, made by the same rewrite in Python) reads
/// 151 rows and 41 markers, DataRate 60.00, Units mm, R.ASIS at row 0 (617.24762, 1055.27502,
/// 170.78198), L.Toe.Tip at row 150 (1052.89832, 115.34981, -40.74834), time 0 to 2.5 s. Our
/// reader reads the same and the model is the original's.
#[test]
fn trc_header_with_runs_of_tabs_reads_as_opensim_reads_it() {
    let src = data("subject01_walk1.trc");
    let text = std::fs::read_to_string(&src).unwrap();
    let mut lines: Vec<String> = text.split('\n').map(str::to_string).collect();
    lines[1] = lines[1].split('\t').collect::<Vec<_>>().join("\t\t");
    lines[2] = lines[2]
        .split('\t')
        .map(|v| format!("  {} ", v.trim()))
        .collect::<Vec<_>>()
        .join("\t\t\t");
    let path = scratch("tabs.trc");
    std::fs::write(&path, lines.join("\n")).unwrap();
    let t = open(&path);
    assert_eq!(t.frames(), 151);
    assert_eq!(t.markers.count(), 41);
    assert_eq!(t.point_rate_hz, 60.0);
    let mm = |x: f64, y: f64, z: f64| glam::DVec3::new(x, y, z) / 1000.0;
    let asis = t.markers.find("R.ASIS").unwrap();
    assert!(
        t.markers
            .at(0, asis)
            .distance(mm(617.24762, 1055.27502, 170.78198))
            < 1e-9
    );
    let toe = t.markers.find("L.Toe.Tip").unwrap();
    assert!(
        t.markers
            .at(150, toe)
            .distance(mm(1052.89832, 115.34981, -40.74834))
            < 1e-9
    );
    assert!((t.first_frame_time_s + 150.0 / t.point_rate_hz - 2.5).abs() < 1e-9);
    same_centres(&build(&open(&src)), &build(&t), "tabs TRC");
}

fn walking2_spec(extra: Vec<(&'static str, &'static str, Value)>) -> C3dSpec {
    let t = open(&data("walking2.c3d"));
    let m = &t.markers;
    C3dSpec {
        rate_hz: t.point_rate_hz as f32,
        first_frame: 1,
        labels: m.labels.clone(),
        points: (0..m.frames)
            .map(|f| {
                (0..m.count())
                    .map(|k| {
                        let p = m.at(f, k) * 1000.0;
                        [p.x as f32, p.y as f32, p.z as f32]
                    })
                    .collect()
            })
            .collect(),
        analog_per_frame: 0,
        analog: Vec::new(),
        integer: false,
        point_scale: -1.0,
        extra,
    }
}

fn height_file(name: &str, extra: Vec<(&'static str, &'static str, Value)>) -> Trial {
    let path = scratch(name);
    std::fs::write(&path, common::write(&walking2_spec(extra))).unwrap();
    open(&path)
}

/// A subject's height stored in centimetres, in millimetres, in metres with its unit stated,
/// gives the same height and the same model; a value no person has is a warning naming it,
/// and the height is estimated.
#[test]
fn subject_height_in_the_files_units() {
    let h = |v: f32| ("PROCESSING", "Height", Value::Floats(vec![v], vec![]));
    let cm = height_file("cm.c3d", vec![h(172.0)]);
    assert_eq!(cm.subject.height_m, Some(1.72), "{:?}", cm.warnings);
    let mm = height_file("mm.c3d", vec![h(1720.0)]);
    assert_eq!(mm.subject.height_m, Some(1.72));
    let units = |u: &str| {
        (
            "PROCESSING",
            "Height_UNITS",
            Value::Chars(vec![u.to_string()]),
        )
    };
    // 25 mm, 25 cm or 25 m: no person's height; the height is estimated.
    let stated = height_file("stated.c3d", vec![h(25.0), units("mm")]);
    assert_eq!(stated.subject.height_m, None);
    assert!(
        stated
            .warnings
            .iter()
            .any(|w| w.contains("PROCESSING:HEIGHT is 25 mm") && w.contains("estimated")),
        "{:?}",
        stated.warnings
    );
    // A height in metres beside a unit that says mm (c3d.org's sample01 is written so): read
    // by its size, said.
    let overruled = height_file("overruled.c3d", vec![h(1.72), units("mm")]);
    assert!((overruled.subject.height_m.unwrap() - 1.72).abs() < 1e-6);
    assert!(
        overruled
            .warnings
            .iter()
            .any(|w| w.contains("the file says mm") && w.contains("read as m")),
        "{:?}",
        overruled.warnings
    );
    let (a, b) = (build(&cm), build(&mm));
    assert!((a.body.height_m - 1.72).abs() < 1e-6 && (b.body.height_m - 1.72).abs() < 1e-6);
    same_centres(&a, &b, "height in cm");
    let est = build(&stated);
    assert!(est.body.height_m > 1.0, "estimated {}", est.body.height_m);
    let mass = |v: f32| ("PROCESSING", "Bodymass", Value::Floats(vec![v], vec![]));
    let bad = height_file("mass.c3d", vec![mass(700.0), h(1720.0)]);
    assert_eq!(bad.subject.mass_kg, None);
    assert!(bad
        .warnings
        .iter()
        .any(|w| w.contains("is 700") && w.contains("mass")));
}
