//! The biomechanical model on real trials: marker-set choice, static calibration, masses,
//! height estimate, and joint angles against OpenSim's inverse kinematics of the same trial.

mod common;

use common::data;

use locoproof::io::{self, mot, OpenOptions};
use locoproof::model::body::Source;
use locoproof::model::markerset::{self, CentreDef, MarkerSet};
use locoproof::model::pipeline::{self, ModelOptions};
use locoproof::trial::Trial;

fn open(name: &str) -> Trial {
    io::open(&data(name), &OpenOptions::default()).unwrap()
}

/// subject01 with its clusters calibrated on its own static trial (in-sample: the preset was
/// made on this subject).
fn subject01(mass: Option<f64>) -> pipeline::Model {
    subject01_with(mass, true)
}

fn subject01_with(mass: Option<f64>, calibrated: bool) -> pipeline::Model {
    let t = open("subject01_walk1.trc");
    let mut opts = ModelOptions::default();
    opts.subject.mass_kg = mass;
    if calibrated {
        opts.static_trial = Some(open("subject01_static.trc"));
    }
    pipeline::build(&t, &opts).unwrap()
}

/// The set comes from the trial's anatomy when its landmarks are enough (walking2's epicondyles
/// and malleoli), else from the preset that fits its labels (subject01's clusters); a BVH's
/// from its skeleton's joints (`model::rig`).
#[test]
fn sets_from_anatomy_or_from_a_fitting_preset() {
    assert_eq!(MarkerSet::presets().len(), markerset::PRESETS.len());
    let name = |f: &str| pipeline::choose_set(&open(f), None).unwrap().0.name;
    assert_eq!(name("walking2.c3d"), "anatomy");
    assert_eq!(name("subject01_walk1.trc"), "opensim-gait2354");
    assert_eq!(name("131_01.bvh"), "skeleton");
}

#[test]
fn a_refusal_names_the_missing_anatomy() {
    let mut t = open("subject01_walk1.trc");
    t.markers.labels = (0..t.markers.count()).map(|i| format!("M{i}")).collect();
    let e = pipeline::build(&t, &ModelOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no model") && e.contains("both ASIS") && e.contains("labels tried: none"),
        "{e}"
    );
}

/// The preset's knee and ankle points calibrated on subject01_static.trc (mean of the
/// epicondyle / malleolus markers in the cluster frame) are those the first version carried in
/// the preset (session 3), so `--static subject01_static.trc` reproduces its figures; without
/// the static trial the generic offsets (another subject's calibration, Hamner's subject02) put
/// the knees and ankles within a few centimetres of the calibrated ones.
#[test]
fn static_calibration_reproduces_the_calibrated_offsets() {
    let st = open("subject01_static.trc");
    let walk = open("subject01_walk1.trc");
    let preset = pipeline::choose_set(&walk, None).unwrap().0;
    let mut fresh = preset.clone();
    let done = markerset::calibrate_clusters(&mut fresh, &st.markers).unwrap();
    assert_eq!(done.len(), 4);
    for (name, before) in [
        ("l_ankle", [0.08072, 0.01824, 0.02738]),
        ("l_knee", [0.00086, -0.09137, -0.05896]),
        ("r_ankle", [0.07233, 0.01909, -0.02846]),
        ("r_knee", [0.03197, -0.10369, 0.01911]),
    ] {
        let CentreDef::Cluster {
            local_m: Some(b), ..
        } = &fresh.centres[name]
        else {
            panic!("{name} is not a calibrated cluster centre");
        };
        for k in 0..3 {
            assert!(
                (before[k] - b[k]).abs() < 1e-4,
                "{name}: session 3 {before:?} vs calibrated {b:?}"
            );
        }
    }
    // The calibrated knee centre lies between the epicondyles in the static trial.
    let c = markerset::centres(&fresh, &st.markers, glam::DVec3::Y).unwrap();
    let f = 10;
    let lat = st.markers.at(f, st.markers.find("R.Knee.Lat").unwrap());
    let med = st.markers.at(f, st.markers.find("R.Knee.Med").unwrap());
    assert!((c.get(f, "r_knee").unwrap() - (lat + med) / 2.0).length() < 0.01);
    // Generic against calibrated, over the walk.
    let generic = markerset::centres(&preset, &walk.markers, glam::DVec3::Y).unwrap();
    let calibrated = markerset::centres(&fresh, &walk.markers, glam::DVec3::Y).unwrap();
    for name in ["r_knee", "l_knee", "r_ankle", "l_ankle"] {
        let d = (0..walk.frames())
            .map(|f| (generic.get(f, name).unwrap() - calibrated.get(f, name).unwrap()).length())
            .fold(0.0, f64::max);
        println!(
            "{name}: generic offsets within {:.1} mm of the calibrated centre",
            d * 1000.0
        );
        assert!(d < 0.07, "{name}: generic {d} m from calibrated");
    }
}

