//! The normative bands of the gait-cycle plots (`assets/norms/corpus_walks.json`): the stored
//! file is what `report::norms::compute` makes from the corpus, its knee band has a walk's shape,
//! and walking2's knee angle (walking2 is not one of the band's trials: out of sample) lies mostly
//! inside it. `cargo test --test all norms::write_the_stored_norms -- --ignored` writes the file.

use std::path::{Path, PathBuf};

use locoproof::events::cycles::{self, CycleStats, Norms};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The corpus, when this machine has it (CI has shared/ beside the clone).
fn corpus() -> Option<PathBuf> {
    let p = root().join("../shared/data/gait-corpus");
    p.join("MANIFEST.tsv").exists().then_some(p)
}

/// Writes the stored norms (run by hand after a change of the analysis or the corpus).
#[test]
#[ignore = "writes assets/norms/corpus_walks.json"]
fn write_the_stored_norms() {
    let norms = locoproof::report::norms::compute(&corpus().expect("the corpus")).unwrap();
    for t in &norms.trials {
        eprintln!(
            "{}: {} left and {} right cycles ({})",
            t.file, t.left_cycles, t.right_cycles, t.events
        );
    }
    for (f, why) in &norms.excluded {
        eprintln!("left out {f}: {why}");
    }
    let mut text = serde_json::to_string_pretty(&norms).unwrap();
    text.push('\n');
    std::fs::write(root().join("assets/norms/corpus_walks.json"), text).unwrap();
}

/// The stored file is what the computation gives today, trial list and bands.
#[test]
fn the_stored_norms_are_what_the_computation_gives() {
    let Some(dir) = corpus() else {
        eprintln!("no corpus on this machine: not compared");
        return;
    };
    let stored = Norms::stored().unwrap();
    let made = locoproof::report::norms::compute(&dir).unwrap();
    assert_eq!(stored.trials, made.trials);
    assert_eq!(stored.excluded, made.excluded);
    assert_eq!(stored.name, made.name);
    assert_eq!(stored.bands.len(), made.bands.len());
    for (a, b) in stored.bands.iter().zip(&made.bands) {
        assert_eq!(a.quantity, b.quantity);
        assert_eq!(a.stats.cycles, b.stats.cycles);
        for (x, y) in a.stats.mean.iter().zip(&b.stats.mean) {
            assert!((x - y).abs() < 1e-9, "{}: {x} stored, {y} made", a.quantity);
        }
        for (x, y) in a.stats.sd.iter().zip(&b.stats.sd) {
            assert!(
                (x - y).abs() < 1e-9,
                "{}: SD {x} stored, {y} made",
                a.quantity
            );
        }
    }
}

/// The stored bands: the three sagittal angles, from at least two trials; the knee's mean peaks
/// in swing (60–100 % of the cycle) at 50–75° of flexion (a walk's knee, Perry & Burnfield:
/// about 60°); every SD positive and finite. (The SDs are wide, up to about 40° at the knee: six
/// cycles of three labs' trials, whose offsets differ; said in the report, not hidden here.)
#[test]
fn the_stored_knee_band_has_a_walks_shape() {
    let n = Norms::stored().unwrap();
    assert!(n.trials.len() >= 2, "{} trials", n.trials.len());
    assert_eq!(n.name, format!("corpus walks ({} trials)", n.trials.len()));
    for q in [
        "hip_flexion_deg",
        "knee_flexion_deg",
        "ankle_dorsiflexion_deg",
    ] {
        let b = n.band(q).unwrap_or_else(|| panic!("no band of {q}"));
        assert_eq!(b.stats.mean.len(), cycles::CYCLE_POINTS);
        assert!(
            b.stats.sd.iter().all(|s| *s > 0.0 && s.is_finite()),
            "{q}: {:?}",
            b.stats.sd
        );
    }
    let knee = &n.band("knee_flexion_deg").unwrap().stats;
    let swing = knee.mean[60..]
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (50.0..=75.0).contains(&swing),
        "knee peak in swing {swing:.1}°"
    );
}

/// walking2 (not a band trial: out of sample), analysed as `analyze` does, its knee angle cut
/// by the detected heel strikes: the mean over its cycles lies inside the drawn band (mean ± 1 SD)
/// over at least half of the cycle, and inside mean ± 2 SD over at least 80 % (bounds set before
/// looking at walking2's figure).
#[test]
fn walking2_knee_lies_mostly_inside_the_band() {
    let n = Norms::stored().unwrap();
    assert!(n.trials.iter().all(|t| !t.file.contains("walking2")));
    let knee = &n.band("knee_flexion_deg").unwrap().stats;
    let t = locoproof::io::open_capture(
        &root().join("tests/data/walking2.c3d"),
        None,
        &locoproof::io::OpenOptions::default(),
    )
    .unwrap();
    let a = locoproof::dynamics::analysis::analyze(&t, &Default::default()).unwrap();
    let mut all = Vec::new();
    for (hs, v) in [
        (
            &a.events.left.heel_strike,
            &a.model.angles.left.knee_flexion_deg,
        ),
        (
            &a.events.right.heel_strike,
            &a.model.angles.right.knee_flexion_deg,
        ),
    ] {
        all.extend(
            cycles::cut(&a.time_s, v, hs)
                .into_iter()
                .filter(|c| c.complete()),
        );
    }
    let mean = CycleStats::of(&all).expect("a complete cycle of walking2");
    let one = knee.fraction_inside(&mean.mean, 1.0);
    let two = knee.fraction_inside(&mean.mean, 2.0);
    eprintln!(
        "walking2: {} cycles, knee mean inside ± 1 SD over {:.0} %, ± 2 SD over {:.0} %",
        mean.cycles,
        100.0 * one,
        100.0 * two
    );
    assert!(one >= 0.5, "inside ± 1 SD over {:.0} %", 100.0 * one);
    assert!(two >= 0.8, "inside ± 2 SD over {:.0} %", 100.0 * two);
}
