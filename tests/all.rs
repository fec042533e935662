//! Every integration test in one binary: one link instead of one per file (issue 28: the CI's
//! time on two cores). Each file of `tests/` stays what it was, a module here; `cargo test --test
//! all plausibility::` runs one file's tests. A file not named here would not run:
//! `every_test_file_is_a_module_here` fails on it.

// Each file declares the shared helpers it uses (`mod common;`), as it did as a binary of its own.
#![allow(clippy::duplicate_mod)]

#[path = "accuracy.rs"]
mod accuracy;
#[path = "accuracy_moments.rs"]
mod accuracy_moments;
#[path = "adapt.rs"]
mod adapt;
#[path = "bvh_rigs.rs"]
mod bvh_rigs;
#[path = "c3d_cases.rs"]
mod c3d_cases;
#[path = "cast.rs"]
mod cast;
#[path = "circuits.rs"]
mod circuits;
#[path = "dynamics.rs"]
mod dynamics;
#[path = "events.rs"]
mod events;
#[path = "events_learned.rs"]
mod events_learned;
#[path = "functional_centres.rs"]
mod functional_centres;
#[path = "fuzz_regressions.rs"]
mod fuzz_regressions;
#[path = "hostile.rs"]
mod hostile;
#[path = "hostile_mutants.rs"]
mod hostile_mutants;
#[path = "hostile_survey.rs"]
mod hostile_survey;
#[path = "json_doc.rs"]
mod json_doc;
#[path = "layers.rs"]
mod layers;
#[path = "markers_layouts.rs"]
mod markers_layouts;
#[path = "markers_wild.rs"]
mod markers_wild;
#[path = "model.rs"]
mod model;
#[path = "norms.rs"]
mod norms;
#[path = "offscreen.rs"]
mod offscreen;
#[path = "plate_bookkeeping.rs"]
mod plate_bookkeeping;
#[path = "plausibility.rs"]
mod plausibility;
#[path = "readers.rs"]
mod readers;
#[path = "real_sessions.rs"]
mod real_sessions;
#[path = "running_clusters.rs"]
mod running_clusters;
#[path = "same_numbers.rs"]
mod same_numbers;
#[path = "saturated_plates.rs"]
mod saturated_plates;
#[path = "shaders.rs"]
mod shaders;
#[path = "standing.rs"]
mod standing;
#[path = "survey.rs"]
mod survey;
#[path = "text_cases.rs"]
mod text_cases;
#[path = "truncations.rs"]
mod truncations;
#[path = "tsp.rs"]
mod tsp;
#[path = "ui_events_flow.rs"]
mod ui_events_flow;
#[path = "ui_gaitlab.rs"]
mod ui_gaitlab;
#[path = "ui_labelling.rs"]
mod ui_labelling;
#[path = "ui_panels.rs"]
mod ui_panels;
#[path = "ui_plots.rs"]
mod ui_plots;
#[path = "ui_window.rs"]
mod ui_window;
#[path = "verdict.rs"]
mod verdict;

/// Each `tests/*.rs` file is a module of this binary (Cargo.toml has `autotests = false`).
#[test]
fn every_test_file_is_a_module_here() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let me = std::fs::read_to_string(dir.join("all.rs")).unwrap();
    for e in std::fs::read_dir(&dir).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if let Some(stem) = name.strip_suffix(".rs").filter(|s| *s != "all") {
            assert!(
                me.contains(&format!("#[path = \"{name}\"]\nmod {stem};")),
                "tests/{name} is not a module of tests/all.rs: its tests would not run"
            );
        }
    }
}