#[test]
fn subject01_masses_and_height() {
    let m = subject01(Some(72.6));
    let b = &m.body;
    let sum: f64 = b.segments.iter().map(|s| s.mass_kg).sum();
    assert!((sum - 72.6).abs() < 1e-9, "segment masses sum to {sum}");
    assert_eq!(b.mass_source, Source::Given);
    assert_eq!(b.height_source, Source::Estimated);
    assert!(
        (b.height_m - 1.803).abs() < 0.05 * 1.803,
        "estimated height {}",
        b.height_m
    );
    // The scaled OpenSim model subject01_simbody.osim: femur 8.984 kg, tibia 3.581 kg,
    // foot (talus + calcn + toes) 1.513 kg.
    let mass = |n: &str| b.segments.iter().find(|s| s.name == n).unwrap().mass_kg;
    for (seg, osim) in [("r_thigh", 8.984), ("r_shank", 3.581)] {
        let rel = (mass(seg) - osim) / osim;
        assert!(
            rel.abs() < 0.15,
            "{seg}: {} kg vs OpenSim {osim} kg ({:+.0} %)",
            mass(seg),
            rel * 100.0
        );
    }
    // de Leva's foot is 1.37 % of body mass: 0.99 kg, 35 % under Gait2354's 1.51 kg (Gait2354
    // feet are heavy); this is a known difference of the tables, recorded here, not hidden.
    let foot_rel = (mass("r_foot") - 1.513) / 1.513;
    assert!((-0.40..-0.30).contains(&foot_rel), "foot {foot_rel}");
    for s in &b.segments {
        assert!(
            s.radius_m > 0.0 && s.inertia_kg_m2.iter().all(|&i| i > 0.0),
            "{}",
            s.name
        );
    }
}

/// `--tables vaughan`: thighs, shanks and feet are Vaughan's regressions evaluated on this
/// trial's mean segment lengths and the given tape, the other segments share the rest of the
/// body mass in de Leva's proportions, and what was estimated is said.
#[test]
fn vaughan_tables_for_the_legs() {
    use locoproof::model::anthropometry as anthro;
    use locoproof::model::body::{LegTape, SegmentTable, Tables};
    let t = open("subject01_walk1.trc");
    let mut opts = ModelOptions::default();
    opts.subject.mass_kg = Some(72.6);
    opts.subject.tables = Tables::Vaughan;
    opts.subject.tape = LegTape {
        thigh_circumference_m: Some(0.52),
        calf_circumference_m: Some(0.37),
        malleolus_height_m: Some(0.075),
        malleolus_width_m: Some(0.07),
    };
    let m = pipeline::build(&t, &opts).unwrap();
    let b = &m.body;
    let seg = |n: &str| b.segments.iter().find(|s| s.name == n).unwrap();
    for side in ["r", "l"] {
        let (thigh, shank, foot) = (
            seg(&format!("{side}_thigh")),
            seg(&format!("{side}_shank")),
            seg(&format!("{side}_foot")),
        );
        let leg = anthro::vaughan_leg(&anthro::LegMeasures {
            total_mass_kg: 72.6,
            thigh_length_m: thigh.length_m,
            mid_thigh_circumference_m: 0.52,
            calf_length_m: shank.length_m,
            calf_circumference_m: 0.37,
            foot_length_m: foot.length_m,
            malleolus_height_m: 0.075,
            malleolus_width_m: 0.07,
            knee_diameter_m: None,
            foot_breadth_m: None,
        });
        for (s, v) in [(thigh, leg.thigh), (shank, leg.calf), (foot, leg.foot)] {
            assert_eq!(s.table, SegmentTable::Vaughan1999, "{}", s.name);
            assert!((s.mass_kg - v.mass_kg).abs() < 1e-12, "{}", s.name);
            assert_eq!(s.com_from_proximal, v.com_from_proximal);
            // [antero-posterior (abduction), longitudinal (rotation), medio-lateral (flexion)].
            assert_eq!(
                s.inertia_kg_m2,
                [
                    v.inertia_abduction_kg_m2,
                    v.inertia_rotation_kg_m2,
                    v.inertia_flexion_kg_m2
                ]
            );
        }
    }
    let sum: f64 = b.segments.iter().map(|s| s.mass_kg).sum();
    assert!((sum - 72.6).abs() < 1e-9, "segment masses sum to {sum}");
    // The rest keeps de Leva's proportions: head / trunk as in the table.
    let fraction = |s| anthro::de_leva(anthro::Sex::Male, s).mass_fraction;
    let ratio = seg("head").mass_kg / seg("trunk").mass_kg;
    let expected = fraction(anthro::Segment::Head) / fraction(anthro::Segment::Trunk);
    assert!((ratio - expected).abs() < 1e-12, "{ratio} vs {expected}");
    assert_eq!(seg("head").table, SegmentTable::DeLeva1996);
    assert!(!b
        .notes
        .iter()
        .any(|n| n.contains("estimated (equal-volume")));

    // No tape: circumferences estimated, feet de Leva, and the notes say both.
    opts.subject.tape = LegTape::default();
    let m = pipeline::build(&t, &opts).unwrap();
    let b = &m.body;
    let foot = b.segments.iter().find(|s| s.name == "r_foot").unwrap();
    assert_eq!(foot.table, SegmentTable::DeLeva1996);
    assert!(
        b.notes.iter().any(|n| n.contains("r foot keeps de Leva")),
        "{:?}",
        b.notes
    );
    assert!(
        b.notes
            .iter()
            .any(|n| n.contains("thigh circumference and calf circumference estimated")),
        "{:?}",
        b.notes
    );
    let sum: f64 = b.segments.iter().map(|s| s.mass_kg).sum();
    assert!((sum - 72.6).abs() < 1e-9, "segment masses sum to {sum}");
}

