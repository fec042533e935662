//! Adaptations of subject01: the identities reproduce the original's GRF exactly, the scale
//! sweep's GRF factor follows the mass law, and a sweep writes its files.

mod common;

use common::data;
use locoproof::adapt::{self, Param};
use locoproof::dynamics::analysis::{self, AnalysisOptions};
use locoproof::io::{self, OpenOptions};

fn setup() -> (locoproof::trial::Trial, AnalysisOptions) {
    let t = io::open(&data("subject01_walk1.trc"), &OpenOptions::default()).unwrap();
    let mut opts = AnalysisOptions::default();
    opts.model.subject.mass_kg = Some(72.6);
    (t, opts)
}

/// Scale 1, the original femur/tibia ratio, α = θ = γ = 1 give back the original GRF to
/// floating-point precision (26 vs 38 dof is compared with the 38-dof rebuild, also exactly).
#[test]
fn identities_reproduce_the_original() {
    let (t, opts) = setup();
    let original = analysis::analyze(&t, None, &opts).unwrap();
    let ratio = adapt::femur_tibia_ratio(&original.model);
    for p in [
        Param::Scale,
        Param::FemurTibia,
        Param::StepLength,
        Param::Style,
        Param::Speed,
        Param::Dof,
    ] {
        let v = p.identity(ratio);
        let (_, rows) = adapt::sweep(&t, p, &[v], &opts, |_| {}).unwrap();
        let r = &rows[0];
        for k in 0..3 {
            assert!(r.rmse_n[k] < 1e-6, "{p:?} = {v}: RMS {:?}", r.rmse_n);
        }
        assert!(
            (r.grf_scale - 1.0).abs() < 1e-9,
            "{p:?}: scale {}",
            r.grf_scale
        );
    }
}

/// Mass follows scale² (height ∝ s at constant BMI), so the GRF factor k(s) is close to s²:
/// a line fits it only roughly (the paper reports a linear relation); the 26-dof skeleton
/// moves the limbs' centres of gravity.
#[test]
fn scale_sweep_follows_the_mass_law_and_dof_moves_the_cogs() {
    let (t, opts) = setup();
    let values = Param::Scale.default_values();
    let (_, rows) = adapt::sweep(&t, Param::Scale, &values, &opts, |_| {}).unwrap();
    for r in &rows {
        assert!((r.mass_kg - 72.6 * r.value * r.value).abs() < 1e-6);
        assert!(
            (r.grf_scale - r.value * r.value).abs() < 0.12 * r.value * r.value,
            "s = {}: k = {}",
            r.value,
            r.grf_scale
        );
    }
    let x: Vec<f64> = rows.iter().map(|r| r.value).collect();
    let y: Vec<f64> = rows.iter().map(|r| r.grf_scale).collect();
    let (slope, _, r2) = adapt::line_fit(&x, &y);
    assert!(slope > 2.0 && r2 > 0.95, "slope {slope}, R² {r2}");
    let (_, dof) = adapt::sweep(&t, Param::Dof, &[26.0], &opts, |_| {}).unwrap();
    assert!(
        dof[0].limb_cog_distance_m > 0.001,
        "{}",
        dof[0].limb_cog_distance_m
    );
    assert!(dof[0].rmse_n[0] > 1.0);
}

