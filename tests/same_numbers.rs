//! The same trial gives the same numbers everywhere (issue 14): the sample `subject01_walk1`
//! read from disk by `analyze`, by `sweep` (the original it reports), embedded in the binary,
//! and in the window (its sample and the same file opened from disk). Compared: the mass and
//! where it came from, both feet's events, the GRF RMS against the plates (per cent of body
//! weight, stance frames) and the verdict.

use std::path::{Path, PathBuf};
use std::process::Command;

use locoproof::dynamics::analysis::{self, Analysis, AnalysisOptions};
use serde_json::{json, Value};

fn sample_on_disk() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/samples/subject01_walk1.trc")
}

fn run(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_locoproof"))
        .args(args)
        .output()
        .expect("run locoproof");
    assert!(
        out.status.success(),
        "locoproof {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// What must agree, as `analyze --json` writes it.
fn figures(doc: &Value) -> Value {
    let v = &doc["validation"];
    json!({
        "mass_kg": doc["mass_kg"],
        "mass_source": doc["mass_source"],
        "events": doc["events"],
        "rmse_bw": v["rmse_bw"],
        "verdict": v["verdict"],
    })
}

/// The same figures of an analysis in memory.
fn figures_of(a: &Analysis) -> Value {
    json!({
        "mass_kg": a.model.body.mass_kg,
        "mass_source": a.model.body.mass_source,
        "events": {"method": a.events_method, "left": a.events.left, "right": a.events.right},
        "rmse_bw": a.validation.rmse.as_ref().map(|r| json!({"left": r.left_bw, "right": r.right_bw})),
        "verdict": a.validation.verdict,
    })
}

fn analyze_from_disk() -> Value {
    let file = sample_on_disk();
    let text = run(&["analyze", file.to_str().unwrap(), "--json", "--summary"]);
    let doc: Value = serde_json::from_str(&text).expect("analyze --json is JSON");
    figures(&doc)
}

/// Numbers equal to the last few bits: the same arithmetic in the same order gives the same
/// result, and JSON keeps 17 significant digits.
fn assert_same(a: &Value, b: &Value, what: &str) {
    fn walk(a: &Value, b: &Value, at: &str, what: &str) {
        match (a, b) {
            (Value::Number(x), Value::Number(y)) => {
                let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
                assert!(
                    (x - y).abs() <= 1e-9 * x.abs().max(1.0),
                    "{what}: {at} is {y}, analyze gives {x}"
                );
            }
            (Value::Array(x), Value::Array(y)) => {
                assert_eq!(x.len(), y.len(), "{what}: {at} has another length");
                for (i, (p, q)) in x.iter().zip(y).enumerate() {
                    walk(p, q, &format!("{at}[{i}]"), what);
                }
            }
            (Value::Object(x), Value::Object(y)) => {
                assert_eq!(
                    x.keys().collect::<Vec<_>>(),
                    y.keys().collect::<Vec<_>>(),
                    "{what}: {at} has other fields"
                );
                for (k, p) in x {
                    walk(p, &y[k], &format!("{at}.{k}"), what);
                }
            }
            _ => assert_eq!(a, b, "{what}: {at} differs"),
        }
    }
    walk(a, b, "", what);
}

#[test]
fn analyze_and_the_embedded_sample_agree() {
    let disk = analyze_from_disk();
    // The figures are there to compare: the plates weighed the subject and measured both feet.
    assert_eq!(disk["mass_source"], "plates", "{disk}");
    let mass = disk["mass_kg"].as_f64().unwrap();
    assert!((60.0..85.0).contains(&mass), "{disk}");
    assert!(disk["rmse_bw"]["left"][0].as_f64().unwrap() > 0.0, "{disk}");
    assert!(!disk["events"]["left"]["heel_strike"]
        .as_array()
        .unwrap()
        .is_empty());

    let trial = locoproof::samples::sample().unwrap();
    let a = analysis::analyze(&trial, &AnalysisOptions::default()).unwrap();
    assert_same(&disk, &figures_of(&a), "the embedded sample");
}

#[test]
fn sweep_reports_the_original_as_analyze_does() {
    let disk = analyze_from_disk();
    let out = std::env::temp_dir().join(format!("locoproof-same-sweep-{}", std::process::id()));
    let file = sample_on_disk();
    run(&[
        "sweep",
        file.to_str().unwrap(),
        "--param",
        "scale",
        "--values",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    let original = &doc["original"];
    assert_same(
        &disk,
        &json!({
            "mass_kg": original["mass_kg"],
            "mass_source": original["mass_source"],
            "events": original["events"],
            "rmse_bw": original["rmse_bw"],
            "verdict": original["verdict"],
        }),
        "sweep's original",
    );
    // Scale 1 is the original motion with the original's mass.
    let row = &doc["values"][0];
    assert_eq!(row["value"].as_f64(), Some(1.0));
    assert_same(&disk["mass_kg"], &row["mass_kg"], "sweep's value 1");
}

#[cfg(feature = "gui")]
#[test]
fn the_window_gives_what_analyze_gives() {
    let disk = analyze_from_disk();
    let data_dir = std::env::temp_dir().join(format!("locoproof-same-ui-{}", std::process::id()));
    std::fs::create_dir_all(&data_dir).unwrap();
    // The window's own sample, then the file from disk (its session written to a copy's folder).
    let copy_dir = data_dir.join("trial");
    std::fs::create_dir_all(&copy_dir).unwrap();
    for f in [
        "subject01_walk1.trc",
        "subject01_walk1_grf.mot",
        "subject01_walk1_grf.xml",
    ] {
        std::fs::copy(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("assets/samples")
                .join(f),
            copy_dir.join(f),
        )
        .unwrap();
    }
    for (what, file) in [
        ("the window's sample", None),
        (
            "the window on the file",
            Some(copy_dir.join("subject01_walk1.trc")),
        ),
    ] {
        let mut app = locoproof::ui::App::with_data_dir(file, Some(data_dir.clone()));
        app.shared.analyse();
        let l = app.shared.loaded.as_ref().expect("a trial on screen");
        let a = l.analysis.as_ref().unwrap().as_ref().unwrap();
        assert_same(&disk, &figures_of(a), what);
    }
    let _ = std::fs::remove_dir_all(&data_dir);
}