fn rms_and_corr(a: &[f64], b: &[f64]) -> (f64, f64) {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let mut rms = 0.0;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let (dx, dy) = (x - ma, y - mb);
        rms += (dx - dy).powi(2);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    ((rms / n).sqrt(), sab / (saa * sbb).sqrt())
}

/// Hip flexion, knee flexion and ankle dorsiflexion against OpenSim's IK (0.4–1.6 s), after
/// removing each curve's mean offset: RMS ≤ 5° and correlation ≥ 0.95 on both sides.
/// OpenSim's knee_angle is negative in flexion; ours is positive.
#[test]
fn subject01_angles_match_opensim_ik() {
    for (s, name, rms, corr) in angles_vs_ik(&subject01(Some(72.6))) {
        assert!(rms <= 5.0, "{s} {name}: RMS {rms:.2}°");
        assert!(corr >= 0.95, "{s} {name}: correlation {corr:.3}");
    }
}

/// The same without subject01's static trial (out of sample: the generic offsets are another
/// subject's): RMS ≤ 3° and r ≥ 0.94, but the right knee, 12° RMS and r 0.84, because the
/// generic right knee point sits 58 mm from subject01's calibrated one: generic cluster offsets
/// are a poor substitute for a static trial.
#[test]
fn subject01_angles_out_of_sample() {
    for (s, name, rms, corr) in angles_vs_ik(&subject01_with(Some(72.6), false)) {
        let (max_rms, min_r) = if (s, name) == ("right", "knee flexion") {
            (13.0, 0.80)
        } else {
            (3.0, 0.94)
        };
        assert!(rms <= max_rms, "{s} {name}: RMS {rms:.2}°");
        assert!(corr >= min_r, "{s} {name}: correlation {corr:.3}");
    }
}

/// Each sagittal angle against OpenSim's IK: (side, angle, RMS after removing the means, r).
fn angles_vs_ik(m: &pipeline::Model) -> Vec<(&'static str, &'static str, f64, f64)> {
    let mut out = Vec::new();
    let ik =
        mot::read_table(&std::fs::read_to_string(data("subject01_walk1_ik.mot")).unwrap()).unwrap();
    let ti = ik.time().unwrap();
    let interp = |t: f64, ts: &[f64], v: &[f64]| {
        let i = ts.partition_point(|&x| x <= t).clamp(1, ts.len() - 1);
        let w = (t - ts[i - 1]) / (ts[i] - ts[i - 1]);
        v[i - 1] * (1.0 - w) + v[i] * w
    };
    for (side, s, ours) in [
        ("r", "right", &m.angles.right),
        ("l", "left", &m.angles.left),
    ] {
        for (name, col, sign, series) in [
            (
                "hip flexion",
                format!("hip_flexion_{side}"),
                1.0,
                &ours.hip_flexion_deg,
            ),
            (
                "knee flexion",
                format!("knee_angle_{side}"),
                -1.0,
                &ours.knee_flexion_deg,
            ),
            (
                "ankle dorsiflexion",
                format!("ankle_angle_{side}"),
                1.0,
                &ours.ankle_dorsiflexion_deg,
            ),
        ] {
            let reference: Vec<f64> = ik.column(&col).unwrap().iter().map(|v| v * sign).collect();
            let got: Vec<f64> = ti
                .iter()
                .map(|&t| interp(t, &m.angles.time_s, series))
                .collect();
            let (rms, corr) = rms_and_corr(&got, &reference);
            eprintln!("angles {s} {name}: RMS {rms:.2}°, r {corr:.3}");
            out.push((s, name, rms, corr));
        }
    }
    out
}

