//! Any lab's markers (issue 25), the layouts of its "Done when": real trials of two labs
//! (walking2, thigh and shank clusters with epicondyles and malleoli; c3d.org's TYPE-2a, a Helen
//! Hayes set) written again with their labels dotted (`R.KNE`), abbreviated by anatomy
//! (`R_KneLat`), behind a subject prefix (`Sub01:RKNE`), and as a TRC whose header runs tabs:
//! each gives the original's model, every centre within 1 mm in every frame. And the geometry
//! fallback: the same trials with their foot and knee labels replaced by `M01`, `M02` … find the
//! toe, heel and epicondyles from the trajectories, on the markers the original labels named so.

mod common;

use std::path::PathBuf;

use common::data;
use glam::DVec3;
use locoproof::io::{self, OpenOptions};
use locoproof::model::landmarks::{self, LabelClass};
use locoproof::model::pipeline::{self, Model, ModelOptions};
use locoproof::trial::{Axis, Side, Trial};

fn open(path: &std::path::Path) -> Trial {
    io::open(path, &OpenOptions::default()).unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("locoproof-markers-layouts-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn build(t: &Trial) -> Model {
    pipeline::build(t, &ModelOptions::default()).unwrap()
}

/// Every centre of `a` is in `b`, within 1 mm in every frame (missing in both where missing).
fn same_centres(a: &Model, b: &Model, what: &str) {
    same_centres_in(a, b, what, |p| p)
}

/// The same, `a`'s centres carried into `b`'s lab axes by `to_b`.
fn same_centres_in(a: &Model, b: &Model, what: &str, to_b: impl Fn(DVec3) -> DVec3) {
    assert_eq!(a.centres.frames, b.centres.frames, "{what}: frames");
    assert_eq!(a.centres.names, b.centres.names, "{what}: centres");
    let mut compared = 0usize;
    for name in &a.centres.names {
        let (ta, tb) = (
            a.centres.trajectory(name).unwrap(),
            b.centres.trajectory(name).unwrap(),
        );
        for (f, (pa, pb)) in ta.iter().zip(tb).enumerate() {
            if pa.is_nan() || pb.is_nan() {
                assert_eq!(pa.is_nan(), pb.is_nan(), "{what}: {name} frame {f}");
                continue;
            }
            assert!(
                to_b(*pa).distance(*pb) < 1e-3,
                "{what}: {name} frame {f}: {pa} vs {pb}"
            );
            compared += 1;
        }
    }
    assert!(
        compared > a.centres.frames,
        "{what}: {compared} samples compared"
    );
}

/// The role and side a label plays.
fn role_of(label: &str) -> Option<(String, Side)> {
    match landmarks::classify(label) {
        LabelClass::Landmark { role, side, .. } => Some((role, side)),
        _ => None,
    }
}

/// The trial with its labels renamed by `f` (None: kept), written by locoproof's C3D points
/// writer and read back.
fn relabelled(t: &Trial, name: &str, mut f: impl FnMut(&str) -> Option<String>) -> Trial {
    let mut r = t.clone();
    let mut renamed = 0;
    for l in &mut r.markers.labels {
        if let Some(n) = f(l) {
            *l = n;
            renamed += 1;
        }
    }
    assert!(renamed >= 4, "{name}: {renamed} renamed");
    let path = scratch(name);
    let mut bytes = Vec::new();
    io::c3d::write_points(&r, &mut bytes).unwrap();
    std::fs::write(&path, bytes).unwrap();
    open(&path)
}

/// `RKNE` → `R.KNE`: a dot after the side letter of every sided landmark.
fn dotted(label: &str) -> Option<String> {
    let (_, side) = role_of(label)?;
    let first = label.chars().next()?.to_ascii_uppercase();
    let sided = matches!((side, first), (Side::Right, 'R') | (Side::Left, 'L'));
    (sided && label.len() > 2).then(|| format!("{first}.{}", &label[1..]))
}

/// A landmark written with anatomy's abbreviations (the grammar's words cut to two letters or
/// more): `R_KneLat`, `L_AnkMed`, `R_Calcan`, `L_To`.
fn abbreviated(label: &str) -> Option<String> {
    let (role, side) = role_of(label)?;
    let s = match side {
        Side::Right => "R",
        Side::Left => "L",
        Side::General => return None,
    };
    let body = match role.as_str() {
        "knee_lat" => "KneLat",
        "knee_med" => "KneMed",
        "ankle_lat" => "AnkLat",
        "ankle_med" => "AnkMed",
        "heel" => "Calcan",
        "toe" => "To",
        _ => return None,
    };
    Some(format!("{s}_{body}"))
}

/// The trial written as a TRC (locoproof's writer), then its header's keys and values
/// separated by runs of tabs and padded with spaces, as OpenSim's example files are (OpenSim
/// 4.6 reads that layout: `markers_wild::trc_header_with_runs_of_tabs_reads_as_opensim_reads_it`).
fn tabbed_trc(t: &Trial, name: &str) -> Trial {
    let text = io::trc::write(t);
    let mut lines: Vec<String> = text.split('\n').map(str::to_string).collect();
    lines[1] = lines[1].split('\t').collect::<Vec<_>>().join("\t\t");
    lines[2] = lines[2]
        .split('\t')
        .map(|v| format!("  {} ", v.trim()))
        .collect::<Vec<_>>()
        .join("\t\t\t");
    let path = scratch(name);
    std::fs::write(&path, lines.join("\n")).unwrap();
    open(&path)
}

/// Each layout of each lab's trial gives the original's model (in-sample is not a concern:
/// the bound, 1 mm, is the issue's, and the same markers are read).
#[test]
fn every_layout_of_two_labs_gives_the_same_model() {
    for file in ["walking2.c3d", "corpus/sample_10__TYPE-2a.c3d"] {
        let t = open(&data(file));
        let original = build(&t);
        let what = |l: &str| format!("{file} {l}");
        let d = build(&relabelled(&t, "dotted.c3d", dotted));
        same_centres(&original, &d, &what("dotted"));
        let a = relabelled(&t, "abbreviated.c3d", abbreviated);
        let am = build(&a);
        assert!(
            am.found
                .as_ref()
                .unwrap()
                .labels
                .iter()
                .any(|f| f.label.ends_with("_To") || f.label.ends_with("KneMed")),
            "{file}: abbreviated labels read"
        );
        same_centres(&original, &am, &what("abbreviated"));
        let p = build(&relabelled(&t, "prefixed.c3d", |l| {
            Some(format!("Sub01:{l}"))
        }));
        same_centres(&original, &p, &what("subject prefix"));
        let trc = tabbed_trc(&t, "tabs.trc");
        assert_eq!(trc.frames(), t.frames(), "{file}: TRC frames");
        // The TRC is written Y up, as OpenSim reads it: a Z-up trial turned −90° about x.
        let to_trc: fn(DVec3) -> DVec3 = match t.vertical_axis {
            Axis::Z => |p: DVec3| DVec3::new(p.x, p.z, -p.y),
            Axis::Y => |p: DVec3| p,
            other => panic!("{file}: {other:?} up"),
        };
        same_centres_in(
            &original,
            &build(&trc),
            &what("TRC with runs of tabs"),
            to_trc,
        );
    }
}

/// The labels of the roles `roles` (and the clusters) replaced by `M01`, `M02` …; the map from
/// each new label to the old.
fn numbered(t: &Trial, name: &str, roles: &[&str]) -> (Trial, Vec<(String, String)>) {
    let mut map = Vec::new();
    let r = relabelled(t, name, |l| {
        let (role, _) = role_of(l)?;
        if !roles.contains(&role.as_str()) {
            return None;
        }
        let n = format!("M{:02}", map.len() + 1);
        map.push((n.clone(), l.to_string()));
        Some(n)
    });
    (r, map)
}

/// walking2 with its epicondyles, knee centres, heels, metatarsal heads and thigh and shank
/// clusters numbered (`M01` …: 26 markers no label names), and TYPE-2a with its toes, heels and
/// thigh and shank wands numbered: the toe, heel and epicondyles found by the trajectories are
/// the markers the original labels named so (a toe among the toe and metatarsal markers), and
/// no cluster or wand marker plays a role. Every such role says "geometry" in its how.
#[test]
fn geometry_finds_toes_heels_and_epicondyles_of_relabelled_trials() {
    let cases: [(&str, &[&str], usize); 2] = [
        (
            "walking2.c3d",
            &[
                "knee_lat", "knee_med", "kjc", "heel", "mt1", "mt2", "thigh", "shank",
            ],
            8,
        ),
        (
            "corpus/sample_10__TYPE-2a.c3d",
            &["toe", "heel", "thigh", "shank"],
            4,
        ),
    ];
    for (file, roles, expected) in cases {
        let t = open(&data(file));
        let (r, map) = numbered(&t, "numbered.c3d", roles);
        let m = build(&r);
        let found = m.found.as_ref().unwrap();
        let by_geometry: Vec<_> = found
            .labels
            .iter()
            .filter(|f| f.how.starts_with("geometry"))
            .collect();
        assert_eq!(
            by_geometry.len(),
            expected,
            "{file}: {:?}",
            by_geometry
                .iter()
                .map(|f| (&f.label, &f.role))
                .collect::<Vec<_>>()
        );
        for f in by_geometry {
            let old = &map.iter().find(|(n, _)| *n == f.label).unwrap().1;
            let (old_role, old_side) = role_of(old).unwrap();
            assert_eq!(old_side, f.side, "{file}: {} ({old}) side", f.label);
            let ok = if f.role == "toe" {
                ["toe", "mt1", "mt2", "mt5"].contains(&old_role.as_str())
            } else {
                old_role == f.role
            };
            assert!(ok, "{file}: {} ({old}) found as {}", f.label, f.role);
        }
    }
}

/// One leg removed (every marker of the left leg below the pelvis, clusters too): a one-sided
/// set. The model keeps the right leg and both hips, every centre within 1 mm of the
/// original's; the left leg's centres are absent, and the notes say the set is one-sided.
#[test]
fn one_leg_removed_gives_the_remaining_sides_centres() {
    for file in ["walking2.c3d", "corpus/sample_10__TYPE-2a.c3d"] {
        let t = open(&data(file));
        let original = build(&t);
        let left_leg = |l: &str| {
            role_of(l).is_some_and(|(role, side)| {
                side == Side::Left
                    && !matches!(
                        role.as_str(),
                        "asis"
                            | "psis"
                            | "hjc"
                            | "shoulder"
                            | "elbow_lat"
                            | "elbow_med"
                            | "wrist"
                            | "head"
                            | "clavicle"
                    )
            })
        };
        let mut r = t.clone();
        let keep: Vec<usize> = (0..r.markers.count())
            .filter(|&k| !left_leg(&r.markers.labels[k]))
            .collect();
        assert!(keep.len() + 4 <= r.markers.count(), "{file}: removed");
        let mut m = locoproof::trial::Markers::new(
            keep.iter().map(|&k| r.markers.labels[k].clone()).collect(),
            r.markers.frames,
        );
        for f in 0..m.frames {
            for (j, &k) in keep.iter().enumerate() {
                m.set(f, j, r.markers.at(f, k));
            }
        }
        r.markers = m;
        let one = build(&r);
        assert!(
            one.notes.iter().any(|n| n.contains("one-sided set")),
            "{file}: {:?}",
            one.notes
        );
        for name in ["l_knee", "l_ankle", "l_toe"] {
            assert!(one.centres.index(name).is_none(), "{file}: {name}");
        }
        let mut compared = 0;
        for name in &one.centres.names {
            if name.starts_with("l_") && !name.starts_with("l_hip") {
                continue;
            }
            let (a, b) = (
                original.centres.trajectory(name).unwrap(),
                one.centres.trajectory(name).unwrap(),
            );
            for (f, (pa, pb)) in a.iter().zip(b).enumerate() {
                if pa.is_finite() && pb.is_finite() {
                    assert!(
                        pa.distance(*pb) < 1e-3,
                        "{file}: {name} frame {f}: {pa} vs {pb}"
                    );
                    compared += 1;
                }
            }
        }
        assert!(compared > t.frames(), "{file}: {compared} compared");
        one_sided_analysis(&r, file);
    }
}

/// The analysis of a one-sided trial: the observed (right) foot's events are there, the checks
/// that need both legs cannot judge (typed: `CheckId::needs_both_legs`), the observed leg's
/// bones are judged, and the verdict cannot judge.
fn one_sided_analysis(t: &Trial, file: &str) {
    use locoproof::dynamics::analysis::{self, AnalysisOptions};
    use locoproof::dynamics::verdict::{CheckId, Status, Verdict};
    let a = analysis::analyze(t, &AnalysisOptions::default()).unwrap();
    assert!(
        !a.events.right.heel_strike.is_empty(),
        "{file}: right events"
    );
    let v = &a.validation;
    for c in &v.checks {
        if c.id.needs_both_legs() {
            assert_eq!(c.status, Status::CannotJudge, "{file}: {}", c.id);
            assert!(
                c.value.is_none() && c.failing.is_empty() && c.frames.is_empty(),
                "{file}: {}",
                c.id
            );
        }
    }
    let bones = v
        .checks
        .iter()
        .find(|c| c.id == CheckId::BonesKeepTheirLength)
        .unwrap();
    assert!(bones.value.is_some(), "{file}: bones judged");
    assert_eq!(v.verdict, Verdict::CannotJudge, "{file}: {:?}", v.reasons);
}
