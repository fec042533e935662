//! The `analyze --json` document's per-frame series are the analysis's own numbers: the time
//! column reads back to the same bits, every load and moment to the bits of its text read back
//! (0.0001 N or N·m steps: what the document promises, `analysis_doc::as_written`); loads in the
//! joint frames are the lab loads resolved in the proximal segment's frame, to half a step; `--every N` keeps frames 0, N,
//! 2N…; `--summary` leaves the series out and keeps the rest.

use std::path::Path;
use std::process::Command;

use glam::DVec3;
use locoproof::dynamics::analysis::{self, AnalysisOptions};
use locoproof::dynamics::joints::SegmentFrames;
use locoproof::io::{self, OpenOptions};
use locoproof::report::analysis_doc::{as_written, LOAD_STEP};
use serde_json::Value;

fn sample() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/samples/subject01_walk1.trc")
}

fn analyze_json(extra: &[&str]) -> Value {
    analyze_file_json(&sample(), extra)
}

fn analyze_file_json(file: &Path, extra: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_locoproof"))
        .arg("analyze")
        .arg(file)
        .arg("--json")
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn vec3(v: &Value) -> DVec3 {
    let f = |k: usize| v[k].as_f64().unwrap_or(f64::NAN);
    DVec3::new(f(0), f(1), f(2))
}

/// `a`, read from the document, is `b` written to its 0.0001 step and read back, to the bit;
/// NaN (written null) where `b` is NaN.
fn same(a: DVec3, b: DVec3, what: &str) {
    for (x, y) in a.to_array().into_iter().zip(b.to_array()) {
        assert!(
            x.to_bits() == as_written(y).to_bits() || (x.is_nan() && y.is_nan()),
            "{what}: {a} vs {b}"
        );
    }
}

#[test]
fn the_series_are_the_analysis_numbers() {
    let doc = analyze_json(&[]);
    let t = io::open_capture(&sample(), None, &OpenOptions::default()).unwrap();
    let a = analysis::analyze(&t, &AnalysisOptions::default()).unwrap();
    let n = a.time_s.len();
    assert_eq!(doc["frames"], n);
    let times = doc["time_s"].as_array().unwrap();
    assert_eq!(times.len(), n);
    for (i, v) in times.iter().enumerate() {
        assert_eq!(v.as_f64().unwrap().to_bits(), a.time_s[i].to_bits());
    }
    let grf = &doc["grf"];
    for i in 0..n {
        same(
            vec3(&grf["estimated"]["left"][i]),
            a.estimate.left_n[i],
            "left GRF",
        );
        same(
            vec3(&grf["estimated"]["right"][i]),
            a.estimate.right_n[i],
            "right GRF",
        );
        let m = a.measured.as_ref().unwrap();
        same(
            vec3(&grf["measured"]["left"][i]),
            m.left[i],
            "measured left",
        );
    }
    for (side, sg) in [
        ("left", &a.moments_estimated.0),
        ("right", &a.moments_estimated.1),
    ] {
        let knee = doc["moments"]["estimated"][side]["knee"]
            .as_array()
            .unwrap();
        assert_eq!(knee.len(), n);
        for (v, want) in knee.iter().zip(&sg.knee) {
            let x = v.as_f64().unwrap_or(f64::NAN);
            assert!(x.to_bits() == as_written(*want).to_bits() || (x.is_nan() && want.is_nan()));
        }
    }
    // Joint loads: in the lab as computed, and in the proximal segment's frame.
    let frames = SegmentFrames::new(&a.model, a.up);
    let joints = &doc["joints"]["estimated"];
    assert_eq!(joints.as_object().unwrap().len(), a.joints_estimated.len());
    for j in &a.joints_estimated {
        let d = &joints[&j.name];
        let (force_joint, moment_joint) = j.in_joint_frame(&frames);
        for i in 0..n {
            same(vec3(&d["force_n"][i]), j.force_n[i], &j.name);
            let (want_f, want_m) = (force_joint[i], moment_joint[i]);
            let (got_f, got_m) = (vec3(&d["force_joint_n"][i]), vec3(&d["moment_joint_nm"][i]));
            for (got, want) in [(got_f, want_f), (got_m, want_m)] {
                assert!(
                    // Resolved, then written to the step: half a step in each component.
                    (got - want).abs().max_element() <= 0.5 * LOAD_STEP + 1e-12 * want.length()
                        || (got.is_nan() && want.is_nan()),
                    "{} frame {i}: {got} vs {want}",
                    j.name
                );
            }
        }
    }
}

/// The document says the cut-off the centres were low-passed at: the option's 6 Hz on a walk,
/// the running cut-off (12 Hz) on Hamner's run, which the analysis tracks again at it.
#[test]
fn the_document_says_the_cut_off_used() {
    assert_eq!(analyze_json(&["--summary"])["cutoff_hz"], 6.0);
    let run = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/hamner/subject02_running.trc");
    let doc = analyze_file_json(&run, &["--summary"]);
    assert_eq!(doc["gait"]["kind"], "running", "{}", doc["gait"]);
    assert_eq!(doc["cutoff_hz"], 12.0);
}

#[test]
fn every_and_summary_thin_the_document() {
    let full = analyze_json(&[]);
    let thin = analyze_json(&["--every", "10"]);
    let n = full["frames"].as_u64().unwrap() as usize;
    assert_eq!(thin["every"], 10);
    assert!(full["joints"]["estimated"]["r_knee"]["moment_joint_nm"].is_array());
    let t = thin["time_s"].as_array().unwrap();
    assert_eq!(t.len(), n.div_ceil(10));
    for (j, v) in t.iter().enumerate() {
        assert_eq!(v, &full["time_s"][j * 10]);
        assert_eq!(
            thin["grf"]["estimated"]["right"][j],
            full["grf"]["estimated"]["right"][j * 10]
        );
        assert_eq!(
            thin["joints"]["estimated"]["r_knee"]["moment_joint_nm"][j],
            full["joints"]["estimated"]["r_knee"]["moment_joint_nm"][j * 10]
        );
    }
    let summary = analyze_json(&["--summary"]);
    for key in ["time_s", "grf", "moments", "joints", "residuals"] {
        assert!(summary.get(key).is_none(), "{key} in the summary");
    }
    for key in ["mass_kg", "events", "validation", "plates", "gait", "notes"] {
        assert_eq!(summary[key], full[key], "{key}");
    }
}

/// The streamed compact writer (what `analyze --json-out` uses for long trials) writes the same
/// bytes as serde's compact writer, whole and thinned, with and without plates.
#[test]
fn the_streamed_document_is_the_serialized_one() {
    use locoproof::report::analysis_doc::{AnalysisDoc, DocOptions};
    let t = io::open_capture(&sample(), None, &OpenOptions::default()).unwrap();
    for plates in [true, false] {
        let t = if plates {
            t.clone()
        } else {
            t.clone().without_plates()
        };
        let a = analysis::analyze(&t, &AnalysisOptions::default()).unwrap();
        assert_eq!(a.measured.is_some(), plates);
        for (every, summary) in [(1, false), (7, false), (1, true)] {
            let doc = AnalysisDoc {
                a: &a,
                opts: DocOptions { every, summary },
            };
            let mut streamed = Vec::new();
            doc.write_compact(&mut streamed).unwrap();
            let serialized = serde_json::to_vec(&doc).unwrap();
            assert!(
                streamed == serialized,
                "every {every}, summary {summary}, plates {}: {} vs {} bytes",
                plates,
                streamed.len(),
                serialized.len()
            );
        }
    }
}

/// The frames the document resolves joint loads in, made once per segment and shared down a
/// chain (`LazyFrames::series`), are those made one frame at a time from the trunk down
/// (`ResolvedFrame::frame`), to the bit, with every frame and every third; a segment made
/// for the joint below it is reused, not made again.
#[test]
fn shared_segment_frames_are_the_frames_made_one_by_one() {
    use locoproof::dynamics::joints::{LazyFrames, MadeFrames};
    let t = io::open_capture(&sample(), None, &OpenOptions::default()).unwrap();
    let a = analysis::analyze(&t, &AnalysisOptions::default()).unwrap();
    let frames = LazyFrames::new(&a.model, a.up);
    let n_all = a.time_s.len();
    let bits = |m: glam::DMat3| m.to_cols_array().map(f64::to_bits);
    for every in [1, 3] {
        let n = n_all.div_ceil(every);
        let mut made = MadeFrames::new();
        // The shank first: its chain (trunk, thigh, shank) is made and kept.
        for segment in ["l_shank", "l_thigh", "trunk", "r_forearm", "r_upper_arm"] {
            let before = made.len();
            let got = frames.series(segment, every, n, &mut made).unwrap();
            if segment != "l_shank" && segment != "r_forearm" {
                assert_eq!(made.len(), before, "{segment}: made again");
            }
            let one = frames.resolve(segment).unwrap();
            assert_eq!(got.len(), n);
            for (j, m) in got.iter().enumerate() {
                assert_eq!(bits(*m), bits(one.frame(j * every)), "{segment} frame {j}");
            }
        }
        assert!(frames
            .series("no_such_segment", every, n, &mut made)
            .is_none());
    }
}