#[test]
fn walking2_and_bvh_give_a_model_without_flags() {
    for name in ["walking2.c3d", "131_01.bvh"] {
        let m = pipeline::build(&open(name), &ModelOptions::default()).unwrap();
        assert!(m.body.segments.len() >= 8, "{name}");
        assert_eq!(m.body.mass_source, Source::Estimated);
        let knee = &m.angles.right.knee_flexion_deg;
        assert!(knee.iter().any(|v| v.is_finite()), "{name}: no knee angle");
    }
    // walking2 has no arm markers: the arms ride on the trunk and the report says so.
    let m = pipeline::build(&open("walking2.c3d"), &ModelOptions::default()).unwrap();
    assert!(m.body.notes.iter().any(|n| n.contains("head-arms-trunk")));
}

#[test]
fn cutoff_at_nyquist_is_a_clear_error() {
    let t = open("subject01_walk1.trc");
    let opts = ModelOptions {
        cutoff_hz: Some(30.0),
        ..Default::default()
    };
    let e = pipeline::build(&t, &opts).unwrap_err().to_string();
    assert!(e.contains("Nyquist"), "{e}");
}

/// The Khalil–Kleinfinger table is the chain: its forward kinematics, from the root frame and
/// the joint variables of every frame, puts every joint centre and chain end where the chain's
/// own reconstruction does (1e-9 m), for 38 and 26 dof; pins and universal joints give rows
/// with α = 0 or ±π/2 only, and the rows count the dof.
#[test]
fn kk_table_rebuilds_the_posture() {
    use locoproof::model::chain::{self, Mechanics};
    let m = subject01(Some(72.6));
    for dof in [38, 26] {
        let mech = Mechanics::preset(dof).unwrap();
        let p = chain::reconstruct_keeping_orientations(&mech, &m.centres);
        let revolute = p.kk.iter().filter(|r| r.sigma == 0).count();
        assert_eq!(revolute + 6, dof, "{dof} dof: {revolute} revolute rows");
        for r in &p.kk {
            let a = r.alpha_rad.abs();
            let right_angles = [0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::PI];
            if r.sigma == 0 && r.antecedent.is_some_and(|i| p.kk[i].joint == r.joint) {
                assert!(
                    right_angles.iter().any(|x| (a - x).abs() < 1e-9),
                    "{} {}: α {a}",
                    r.joint,
                    r.axis
                );
            }
        }
        let mut worst: f64 = 0.0;
        let mut checked = 0;
        for f in 0..m.centres.frames {
            let (Some(root), Some(q)) = (
                chain::root_frame(&m.centres, f),
                chain::kk_variables(&p, &m.centres, f),
            ) else {
                continue;
            };
            let frames = chain::kk_forward(&p.kk, root, &q);
            for (row, (origin, _)) in p.kk.iter().zip(&frames) {
                let Some(name) = &row.origin else { continue };
                let rebuilt = p.rebuilt(name).unwrap()[f];
                if rebuilt.is_finite() {
                    worst = worst.max((*origin - rebuilt).length());
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000, "{dof} dof: {checked} centres checked");
        assert!(worst < 1e-9, "{dof} dof: worst distance {worst} m");
    }
}

/// The chain rebuilds the centres: with 38 dof only the bone-length variation and the carried
/// offsets are lost (under 2 cm everywhere on subject01); with 26 dof the pin ankles cannot follow
/// a foot out of the leg plane, so the toe error grows, and the limbs' centres of gravity move.
#[test]
fn chain_38_and_26_dof_reconstruction() {
    use locoproof::model::chain::{self, Mechanics};
    let m = subject01(Some(72.6));
    let m38 = Mechanics::preset(38).unwrap();
    let m26 = Mechanics::preset(26).unwrap();
    assert_eq!(m38.dof(), 38);
    assert_eq!(m26.dof(), 26);
    let p38 = chain::reconstruct(&m38, &m.centres);
    let p26 = chain::reconstruct(&m26, &m.centres);
    assert_eq!((p38.dof, p26.dof), (38, 26));
    for r in &p38.reports {
        assert!(
            r.reconstruction_rms_m < 0.02,
            "{}: {} m",
            r.name,
            r.reconstruction_rms_m
        );
    }
    let err = |p: &chain::Posture, n: &str| {
        p.reports
            .iter()
            .find(|r| r.name == n)
            .unwrap()
            .reconstruction_rms_m
    };
    for ankle in ["r_ankle", "l_ankle"] {
        assert!(
            err(&p26, ankle) > err(&p38, ankle) + 0.005,
            "{ankle}: 26 dof {} vs 38 dof {}",
            err(&p26, ankle),
            err(&p38, ankle)
        );
    }
    let d = chain::limb_cog_distance(&m.body, &p38, &p26);
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    assert!(mean > 0.001, "mean summed limb-COG distance {mean} m");
    // The rebuilt knee follows the measured one within the bone-length variation.
    let knee = p38.rebuilt("r_knee").unwrap();
    let meas = m.centres.trajectory("r_knee").unwrap();
    assert!((knee[70] - meas[70]).length() < 0.03);
}

/// A short gap in a needed landmark is filled by the spline (and reported) and rebuilds the
/// centres within millimetres of the measured ones; a long interior gap stays missing and is
/// said, with the landmark, the frames and the duration.
#[test]
fn landmark_gaps_are_filled_or_reported() {
    use locoproof::model::pipeline::{self, ModelOptions};
    let t = io::open(&data("subject01_walk1.trc"), &OpenOptions::default()).unwrap();
    let opts = ModelOptions::default();
    let whole = pipeline::build(&t, &opts).unwrap();
    assert!(whole.gaps.is_empty());
    let k = t.markers.find("R.Shank.Front").unwrap();
    let mut short = t.clone();
    for f in 70..75 {
        short.markers.set(f, k, glam::DVec3::NAN);
    }
    let m = pipeline::build(&short, &opts).unwrap();
    assert_eq!(m.gaps.len(), 1);
    assert_eq!(m.gaps[0].label, "R.Shank.Front");
    assert_eq!(m.gaps[0].filled_samples, 5);
    assert!(m.gaps[0].missing_at_ends.is_empty());
    let worst = (70..75)
        .map(|f| {
            (m.centres.get(f, "r_knee").unwrap() - whole.centres.get(f, "r_knee").unwrap()).length()
        })
        .fold(0.0, f64::max);
    assert!(worst < 0.003, "knee moved {worst} m by the filled gap");

    let mut long = t.clone();
    for f in 60..80 {
        long.markers.set(f, k, glam::DVec3::NAN);
    }
    let m = pipeline::build(&long, &opts).unwrap();
    assert_eq!(m.gaps[0].unfilled, vec![[60, 79]]);
    let note = m
        .notes
        .iter()
        .find(|n| n.contains("R.Shank.Front"))
        .unwrap();
    assert!(note.contains("60–79") && note.contains("0.33 s"), "{note}");
    assert!(!m.centres.get(70, "r_knee").unwrap().is_finite());
    // Allowing longer gaps fills it.
    let lenient = ModelOptions {
        max_gap_s: 0.5,
        ..ModelOptions::default()
    };
    assert_eq!(
        pipeline::build(&long, &lenient).unwrap().gaps[0].filled_samples,
        20
    );
    // A landmark lost at the end (walking out of the volume) is reported, not refused.
    let mut end = t.clone();
    for f in 140..t.frames() {
        end.markers.set(f, k, glam::DVec3::NAN);
    }
    let m = pipeline::build(&end, &opts).unwrap();
    assert_eq!(m.gaps[0].missing_at_ends, vec![[140, t.frames() - 1]]);
    assert!(m.centres.get(145, "r_knee").is_none_or(|p| !p.is_finite()));
}

/// A marker set that leaves out one of the legs' centres is refused by name, before any
/// analysis (it used to reach the verdict with an empty right axis and panic there).
#[test]
fn a_set_without_a_leg_centre_is_refused_by_name() {
    let t = open("walking2.c3d");
    let (set, _, _) = pipeline::choose_set(&t, None).unwrap();
    for (gone, said) in [
        (vec!["l_hip"], "makes no l_hip centre"),
        (vec!["r_knee", "r_toe"], "makes no r_knee, r_toe centre"),
    ] {
        let mut s = set.clone();
        for g in &gone {
            s.centres.remove(*g);
        }
        let opts = ModelOptions {
            markerset: Some(s),
            ..Default::default()
        };
        let e = pipeline::build(&t, &opts).err().unwrap().to_string();
        assert!(e.contains(said), "{gone:?}: {e}");
    }
}

/// A marker-set file whose centres cannot be made says which and why when it is read: a
/// cluster of two landmarks (it used to panic in the static calibration), a mean of none, a
/// hip of no side.
#[test]
fn a_malformed_set_file_is_refused_when_read() {
    let t = open("walking2.c3d");
    let json = serde_json::to_string(&pipeline::choose_set(&t, None).unwrap().0).unwrap();
    assert!(MarkerSet::parse(&json, "ok.json").is_ok());
    let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
    for (centre, def, said) in [
        (
            "r_knee",
            serde_json::json!({"cluster": ["RLFC", "RMFC"], "calibrate": ["RLFC"]}),
            "centre r_knee: a cluster needs 3 landmarks, 2 given",
        ),
        (
            "r_toe",
            serde_json::json!({"mean": []}),
            "centre r_toe: names no landmark",
        ),
        (
            "r_hip",
            serde_json::json!({"hip": "bell1990", "side": "up"}),
            "centre r_hip: hip side \"up\"",
        ),
    ] {
        let mut bad = v.clone();
        bad["centres"][centre] = def;
        let e = MarkerSet::parse(&bad.to_string(), "bad.json")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("marker set file bad.json: "), "{e}");
        assert!(e.contains(said), "{e}");
    }
    v["centres"]["r_knee"] = serde_json::json!({"mean": ["RLFC"]});
    assert!(MarkerSet::parse(&v.to_string(), "ok.json").is_ok());
}

/// Too few frames for the low-pass is an error that says how many it needs, said once.
#[test]
fn a_trial_too_short_to_filter_is_an_error() {
    let mut t = open("subject01_walk1.trc");
    let n = t.markers.labels.len();
    t.markers.frames = 2;
    t.markers.positions_m.truncate(2 * n);
    let e = pipeline::build(&t, &ModelOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("nothing to analyse"), "{e}");
}

/// `--osim` with a model of another family: Hamner 2010's generic model on Hamner's run (the
/// trial's labels are its markers) gives hips and knees among the trial's markers; Rajagopal
/// 2016's (its hips and `walker_knee` found by the chain) is refused on that trial, naming the
/// model's pelvis markers the trial lacks.
#[test]
fn osim_models_of_other_families() {
    let t = io::open(
        &data("hamner/subject02_running.trc"),
        &OpenOptions::default(),
    )
    .unwrap();
    let model = |f: &str| {
        let text = std::fs::read_to_string(data(&format!("opensim-models/{f}"))).unwrap();
        locoproof::io::osim::parse(&text).unwrap()
    };
    let mut opts = ModelOptions {
        osim: Some(model("FullBodyModel_Hamner2010_v2_0_no_forces.osim")),
        ..Default::default()
    };
    let m = pipeline::build(&t, &opts).unwrap();
    for want in [
        "r_hip from hip_r (R.ASIS L.ASIS V.Sacral)",
        "l_knee from knee_l (L.Shank.Upper L.Shank.Rear L.Shank.Front)",
    ] {
        assert!(m.calibrated.iter().any(|c| c == want), "{:?}", m.calibrated);
    }
    opts.osim = Some(model("Rajagopal2016_no_forces.osim"));
    let e = pipeline::build(&t, &opts).unwrap_err().to_string();
    assert!(
        e.contains("markers of the model's pelvis (the model places RASI LASI RPSI LPSI"),
        "{e}"
    );
}

/// The subject is settled before the body is built, in the body's order (given, the file's, the
/// `--osim` model's, the plates', estimated), and the body is built from that subject alone:
/// its mass is the settled one and its segments share it exactly. Catches a plates' mass that
/// overrides a given or a file's one, or a body whose mass differs from its subject's.
#[test]
fn the_subject_is_settled_before_the_body() {
    use locoproof::model::body::{self, SubjectInput};
    let t = open("subject01_walk1.trc");
    let tracked = pipeline::track(&t, &ModelOptions::default()).unwrap();
    let centres = &tracked.motion.centres;
    let mut file = t.subject.clone();
    file.mass_kg = None;
    let none = SubjectInput::default();
    let plates = body::settle(&none, &file, None, Some(81.0), centres);
    assert_eq!((plates.mass_kg, plates.mass_source), (81.0, Source::Plates));
    let estimated = body::settle(&none, &file, None, None, centres);
    assert_eq!(estimated.mass_source, Source::Estimated);
    assert!((40.0..=120.0).contains(&estimated.mass_kg), "{estimated:?}");
    file.mass_kg = Some(70.0);
    let from_file = body::settle(&none, &file, None, Some(81.0), centres);
    assert_eq!(
        (from_file.mass_kg, from_file.mass_source),
        (70.0, Source::File)
    );
    let given = SubjectInput {
        mass_kg: Some(65.0),
        ..Default::default()
    };
    let g = body::settle(&given, &file, None, Some(81.0), centres);
    assert_eq!((g.mass_kg, g.mass_source), (65.0, Source::Given));
    let b = body::build(centres, &plates, &none, None);
    assert_eq!((b.mass_kg, b.mass_source), (81.0, Source::Plates));
    let sum: f64 = b.segments.iter().map(|s| s.mass_kg).sum();
    assert!((sum - 81.0).abs() < 1e-9, "segments weigh {sum} kg");
}

/// The model is its motion (tracked first) with a body built on it: `track` then `with_body`
/// gives what `build` gives, and the model reads its motion's centres. Catches a split in which
/// the body and the motion come from different centres.
#[test]
fn the_model_is_its_motion_with_a_body() {
    let t = open("subject01_walk1.trc");
    let opts = ModelOptions::default();
    let built = pipeline::build(&t, &opts).unwrap();
    let model = pipeline::with_body(pipeline::track(&t, &opts).unwrap(), &t, &opts);
    assert_eq!(built.centres.positions_m, model.motion.centres.positions_m);
    assert_eq!(built.centre_jump_m.len(), t.frames());
    let masses = |m: &pipeline::Model| -> Vec<(String, f64, f64)> {
        m.body
            .segments
            .iter()
            .map(|s| (s.name.clone(), s.mass_kg, s.length_m))
            .collect()
    };
    assert_eq!(masses(&built), masses(&model));
    assert_eq!(built.notes, model.notes);
    assert_eq!(built.body.notes, model.body.notes);
}

/// The trunk's centre of mass sways less than the hips: on full-body captures (the trunk with its
/// own landmarks or joints), the slope of its horizontal acceleration on the hips' midpoint's is
/// below 1, the median being the constant a lower-body set's head-arms-trunk is given fore-aft
/// (`pipeline::HAT_SWAY_OF_HIPS`; sideways it follows the hips low-passed, chosen on the plates:
/// `accuracy::the_head_arms_trunk_sways_as_the_hips_low_passed`). The captures are those it was measured on: CMU, 100STYLE and
/// Adelaide clips, OpenSim's subject01, walking2 and Hamner, c3d.org's sub_labels, a Helen Hayes
/// sample (three files of one capture, counted once) and EVaRT; those not beside the clone are
/// skipped. The lower-body sets this constant is for are not among them.
///
/// Vertically the trunk's centre follows the hips one to one (the slope of its vertical
/// acceleration on the hips' is 0.77–1.09, median 1.00 over the same 18 captures, measured
/// 2026-12-25): a lower-body set's head-arms-trunk rides at the hips' height, and a vertical gain
/// like the fore-aft one has nothing to stand on.
#[test]
fn the_trunk_sways_less_than_the_hips() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let shared = root.join("../shared/data");
    let mut files: Vec<std::path::PathBuf> = [
        "walking2.c3d",
        "subject01_walk1.trc",
        "hamner/subject02_running.trc",
        "corpus/sample_04__sub_labels.c3d",
        "corpus/sample_10__TYPE-2a.c3d",
    ]
    .iter()
    .map(|n| data(n))
    .collect();
    files.push(shared.join("gait-corpus/c3d/sample_11__evart.c3d"));
    for clip in [
        "100style_neutral_fr_run",
        "100style_neutral_tr1_walk_turns",
        "adelaide_louise_stepup",
        "cmu_02_01_walk",
        "cmu_07_01_walk",
        "cmu_07_04_slow_walk",
        "cmu_07_05_slow_walk",
        "cmu_08_08_walk",
        "cmu_12_01_walk",
        "cmu_131_02_start_walk_stop_metres",
        "cmu_142_08_walk_happy_turns",
        "cmu_69_02_walk_forward",
    ] {
        let local = data(&format!("bvh/{clip}.bvh"));
        files.push(if local.exists() {
            local
        } else {
            shared.join(format!("bvh-locomotion/{clip}.bvh"))
        });
    }
    let (mut slopes, mut vertical) = (Vec::new(), Vec::new());
    for f in files.iter().filter(|f| f.exists()) {
        let t = io::open(f, &OpenOptions::default()).unwrap();
        let m = pipeline::build(&t, &ModelOptions::default()).unwrap();
        assert!(
            !m.notes.iter().any(|n| n.contains("follows the hips")),
            "{}: no trunk landmarks",
            f.display()
        );
        let c = &m.centres;
        let (hips, neck) = (
            c.trajectory("mid_hip").unwrap(),
            c.trajectory("neck").unwrap(),
        );
        let share = m
            .body
            .segments
            .iter()
            .find(|s| s.name == "trunk")
            .unwrap()
            .com_from_proximal;
        let up = t.vertical_axis.unit();
        let rate = t.point_rate_hz;
        let accel = |x: &dyn Fn(usize) -> glam::DVec3, i: usize| {
            (x(i + 1) - x(i) * 2.0 + x(i - 1)) * rate * rate
        };
        let com = |i: usize| hips[i] + (neck[i] - hips[i]) * share;
        let hip = |i: usize| hips[i];
        // Horizontal and vertical: the slope of the trunk centre's acceleration on the hips'.
        let (mut xy, mut xx) = ([0.0; 2], [0.0; 2]);
        for i in 1..hips.len() - 1 {
            let (a, b) = (accel(&hip, i), accel(&com, i));
            if a.is_finite() && b.is_finite() {
                let (av, bv) = (up * a.dot(up), up * b.dot(up));
                for (k, (a, b)) in [(a - av, b - bv), (av, bv)].into_iter().enumerate() {
                    xy[k] += a.dot(b);
                    xx[k] += a.length_squared();
                }
            }
        }
        let [k, kv] = [0, 1].map(|c| xy[c] / xx[c]);
        eprintln!(
            "{}: trunk sway / hips' sway {k:.3}, vertically {kv:.3}",
            f.display()
        );
        assert!(k.is_finite() && k < 1.0, "{}: {k}", f.display());
        assert!(
            (0.7..1.15).contains(&kv),
            "{}: vertically {kv}",
            f.display()
        );
        slopes.push(k);
        vertical.push(kv);
    }
    assert!(slopes.len() >= 8, "{} captures", slopes.len());
    slopes.sort_by(f64::total_cmp);
    let n = slopes.len();
    let median = (slopes[(n - 1) / 2] + slopes[n / 2]) / 2.0;
    eprintln!("median over {n} captures: {median:.3}");
    assert!(
        (median - pipeline::HAT_SWAY_OF_HIPS).abs() <= 0.05,
        "median {median:.3}"
    );
    vertical.sort_by(f64::total_cmp);
    let median_vertical = (vertical[(n - 1) / 2] + vertical[n / 2]) / 2.0;
    eprintln!("vertically: median {median_vertical:.3}");
    assert!(
        (median_vertical - 1.0).abs() <= 0.03,
        "vertically {median_vertical:.3}"
    );
}

