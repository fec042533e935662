//! Readers on the real trials in `tests/data/` and `assets/samples/` (see tests/data/README.md for
//! where each file comes from), checked against OpenSim's reference outputs and against
//! hand computations.

mod common;

use common::data;
use std::path::Path;

use glam::{DMat3, DVec3};
use locoproof::io::{self, c3d, mot, OpenOptions};
use locoproof::trial::{Axis, Format, Side, Trial};

fn open(name: &str) -> Trial {
    io::open(&data(name), &OpenOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_real_trial_opens() {
    let expected = [
        ("walking2.c3d", Format::C3d),
        ("walking2_decreal.c3d", Format::C3d),
        ("walking2_mips.c3d", Format::C3d),
        ("subject01_walk1.trc", Format::Trc),
        ("subject01_static.trc", Format::Trc),
        ("subject01_walk1_grf.mot", Format::Mot),
        ("subject01_walk1_ik.mot", Format::Mot),
        ("inverse_dynamics.sto", Format::Sto),
        ("std_cop_walking2_grfs.sto", Format::Sto),
        ("std_walking2_grfs.sto", Format::Sto),
        ("131_01.bvh", Format::Bvh),
    ];
    for (name, format) in expected {
        let t = open(name);
        assert_eq!(t.format, format, "{name}");
        assert!(t.frames() > 0, "{name} has no frames");
        assert!(t.point_rate_hz > 0.0, "{name}");
    }
}

/// walking2.c3d: plate force, COP and free moment against OpenSim's `std_cop_walking2_grfs.sto`
/// (rows every 0.05 s, at the analog sample with the same time) where |Fz| > 50 N.
#[test]
fn walking2_plates_match_opensim() {
    // The file's values, as OpenSim reads them (the check would subtract the plates' unloaded
    // level, which OpenSim keeps).
    let mut opts = OpenOptions::default();
    opts.c3d.check = false;
    let t = io::open(&data("walking2.c3d"), &opts).unwrap();
    assert_eq!(t.force_plates.len(), 2);
    assert!(t.force_plates.iter().all(|p| p.plate_type == 2));
    let reference =
        mot::read_table(&std::fs::read_to_string(data("std_cop_walking2_grfs.sto")).unwrap())
            .unwrap();
    let time = reference.time().unwrap();
    let mut compared = 0;
    for k in 1..=2 {
        let g = &t.ground_reactions[k - 1];
        assert_eq!(g.rate_hz, 2000.0);
        let col = |s: &str| {
            reference
                .column(&format!("{s}{k}_{}", ""))
                .map(<[f64]>::to_vec)
        };
        let _ = col;
        let c = |prefix: &str, j: usize| reference.column(&format!("{prefix}{k}_{j}")).unwrap();
        for (row, &ts) in time.iter().enumerate() {
            let fz = c("f", 3)[row];
            if fz.abs() <= 50.0 {
                continue;
            }
            let i = ((ts - t.first_frame_time_s) * g.rate_hz).round() as usize;
            let f = g.force_n[i];
            let cop = g.cop_m[i] * 1000.0;
            let tz = g.free_moment_nm[i] * 1000.0;
            let rf = DVec3::new(c("f", 1)[row], c("f", 2)[row], fz);
            let rp = DVec3::new(c("p", 1)[row], c("p", 2)[row], c("p", 3)[row]);
            let rm = c("m", 3)[row];
            assert!(
                (f - rf).abs().max_element() < 0.5,
                "plate {k} t={ts}: force {f} vs {rf}"
            );
            assert!(
                (cop - rp).abs().max_element() < 1.0,
                "plate {k} t={ts}: COP {cop} mm vs {rp} mm"
            );
            assert!(
                (tz - rm).abs() < 50.0,
                "plate {k} t={ts}: free moment {tz} N·mm vs {rm} N·mm"
            );
            compared += 1;
        }
    }
    assert!(compared >= 15, "only {compared} loaded rows compared");
}

/// The same trial re-encoded as DEC float and as SGI/MIPS must read identically.
#[test]
fn dec_and_mips_encodings_read_identically() {
    let intel = open("walking2.c3d");
    for name in ["walking2_decreal.c3d", "walking2_mips.c3d"] {
        let other = open(name);
        assert_eq!(other.markers.labels, intel.markers.labels, "{name}");
        assert_eq!(other.frames(), intel.frames(), "{name}");
        for (a, b) in other
            .markers
            .positions_m
            .iter()
            .zip(&intel.markers.positions_m)
        {
            assert!(
                (a.is_nan() && b.is_nan()) || (*a - *b).abs().max_element() < 1e-9,
                "{name}: {a} vs {b}"
            );
        }
        let (aa, ab) = (
            other.analog.as_ref().unwrap(),
            intel.analog.as_ref().unwrap(),
        );
        assert_eq!(aa.samples, ab.samples, "{name}: analog differs");
        assert_eq!(other.ground_reactions.len(), 2);
        for (ga, gb) in other.ground_reactions.iter().zip(&intel.ground_reactions) {
            assert_eq!(ga.force_n, gb.force_n, "{name}: plate forces differ");
        }
        assert_eq!(
            other.force_plates[0].corners_m,
            intel.force_plates[0].corners_m
        );
    }
}

#[test]
fn walking2_header_facts() {
    let t = open("walking2.c3d");
    assert_eq!(t.frames(), 1249);
    assert_eq!(t.point_rate_hz, 250.0);
    assert_eq!(t.markers.count(), 44);
    assert_eq!(t.vertical_axis, Axis::Z);
    for l in [
        "LHJC", "LKJC", "LAJC", "RHJC", "RKJC", "RAJC", "RASI", "LASI",
    ] {
        assert!(t.markers.find(l).is_some(), "{l} missing");
    }
    assert!(t.events.is_empty());
    assert!(t.subject.mass_kg.is_none());
    // All markers visible from 1.692 s to 3.344 s (data README).
    let f = t.frame_at(2.5) as usize;
    assert!((0..t.markers.count()).all(|m| t.markers.at(f, m).is_finite()));
    // Positions are metres: the pelvis is about a metre up.
    let rasi = t.markers.at(f, t.markers.find("RASI").unwrap());
    assert!((0.7..1.3).contains(&rasi.z), "RASI height {} m", rasi.z);
}

#[test]
fn subject01_walk_and_grf() {
    let t = open("subject01_walk1.trc");
    assert_eq!(t.frames(), 151);
    assert_eq!(t.point_rate_hz, 60.0);
    assert_eq!(t.markers.count(), 41);
    assert_eq!(t.vertical_axis, Axis::Y);
    assert_eq!(t.markers.missing_fraction(), 0.0);
    let g = open("subject01_walk1_grf.mot");
    assert_eq!(g.ground_reactions.len(), 2);
    let right = g
        .ground_reactions
        .iter()
        .find(|r| r.side == Some(Side::Right))
        .unwrap();
    let left = g
        .ground_reactions
        .iter()
        .find(|r| r.side == Some(Side::Left))
        .unwrap();
    assert_eq!(right.rate_hz, 600.0);
    assert_eq!(left.len(), 1501);
    let mean_vertical: f64 = (0..right.len())
        .map(|i| right.force_n[i].y + left.force_n[i].y)
        .sum::<f64>()
        / right.len() as f64;
    assert!(
        (mean_vertical - 715.4).abs() < 0.01 * 715.4,
        "mean total vertical GRF {mean_vertical} N"
    );
    // COP is gated on the vertical force.
    for i in 0..right.len() {
        assert_eq!(right.cop_m[i].is_finite(), right.force_n[i].y > 20.0);
    }
}

#[test]
fn bvh_counts_and_forward_kinematics_by_hand() {
    let t = open("131_01.bvh");
    let sk = t.skeleton.as_ref().unwrap();
    assert_eq!(sk.joint_count(), 31);
    assert_eq!(t.frames(), 994);
    assert_eq!(t.point_rate_hz, 120.0);
    assert_eq!(t.vertical_axis, Axis::Y);

    // Frame 0 by hand: Hips (6 channels: X Y Z position, Z Y X rotation), LHipJoint (offset 0),
    // LeftHip (offset 1.24777 −1.64261 0.71711), LeftKnee (offset 2.49329 −6.85026 0): the knee
    // is at Hips.T + R_hips·(R_lhj·(offset_lefthip + R_lefthip·offset_leftknee)).
    let text = std::fs::read_to_string(data("131_01.bvh")).unwrap();
    let motion = text.split("Frame Time:").nth(1).unwrap();
    let v: Vec<f64> = motion
        .lines()
        .nth(1)
        .unwrap()
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    let zyx = |z: f64, y: f64, x: f64| {
        DMat3::from_rotation_z(z.to_radians())
            * DMat3::from_rotation_y(y.to_radians())
            * DMat3::from_rotation_x(x.to_radians())
    };
    let hips_t = DVec3::new(v[0], v[1], v[2]);
    let r_hips = zyx(v[3], v[4], v[5]);
    let r_lhj = zyx(v[6], v[7], v[8]);
    let r_lhip = zyx(v[9], v[10], v[11]);
    let off_lhip = DVec3::new(1.24777, -1.64261, 0.71711);
    let off_lknee = DVec3::new(2.49329, -6.85026, 0.0);
    let lhip = hips_t + r_hips * r_lhj * off_lhip;
    let lknee = hips_t + r_hips * r_lhj * (off_lhip + r_lhip * off_lknee);
    let unit = 0.056444;
    let got_hip = t.markers.at(0, t.markers.find("LeftHip").unwrap());
    let got_knee = t.markers.at(0, t.markers.find("LeftKnee").unwrap());
    assert!(
        (got_hip - lhip * unit).length() < 1e-9,
        "{got_hip} vs {}",
        lhip * unit
    );
    assert!(
        (got_knee - lknee * unit).length() < 1e-9,
        "{got_knee} vs {}",
        lknee * unit
    );
    assert!(t.warnings.iter().any(|w| w.contains("CMU")));
}

#[test]
fn inspect_json_has_the_documented_keys() {
    let t = open("walking2.c3d");
    let j = serde_json::to_value(locoproof::trial::summary::of(&t)).unwrap();
    for key in [
        "format",
        "frames",
        "point_rate_hz",
        "first_frame_time_s",
        "vertical_axis",
        "markers",
        "analog_rate_hz",
        "force_plates",
        "events",
        "subject",
        "missing_fraction",
    ] {
        assert!(j.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(j["format"], "c3d");
    assert_eq!(j["vertical_axis"], "z");
    assert_eq!(j["analog_rate_hz"], 2000.0);
    assert_eq!(j["force_plates"][0]["type"], 2);
    assert_eq!(
        j["force_plates"][0]["corners_m"].as_array().unwrap().len(),
        4
    );
    assert!(j["subject"]["mass_kg"].is_null());
}

#[test]
fn forces_csv_layout() {
    let t = open("walking2.c3d");
    let mut buf = Vec::new();
    locoproof::io::csv::write_forces(&t, &mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("time_s,fp1_fx_n,fp1_fy_n,fp1_fz_n,fp1_cop_x_m,fp1_cop_y_m,fp1_cop_z_m,fp1_free_moment_nm,fp2_fx_n"));
    assert_eq!(text.lines().count(), 1 + 9992);
    // An unloaded sample has an empty COP.
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(first.len(), 15);
    assert_eq!(first[4], "");
}

#[test]
fn baseline_correction_is_optional_and_removes_the_offset() {
    let mut opts = OpenOptions::default();
    opts.c3d.check = false;
    let raw = io::open(&data("walking2.c3d"), &opts).unwrap();
    opts.c3d.baseline_correction = true;
    let fixed = io::open(&data("walking2.c3d"), &opts).unwrap();
    // At the start nobody stands on the plates: raw Fz is about −14 N, corrected close to 0.
    let raw_fz = raw.ground_reactions[0].force_n[10].z;
    let fixed_fz = fixed.ground_reactions[0].force_n[10].z;
    assert!(raw_fz < -5.0, "raw {raw_fz}");
    assert!(fixed_fz.abs() < 3.0, "corrected {fixed_fz}");
}

#[test]
fn wrong_extension_still_opens_by_content() {
    let bytes = std::fs::read(data("subject01_walk1.trc")).unwrap();
    let t = io::read_bytes(Path::new("renamed.c3d"), &bytes, &OpenOptions::default()).unwrap();
    assert_eq!(t.format, Format::Trc);
    let c3d_bytes = std::fs::read(data("walking2.c3d")).unwrap();
    let t = io::read_bytes(
        Path::new("renamed.trc"),
        &c3d_bytes,
        &OpenOptions::default(),
    )
    .unwrap();
    assert_eq!(t.format, Format::C3d);
}

#[test]
fn c3d_parameters_are_kept_raw() {
    let bytes = std::fs::read(data("walking2.c3d")).unwrap();
    let f = c3d::parse_structure(&bytes).unwrap();
    let p = f.parameters.get("FORCE_PLATFORM", "CORNERS").unwrap();
    assert_eq!(p.dims, vec![3, 4, 2]);
    assert_eq!(f.processor, c3d::Processor::Intel);
    assert!(
        f.parameters.get("point", "labels").is_some(),
        "lookup is case-insensitive"
    );
}

/// The scaled Gait2354 model: masses and centres as OpenSim 4.6 reports them for this file.
#[test]
fn osim_model_reads_bodies_joints_and_markers() {
    use locoproof::io::osim;
    let text = std::fs::read_to_string(data("subject01_simbody.osim")).unwrap();
    let m = osim::parse(&text).unwrap();
    let mass = |b: &str| m.bodies.iter().find(|x| x.name == b).unwrap().mass_kg;
    assert!((mass("femur_r") - 8.98403823076288).abs() < 1e-9);
    assert!((mass("tibia_l") - 3.58100089669871).abs() < 1e-9);
    assert!((mass("torso") - 33.0684545650479).abs() < 1e-9);
    let total: f64 = m.bodies.iter().map(|b| b.mass_kg).sum();
    assert!((total - 72.6).abs() < 0.5, "total {total}");
    let hip = m.joint("hip_r").unwrap();
    assert_eq!(
        (hip.parent_body.as_str(), hip.child_body.as_str()),
        ("pelvis", "femur_r")
    );
    assert!(hip.fixed_centre);
    let want = glam::DVec3::new(-0.0724376, -0.0677245, 0.0855522);
    assert!((hip.centre_in_parent_m - want).length() < 1e-6);
    // The knee's translation follows its angle: no fixed centre.
    let knee = m.joint("knee_r").unwrap();
    assert!(!knee.fixed_centre);
    assert_eq!(knee.child_body, "tibia_r");
    assert_eq!(knee.centre_in_child_m, glam::DVec3::ZERO);
    let asis = m.markers.iter().find(|x| x.name == "R.ASIS").unwrap();
    assert_eq!(asis.body, "pelvis");
    assert!((asis.location_m - glam::DVec3::new(0.0228989, 0.0358624, 0.130116)).length() < 1e-9);
    assert_eq!(m.markers_on("pelvis").count(), 3);
}

/// Models other than Gait2354 name their joints otherwise (Rajagopal 2016's knee is
/// `walker_knee_r`, beside a `patellofemoral_r` from the same thigh): the legs' hips and knees are
/// found by name, else by the chain of bodies, and the same joints come out when every leg joint
/// is renamed.
#[test]
fn other_models_legs_are_found_by_their_chain() {
    use locoproof::io::osim;
    let read = |f: &str| std::fs::read_to_string(data(&format!("opensim-models/{f}"))).unwrap();
    let rajagopal = read("Rajagopal2016_no_forces.osim");
    let hamner = read("FullBodyModel_Hamner2010_v2_0_no_forces.osim");
    let mut renamed = rajagopal.clone();
    for j in ["hip_r", "hip_l", "walker_knee_r", "walker_knee_l"] {
        renamed = renamed.replace(
            &format!("Joint name=\"{j}\""),
            &format!("Joint name=\"j_{j}\""),
        );
    }
    for (text, prefix, knee) in [
        (&rajagopal, "", "walker_knee"),
        (&renamed, "j_", "walker_knee"),
        (&hamner, "", "knee"),
    ] {
        let m = osim::parse(text).unwrap();
        for side in ["r", "l"] {
            let hip = m.leg_joint("hip", side).unwrap();
            assert_eq!(hip.name, format!("{prefix}hip_{side}"));
            assert_eq!(
                (hip.parent_body.as_str(), hip.child_body.clone()),
                ("pelvis", format!("femur_{side}"))
            );
            let k = m.leg_joint("knee", side).unwrap();
            assert_eq!(k.name, format!("{prefix}{knee}_{side}"));
            assert_eq!(k.child_body, format!("tibia_{side}"));
        }
    }
    assert!(osim::parse(&rajagopal)
        .unwrap()
        .joint("patellofemoral_r")
        .is_some());
}

#[test]
fn osim_errors_say_what_is_wrong() {
    use locoproof::io::osim;
    let e = osim::parse("<OpenSimDocument><Model name='x'><BodySet><objects><Body name='b'><mass>heavy</mass></Body></objects></BodySet></Model></OpenSimDocument>")
        .unwrap_err()
        .to_string();
    assert!(e.contains("body 'b'") && e.contains("mass"), "{e}");
    let e = osim::parse("<Model><BodySet>").unwrap_err().to_string();
    assert!(e.contains("not an OpenSim model"), "{e}");
    let text = std::fs::read_to_string(data("subject01_simbody.osim")).unwrap();
    let cut = text.replace(
        "<location>0.0228989 0.035862400000000003 0.13011600000000001</location>",
        "<location>0.02 nan</location>",
    );
    let e = osim::parse(&cut).unwrap_err().to_string();
    assert!(e.contains("marker 'R.ASIS'"), "{e}");
}

/// Same values, NaN where the other is NaN.
fn same_markers(a: &Trial, b: &Trial, tol_m: f64, what: &str) {
    assert_eq!(a.markers.labels, b.markers.labels, "{what}");
    assert_eq!(a.frames(), b.frames(), "{what}");
    for (i, (p, q)) in a
        .markers
        .positions_m
        .iter()
        .zip(&b.markers.positions_m)
        .enumerate()
    {
        let ok = (p.is_nan() && q.is_nan()) || (*p - *q).length() <= tol_m;
        assert!(ok, "{what}: sample {i}: {p} vs {q}");
    }
}

/// A C3D read from the disk in batches of frames (`io::open`) gives exactly what the whole
/// file read in memory gives: markers, analog, plates, events.
#[test]
fn c3d_from_the_disk_equals_c3d_in_memory() {
    for name in ["walking2.c3d", "walking2_decreal.c3d", "walking2_mips.c3d"] {
        let path = data(name);
        let disk = open(name);
        let bytes = std::fs::read(&path).unwrap();
        let mem = c3d::read(&bytes, &c3d::ReadOptions::default()).unwrap();
        same_markers(&disk, &mem, 0.0, name);
        let (a, b) = (disk.analog.unwrap(), mem.analog.unwrap());
        assert_eq!(a.samples, b.samples, "{name}");
        assert_eq!(disk.ground_reactions.len(), mem.ground_reactions.len());
        for (g, h) in disk.ground_reactions.iter().zip(&mem.ground_reactions) {
            assert_eq!(g.force_n, h.force_n, "{name}");
        }
        assert_eq!(disk.events, mem.events, "{name}");
    }
}

/// `c3d::write_points` writes what `c3d::read` reads back (within f32 precision), labels and
/// rate included; a trial of more than 65535 frames keeps its length through
/// TRIAL:ACTUAL_START_FIELD/ACTUAL_END_FIELD.
#[test]
fn c3d_points_round_trip_and_long_trials() {
    let t = open("walking2.c3d");
    let mut b = Vec::new();
    c3d::write_points(&t, &mut b).unwrap();
    let back = c3d::read(&b, &c3d::ReadOptions::default()).unwrap();
    same_markers(&back, &t, 1e-4, "walking2 round trip");
    assert_eq!(back.point_rate_hz, t.point_rate_hz);
    assert_eq!(back.vertical_axis, t.vertical_axis);
    assert!((back.first_frame_time_s - t.first_frame_time_s).abs() < 1e-9);
    let mut long = Trial::empty(Format::C3d);
    long.point_rate_hz = 100.0;
    long.markers = locoproof::trial::Markers::new(vec!["A".into(), "B".into()], 70_000);
    for f in 0..70_000 {
        long.markers
            .set(f, 0, DVec3::new(f as f64 * 1e-3, 1.0, 2.0));
        if f % 3 != 0 {
            long.markers
                .set(f, 1, DVec3::new(0.5, 0.5, f as f64 * 1e-4));
        }
    }
    let mut b = Vec::new();
    c3d::write_points(&long, &mut b).unwrap();
    let back = c3d::read(&b, &c3d::ReadOptions::default()).unwrap();
    same_markers(&back, &long, 1e-4, "70,000 frames");
}

/// The TRC reader parses blocks of rows in parallel pieces: a file of many blocks and pieces
/// (the sample repeated to 20,000 frames, 24 MB) reads back what was written, with `\n` and
/// `\r\n` line ends alike.
#[test]
fn trc_parallel_blocks_read_back_what_was_written() {
    let walk = open("subject01_walk1.trc");
    let long = locoproof::cli::bench::repeat_trial(&walk, 20_000);
    let text = locoproof::io::trc::write(&long);
    assert!(
        text.len() > 16 << 20,
        "{} bytes: more than two blocks",
        text.len()
    );
    let back = locoproof::io::trc::read(&text).unwrap();
    same_markers(&back, &long, 1e-8, "TRC 20,000 frames");
    let crlf = text.replace('\n', "\r\n");
    let back = locoproof::io::trc::read(&crlf).unwrap();
    same_markers(&back, &long, 1e-8, "TRC with CRLF");
}

/// A glTF and the same document as a GLB read alike; a `.gltf` whose buffer is a `.bin` beside
/// it (the URI percent-encoded) opens from the disk.
#[test]
fn gltf_text_glb_and_bin_beside_read_alike() {
    let seeds = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds/gltf");
    let read = |name: &str| {
        let p = seeds.join(name);
        io::read_bytes(&p, &std::fs::read(&p).unwrap(), &OpenOptions::default()).unwrap()
    };
    let glb = read("paths.glb");
    let text = read("paths.gltf");
    same_markers(&glb, &text, 0.0, "glb vs gltf");
    assert_eq!(glb.frames(), 4);
    assert_eq!(glb.markers.count(), 4);
    // The root's matrix puts it 0.9 m up at rest; its animated translation (y = 1) replaces
    // the matrix's.
    let root_y = glb.markers.at(0, 0).y;
    assert!((root_y - 1.0).abs() < 1e-6, "{root_y}");
    // The same document with the binary chunk as a file beside it.
    let dir = std::env::temp_dir().join(format!("locoproof-gltf-bin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bytes = std::fs::read(seeds.join("paths.glb")).unwrap();
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let mut doc: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let bin = &bytes[20 + json_len + 8..];
    std::fs::write(dir.join("the motion.bin"), bin).unwrap();
    doc["buffers"][0]["uri"] = "the%20motion.bin".into();
    let p = dir.join("paths.gltf");
    std::fs::write(&p, doc.to_string()).unwrap();
    let beside = io::open(&p, &OpenOptions::default()).unwrap();
    same_markers(&beside, &glb, 0.0, "gltf with a .bin beside");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The sample's reactions under each naming OpenSim's examples use (`ground_force_vx`,
/// `ground_force_r_vx`, `r_ground_force_vx`) and under an ExternalLoads XML's own identifiers
/// read the same, each on its foot; force-like columns that fit no naming are an error.
#[test]
fn mot_reactions_by_any_opensim_naming() {
    let text = std::fs::read_to_string(data("subject01_walk1_grf.mot")).unwrap();
    let xml = std::fs::read_to_string(data("subject01_walk1_grf.xml")).unwrap();
    let thr = OpenOptions::default().c3d.cop_threshold_n;
    let read = |t: &str, loads: &[mot::ExternalForce]| mot::read(t, loads, thr, Format::Mot);
    let reference = read(&text, &mot::external_loads(&xml))
        .unwrap()
        .ground_reactions;
    assert_eq!(reference.len(), 2);
    // The sample's own columns: right `ground_…`, left `1_ground_…`.
    let rename = |right: [&str; 3], left: [&str; 3]| {
        let (header, rows) = text.split_at(text.find("\ntime").unwrap() + 1);
        let (labels, rest) = rows.split_at(rows.find('\n').unwrap());
        let labels = labels
            .split('\t')
            .map(|l| {
                for (i, from) in ["1_ground_force_v", "1_ground_force_p", "1_ground_torque_"]
                    .iter()
                    .enumerate()
                {
                    if let Some(axis) = l.strip_prefix(from) {
                        return format!("{}{axis}", left[i]);
                    }
                }
                for (i, from) in ["ground_force_v", "ground_force_p", "ground_torque_"]
                    .iter()
                    .enumerate()
                {
                    if let Some(axis) = l.strip_prefix(from) {
                        return format!("{}{axis}", right[i]);
                    }
                }
                l.to_string()
            })
            .collect::<Vec<_>>()
            .join("\t");
        format!("{header}{labels}{rest}")
    };
    let same = |got: &[locoproof::trial::GroundReaction], what: &str| {
        assert_eq!(got.len(), 2, "{what}");
        for side in [Side::Right, Side::Left] {
            let g = got.iter().find(|g| g.side == Some(side)).expect(what);
            let r = reference.iter().find(|g| g.side == Some(side)).unwrap();
            assert_eq!(g.force_n, r.force_n, "{what} {side:?}");
            let eq = |a: &[DVec3], b: &[DVec3]| {
                a.iter()
                    .zip(b)
                    .all(|(a, b)| a == b || (a.is_nan() && b.is_nan()))
            };
            assert!(eq(&g.cop_m, &r.cop_m), "{what} {side:?} COP");
            let m = g.free_moment_nm.iter().zip(&r.free_moment_nm);
            assert!(
                m.clone().all(|(a, b)| a == b || (a.is_nan() && b.is_nan())),
                "{what}"
            );
            assert!(
                m.filter(|(a, _)| a.is_finite()).count() > 100,
                "{what}: torques read"
            );
        }
    };
    let newer = rename(
        ["ground_force_r_v", "ground_force_r_p", "ground_torque_r_"],
        ["ground_force_l_v", "ground_force_l_p", "ground_torque_l_"],
    );
    same(
        &read(&newer, &[]).unwrap().ground_reactions,
        "ground_force_r_vx",
    );
    let prefixed = rename(
        ["r_ground_force_v", "r_ground_force_p", "r_ground_torque_"],
        ["l_ground_force_v", "l_ground_force_p", "l_ground_torque_"],
    );
    same(
        &read(&prefixed, &[]).unwrap().ground_reactions,
        "r_ground_force_vx",
    );
    // Identifiers no naming rule knows, given by the XML.
    let custom = rename(["FP1_F", "FP1_COP", "FP1_M"], ["FP2_F", "FP2_COP", "FP2_M"]);
    let custom_xml = xml
        .replace("1_ground_force_v", "FP2_F")
        .replace("1_ground_force_p", "FP2_COP")
        .replace("1_ground_torque_", "FP2_M")
        .replace("ground_force_v", "FP1_F")
        .replace("ground_force_p", "FP1_COP")
        .replace("ground_torque_", "FP1_M");
    same(
        &read(&custom, &mot::external_loads(&custom_xml))
            .unwrap()
            .ground_reactions,
        "XML identifiers",
    );
    // Without the XML those columns are force-like by nothing in their names: no reactions,
    // and no error (a marker-less table of other data). Named as forces, they are an error.
    assert!(read(&custom, &[]).unwrap().ground_reactions.is_empty());
    let unknown = rename(["R_GRF_", "R_COP_", "R_Tz_"], ["L_GRF_", "L_COP_", "L_Tz_"]);
    let e = read(&unknown, &[]).unwrap_err().to_string();
    assert!(
        e.contains("force-like columns that make no ground reaction"),
        "{e}"
    );
    assert!(e.contains("R_GRF_x"), "{e}");
}

/// OpenSim's TRC reader test files read as OpenSim reads them (TimeSeriesTableVec3, summarised
/// per marker in `tests/data/opensim-trc/opensim_reference.json`): frames, rate, labels, missing
/// frames per marker, and each marker's sums, first and last positions to 1e-9 relative; first
/// and last times to the microsecond. Six files are in the repository; the corpus's seventh is checked when
/// `../shared/data/gait-corpus/trc` (or `LOCOPROOF_CORPUS`/trc) is there.
#[test]
fn trc_dialects_read_as_opensim_reads_them() {
    let dir = data("opensim-trc");
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("opensim_reference.json")).unwrap())
            .unwrap();
    let corpus = std::env::var_os("LOCOPROOF_CORPUS")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/gait-corpus"))
        .join("trc");
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0);
    let mut checked = 0;
    for (file, r) in reference.as_object().unwrap() {
        let path = [dir.join(file), corpus.join(file)]
            .into_iter()
            .find(|p| p.is_file());
        let Some(path) = path else {
            assert!(!dir.join(file).exists());
            continue;
        };
        let t = io::open(&path, &OpenOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let scale = match r["units"].as_str() {
            Some("mm") => 0.001,
            _ => 1.0,
        };
        assert_eq!(t.frames() as u64, r["frames"].as_u64().unwrap(), "{file}");
        // OpenSim keeps DataRate as metadata and reads the Time column: the rate is DataRate's
        // unless the column steps at another (said).
        if !t
            .warnings
            .iter()
            .any(|w| w.contains("the column's rate is used"))
        {
            assert!(
                close(t.point_rate_hz, r["rate_hz"].as_f64().unwrap()),
                "{file}"
            );
        }
        // Times are the frame grid (the first time snapped to it): within the time column's
        // printed precision (a microsecond) of OpenSim's, which takes the column as written.
        let last_s = t.first_frame_time_s + (t.frames() - 1) as f64 / t.point_rate_hz;
        // A row off the grid (std_walking5's last) is said, and the frames stay even.
        let off_grid = t.warnings.iter().any(|w| w.contains("off the"));
        for (ours, theirs) in [
            (t.first_frame_time_s, "first_time_s"),
            (last_s, "last_time_s"),
        ] {
            let d = ours - r[theirs].as_f64().unwrap();
            assert!(
                d.abs() <= 1e-6 || (off_grid && theirs == "last_time_s"),
                "{file} {theirs}: {d}"
            );
        }
        if file == "std_walking5_markers.trc" {
            // DataRate says 250 Hz; the Time column, which OpenSim reads, steps by 0.04 s.
            assert_eq!(t.point_rate_hz, 25.0);
            assert!(off_grid, "{:?}", t.warnings);
        }
        let markers = r["markers"].as_array().unwrap();
        let labels: Vec<&str> = markers
            .iter()
            .map(|m| m["label"].as_str().unwrap())
            .collect();
        assert_eq!(t.markers.labels, labels, "{file}");
        for (k, m) in markers.iter().enumerate() {
            let track: Vec<DVec3> = (0..t.frames())
                .map(|f| t.markers.at(f, k) / scale)
                .collect();
            let missing = track.iter().filter(|p| !p.is_finite()).count();
            let what = format!("{file} {}", labels[k]);
            assert_eq!(
                missing as u64,
                m["missing_frames"].as_u64().unwrap(),
                "{what}"
            );
            let sum = track.iter().filter(|p| p.is_finite()).sum::<DVec3>();
            let sq: f64 = track
                .iter()
                .filter(|p| p.is_finite())
                .map(|p| p.length_squared())
                .sum();
            for i in 0..3 {
                assert!(close(sum[i], m["sum"][i].as_f64().unwrap()), "{what} sum");
            }
            assert!(
                close(sq, m["sum_sq"].as_f64().unwrap()),
                "{what} sum of squares"
            );
            for (end, p) in [("first", track[0]), ("last", track[track.len() - 1])] {
                for i in 0..3 {
                    match m[end][i].as_f64() {
                        Some(v) => assert!(close(p[i], v), "{what} {end}"),
                        None => assert!(p[i].is_nan(), "{what} {end}: NaN in OpenSim"),
                    }
                }
            }
        }
        checked += 1;
    }
    assert!(checked >= 5, "{checked} files checked");
    eprintln!(
        "{checked} of {} TRC dialect files checked",
        reference.as_object().unwrap().len()
    );
}

/// Every plate of every C3D of the corpus (when `../shared/data/gait-corpus/c3d` is here; our
/// own copies otherwise), its plates checked as every command checks them (a moment unit off by
/// 1000 corrected, a plate whose COP stays off refused): while a plate carries 150 N or more its
/// centre of pressure lies on it (its corners with 5 cm of margin), and over all the samples
/// where it carries a tenth of its peak and 50 N, 98 % do. (What strays: the first samples of a
/// contact, 61–139 N, up to 13 cm off in TYPE-2a/newwalk/TYPE-4a plate 1 and TYPE-3 plate 4:
/// the centre of pressure of a lightly loaded plate is imprecise.) In-sample: the 150 N and the
/// 98 % were chosen after seeing those strays on these very files.
#[test]
fn every_corpus_cop_lies_on_its_plate() {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/gait-corpus/c3d");
    let dir = if corpus.is_dir() {
        corpus
    } else {
        data("corpus")
    };
    let mut loaded = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let t = io::open(&path, &OpenOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let up = t.vertical_axis.unit();
        for (k, (plate, gr)) in t.force_plates.iter().zip(&t.ground_reactions).enumerate() {
            let what = format!("{} plate {}", path.display(), k + 1);
            if let Some(share) = locoproof::io::forceplate::cop_on_plate_share(plate, gr, up) {
                loaded += 1;
                assert!(
                    share >= 0.98,
                    "{what}: {share} of the loaded COP on the plate"
                );
                let (off_m, n) = beyond_plate_m(plate, gr, up, 150.0);
                assert!(
                    n > 0 && off_m <= 0.05,
                    "{what}: {off_m} m off over {n} samples"
                );
            }
        }
    }
    assert!(loaded >= 2, "{loaded} loaded plates");
}

/// Over the samples where a plate carries more than `min_n`: how far its COP goes beyond the
/// plate's edge at most, m (0 when it stays on it), and how many samples that counts.
fn beyond_plate_m(
    plate: &locoproof::trial::ForcePlate,
    gr: &locoproof::trial::GroundReaction,
    up: DVec3,
    min_n: f64,
) -> (f64, usize) {
    let c = &plate.corners_m;
    let centre = plate.centre_m();
    let flat = |x: DVec3| x - up * x.dot(up);
    let (ax, ay) = (flat(c[0] - c[1]), flat(c[0] - c[3]));
    let (ux, uy) = (ax.normalize(), ay.normalize());
    let (hx, hy) = (ax.length() / 2.0, ay.length() / 2.0);
    let (mut worst, mut n) = (0.0f64, 0);
    for (f, p) in gr.force_n.iter().zip(&gr.cop_m) {
        if f.dot(up) > min_n && p.is_finite() {
            n += 1;
            let d = flat(*p - centre);
            let out = (d.dot(ux).abs() - hx)
                .max(0.0)
                .hypot((d.dot(uy).abs() - hy).max(0.0));
            worst = worst.max(out);
        }
    }
    (worst, n)
}

/// `--grf` for a trial with plates of its own: the trial's plates are used and the force file
/// is said to be unused (never silently dropped).
#[test]
fn a_force_file_for_a_trial_with_its_own_plates_is_said_unused() {
    let t = locoproof::io::open_capture(
        &common::data("walking2.c3d"),
        Some(&common::data("hamner/subject02_running_grf.mot")),
        &locoproof::io::OpenOptions::default(),
    )
    .unwrap();
    assert_eq!(t.ground_reactions.len(), 2);
    assert!(t.ground_reactions_file.is_none());
    assert!(
        t.warnings
            .iter()
            .any(|w| w.starts_with("subject02_running_grf.mot: not used")),
        "{:?}",
        t.warnings
    );
}