#[test]
fn sweep_writes_json_csv_and_plots() {
    let (t, opts) = setup();
    let dir = std::env::temp_dir().join(format!("locoproof-sweep-{}", std::process::id()));
    let (original, rows) = adapt::sweep(&t, Param::Speed, &[0.8, 1.0, 1.2], &opts, |_| {}).unwrap();
    locoproof::cli::write_sweep(&dir, Param::Speed, &original, &rows).unwrap();
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(j["param"], "speed");
    assert_eq!(j["values"].as_array().unwrap().len(), 3);
    for key in ["value", "verdict", "rmse_n", "peak_vertical_grf_n"] {
        assert!(j["values"][0].get(key).is_some(), "{key}");
    }
    for f in ["grf.csv", "grf.svg", "grf.png", "rmse.svg", "rmse.png"] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 100, "{f}");
    }
    let png = std::fs::read(dir.join("grf.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn bad_values_are_errors() {
    let (t, opts) = setup();
    assert!(adapt::sweep(&t, Param::Scale, &[-1.0], &opts, |_| {}).is_err());
    assert!(adapt::sweep(&t, Param::Dof, &[30.0], &opts, |_| {}).is_err());
}

/// A .glb written by locoproof opens again as a skinned motion with the same joint positions
/// (within 1 mm; glTF stores f32), Y-up; a Z-up trial is rotated into glTF's Y-up frame.
#[test]
fn glb_round_trip_and_skinned_motion() {
    for (name, grf) in [("subject01_walk1.trc", true), ("walking2.c3d", false)] {
        let (t, forces) = io::open_with_forces(&data(name), None, &OpenOptions::default()).unwrap();
        let _ = grf;
        let a = analysis::analyze(&t, forces.as_ref(), &AnalysisOptions::default()).unwrap();
        let scene = locoproof::io::gltf::write_glb(&locoproof::io::gltf::scene_of(
            &a,
            t.vertical_axis,
            t.first_frame_time_s,
        ));
        let back = io::read_bytes(
            std::path::Path::new("x.glb"),
            &scene,
            &OpenOptions::default(),
        )
        .unwrap();
        assert_eq!(back.format, locoproof::trial::Format::Gltf);
        assert_eq!(back.frames(), t.frames());
        assert!((back.point_rate_hz - t.point_rate_hz).abs() < 1e-3);
        assert!(back.skeleton.is_some());
        let mut compared = 0;
        for (k, label) in back.markers.labels.iter().enumerate() {
            let orig = a.model.centres.trajectory(label).unwrap();
            for f in (0..t.frames()).step_by(7) {
                let p = orig[f];
                if !p.is_finite() {
                    continue;
                }
                let want = match t.vertical_axis {
                    locoproof::trial::Axis::Z => glam::DVec3::new(p.x, p.z, -p.y),
                    _ => p,
                };
                assert!(
                    (back.markers.at(f, k) - want).length() < 1e-3,
                    "{name} {label} frame {f}"
                );
                compared += 1;
            }
        }
        assert!(compared > 100, "{name}: {compared}");
    }
}

/// `compare` of a file with itself finds no difference; with its glTF re-export (a skeleton
/// that keeps only the chain's centres) it finds one and says how much body mass it is worth.
#[test]
fn compare_files_with_themselves_and_with_a_reexport() {
    let trc = data("subject01_walk1.trc");
    let same = locoproof::cli::compare_files(&trc, &trc, Some(72.6)).unwrap();
    for k in 0..3 {
        assert!(same["rmse_n"][k].as_f64().unwrap() < 1e-9, "{same}");
    }
    assert!(same["equivalent_mass_change_kg"].as_f64().unwrap() < 1e-9);
    let (t, forces) = io::open_with_forces(&trc, None, &OpenOptions::default()).unwrap();
    let mut opts = AnalysisOptions::default();
    opts.model.subject.mass_kg = Some(72.6);
    let a = analysis::analyze(&t, forces.as_ref(), &opts).unwrap();
    let glb = std::env::temp_dir().join(format!("locoproof-compare-{}.glb", std::process::id()));
    std::fs::write(
        &glb,
        locoproof::io::gltf::write_glb(&locoproof::io::gltf::scene_of(
            &a,
            t.vertical_axis,
            t.first_frame_time_s,
        )),
    )
    .unwrap();
    let other = locoproof::cli::compare_files(&trc, &glb, Some(72.6)).unwrap();
    assert!(other["rmse_n"][0].as_f64().unwrap() > 1.0);
    assert!(other["equivalent_mass_change_kg"].as_f64().unwrap() > 0.0);
    std::fs::remove_file(glb).ok();
}

/// Lowering the pelvis (style θ < 1) or shortening the steps (α < 1) bends the knees forward,
/// frame after frame: the knee moves between frames no faster than the measured one (less than
/// twice its largest step), where the old rule (the side of the old knee against the new
/// hip–ankle line) bent it sideways and backward, jumping up to 0.4 m in a frame; the fore-aft
/// GRF stays within 150 N RMS of the original's (it was about 900 N at θ = 0.9).
#[test]
fn re_placed_knees_stay_smooth() {
    let (t, opts) = setup();
    let original = analysis::analyze(&t, None, &opts).unwrap();
    let max_step = |c: &locoproof::model::markerset::Centres| {
        let mut m: f64 = 0.0;
        for s in ["r_knee", "l_knee"] {
            let k = c.trajectory(s).unwrap();
            for w in k.windows(2) {
                m = m.max((w[1] - w[0]).length());
            }
        }
        m
    };
    let measured = max_step(&original.model.centres);
    for (p, v) in [
        (Param::Style, 0.9),
        (Param::Style, 0.8),
        (Param::StepLength, 0.7),
    ] {
        let (_, rows) = adapt::sweep(&t, p, &[v], &opts, |_| {}).unwrap();
        let a = adapt::adapt(
            &original.model,
            &t,
            p,
            v,
            &opts,
            original.up,
            original.progression,
        )
        .unwrap();
        let step = max_step(&a.model.centres);
        assert!(
            step < 2.0 * measured,
            "{p:?} {v}: knee step {step} m vs {measured} m"
        );
        assert!(rows[0].rmse_n[1] < 150.0, "{p:?} {v}: {:?}", rows[0].rmse_n);
    }
}