/// A capture in a preset's labels without the preset's upper-body markers (a lab that put on
/// the legs' and pelvis' only: what the preset `requires`) is a lower-body set: the preset fits
/// it, its arms, neck and head are left out (the set's `optional` centres), the head-arms-trunk
/// follows the hips, and the legs' centres are the full set's to the bit. Before, the preset
/// fitted by its `requires` and then refused the trial: "centre head_top needs landmark
/// Top.Head". With the head's markers alone gone, the arms and the neck stay.
#[test]
fn a_preset_capture_without_its_upper_body_is_a_lower_body_set() {
    let full_trial = open("subject01_walk1.trc");
    let full = pipeline::build(&full_trial, &ModelOptions::default()).unwrap();
    let without = |gone: &[&str]| {
        let mut t = full_trial.clone();
        assert_eq!(common::without_markers(&mut t, gone), gone.len());
        pipeline::build(&t, &ModelOptions::default()).unwrap()
    };
    let lower = without(&common::SUBJECT01_UPPER_BODY);
    assert_eq!(lower.markerset, "opensim-gait2354");
    assert!(
        lower.notes.iter().any(|n| n.contains("follows the hips")),
        "{:?}",
        lower.notes
    );
    for arm in ["r_shoulder", "l_elbow", "r_wrist", "head_top"] {
        assert!(lower.centres.index(arm).is_none(), "{arm}");
    }
    for leg in ["r_hip", "l_knee", "r_ankle", "l_heel", "r_toe"] {
        let (a, b) = (
            full.centres.trajectory(leg).unwrap(),
            lower.centres.trajectory(leg).unwrap(),
        );
        assert!(
            a.iter()
                .zip(b)
                .all(|(p, q)| p == q || (p.is_nan() && q.is_nan())),
            "{leg}"
        );
    }
    let headless = without(&["R.Temple", "L.Temple", "Top.Head"]);
    assert!(headless.centres.index("head_top").is_none());
    for kept in ["neck", "r_shoulder", "l_wrist"] {
        assert!(headless.centres.index(kept).is_some(), "{kept}");
    }
    assert!(!headless
        .notes
        .iter()
        .any(|n| n.contains("follows the hips")));
}

/// A preset fits a trial by its `requires` ([`MarkerSet::choose_preset`]), so every centre it
/// computes must read only required labels, or be `optional`: a trial holding exactly the
/// required labels gets every non-optional centre, and no optional one. (gait2354's ankles read
/// the midfoot markers it did not require, and its arms, neck and head, like cmu-bvh's, were
/// neither required nor optional: such a trial fitted and was then refused.)
#[test]
fn every_preset_computes_its_centres_from_what_it_requires() {
    let frames = 8;
    for set in MarkerSet::presets() {
        let mut m = locoproof::trial::Markers::new(set.requires.clone(), frames);
        for (k, p) in m.positions_m.iter_mut().enumerate() {
            // Points apart from one another and moving: no cluster is degenerate.
            let k = k as f64;
            *p = glam::DVec3::new(
                (k * 0.37).sin(),
                (k * 0.61).cos(),
                0.5 + 0.1 * (k * 0.23).sin(),
            );
        }
        assert!(MarkerSet::choose_preset(&m).is_some(), "{}", set.name);
        let c = markerset::centres(&set, &m, glam::DVec3::Z)
            .unwrap_or_else(|e| panic!("{}: {e}", set.name));
        for name in set.centres.keys() {
            assert_eq!(
                c.index(name).is_some(),
                !set.optional.contains(name),
                "{}: {name}",
                set.name
            );
        }
    }
}
