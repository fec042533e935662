//! The normative bands of the gait-cycle plots, made from the corpus' walks
//! (`../shared/data/gait-corpus`): the trials chosen by what its `MANIFEST.tsv` says of them
//! (a C3D capture whose source names a clinical bilateral marker set: Plug-in Gait, Helen
//! Hayes, or a Vicon session; one-sided sets, duplicate labels, cluster and wand sets, custom
//! 205-point sets and plate-type test files left out, each with why), each analysed as
//! `analyze` does, its sagittal hip, knee and ankle angles cut into gait cycles per side (heel
//! strike to heel strike: the file's events when it has two heel strikes of that foot, else the
//! analysis's detected events), each cycle at 0–100 %; a cycle with a gap or within
//! [`crate::dynamics::TRIM_S`] of the model's ends is left out. The band is the mean ± SD over
//! every cycle kept, both sides pooled. `cargo test --test all norms::write_the_stored_norms --
//! --ignored` writes `assets/norms/corpus_walks.json`; `tests/norms.rs` checks the stored file is what [`compute`]
//! gives.

use std::path::Path;

use anyhow::{Context, Result};

use crate::dynamics::analysis::{analyze, AnalysisOptions};
use crate::events::cycles::{self, Band, Cycle, CycleStats, NormTrial, Norms};
use crate::io::{self, OpenOptions};
use crate::trial::Side;

/// The licence of the corpus' C3D files, as its README says.
const C3D_LICENCE: &str = "c3d.org sample files, distributed for testing software (via biomechanics-foundation/c3dio tests/c3d_org_samples, commit 7950807d12f7)";

/// The quantities banded: (name, unit).
pub const QUANTITIES: [(&str, &str); 3] = [
    ("hip_flexion_deg", "deg"),
    ("knee_flexion_deg", "deg"),
    ("ankle_dorsiflexion_deg", "deg"),
];

/// Why a manifest row is left out, `None` when it is a reference walk: what its source column
/// says (see the module documentation).
pub fn excluded_because(file: &str, source: &str) -> Option<&'static str> {
    let s = source.to_ascii_lowercase();
    if !file.to_ascii_lowercase().ends_with(".c3d") {
        return Some("not a C3D capture (a reader test file)");
    }
    for (word, why) in [
        ("one-sided", "one-sided marker set: no cycles of both feet"),
        ("duplicate", "duplicate labels"),
        ("cluster", "cluster marker set without its static trial"),
        ("wand", "wand markers"),
        ("205 points", "custom 205-point set"),
        ("force plate type", "a force-plate format test file"),
        ("type 3", "a force-plate format test file"),
    ] {
        if s.contains(word) {
            return Some(why);
        }
    }
    let clinical = ["plug-in gait", "helen hayes", "vicon"];
    if !clinical.iter().any(|c| s.contains(c)) {
        return Some("the manifest names no clinical bilateral marker set");
    }
    None
}

/// The manifest's rows as (file, source).
pub fn manifest_rows(manifest_tsv: &str) -> Vec<(String, String)> {
    manifest_tsv
        .lines()
        .skip(1)
        .filter_map(|l| {
            let mut f = l.split('\t');
            Some((f.next()?.to_string(), f.next()?.to_string()))
        })
        .collect()
}

/// The values of `v` with NaN outside the run of finite values less [`crate::dynamics::TRIM_S`]
/// at each end (where the low-pass filter runs off the data).
fn trimmed(v: &[f64], rate_hz: f64) -> Vec<f64> {
    let trim = (crate::dynamics::TRIM_S * rate_hz).round() as usize;
    let first = v.iter().position(|x| x.is_finite());
    let last = v.iter().rposition(|x| x.is_finite());
    let (Some(a), Some(b)) = (first, last) else {
        return vec![f64::NAN; v.len()];
    };
    let (a, b) = (a + trim, b.saturating_sub(trim));
    v.iter()
        .enumerate()
        .map(|(i, x)| if i >= a && i <= b { *x } else { f64::NAN })
        .collect()
}

/// One trial's complete cycles per quantity (both sides), and the trial's row.
fn trial_cycles(path: &Path, file: &str, source: &str) -> Result<(NormTrial, [Vec<Cycle>; 3])> {
    let trial = io::open_capture(path, None, &OpenOptions::default())
        .with_context(|| format!("cannot open {}", path.display()))?;
    let a = analyze(&trial, &AnalysisOptions::default())
        .with_context(|| format!("cannot analyse {}", path.display()))?;
    let file_events = crate::events::from_labels(&trial.events);
    let mut out: [Vec<Cycle>; 3] = Default::default();
    let mut counts = [0usize; 2];
    let mut from = Vec::new();
    for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
        let (hs, what) = if file_events.foot(side).heel_strike.len() >= 2 {
            (&file_events.foot(side).heel_strike, "the file's events")
        } else {
            (&a.events.foot(side).heel_strike, "detected events")
        };
        from.push(format!("{side:?}: {what}").to_lowercase());
        let angles = match side {
            Side::Left => &a.model.angles.left,
            _ => &a.model.angles.right,
        };
        let series = [
            &angles.hip_flexion_deg,
            &angles.knee_flexion_deg,
            &angles.ankle_dorsiflexion_deg,
        ];
        // A cycle counts when every quantity of it is complete.
        let cut: Vec<Vec<Cycle>> = series
            .iter()
            .map(|v| cycles::cut(&a.time_s, &trimmed(v, a.rate_hz), hs))
            .collect();
        let n = cut[0].len();
        for c in 0..n {
            if cut.iter().all(|q| q[c].complete()) {
                counts[k] += 1;
                for (q, o) in cut.iter().zip(out.iter_mut()) {
                    o.push(q[c].clone());
                }
            }
        }
    }
    let row = NormTrial {
        file: file.to_string(),
        manifest_source: source.to_string(),
        licence: C3D_LICENCE.to_string(),
        events: from.join(", "),
        left_cycles: counts[0],
        right_cycles: counts[1],
    };
    Ok((row, out))
}

/// The norms made from the corpus at `corpus_dir` (the folder of `MANIFEST.tsv`).
pub fn compute(corpus_dir: &Path) -> Result<Norms> {
    let manifest = std::fs::read_to_string(corpus_dir.join("MANIFEST.tsv"))
        .with_context(|| format!("cannot read {}/MANIFEST.tsv", corpus_dir.display()))?;
    let mut trials = Vec::new();
    let mut excluded = Vec::new();
    let mut pooled: [Vec<Cycle>; 3] = Default::default();
    for (file, source) in manifest_rows(&manifest) {
        if let Some(why) = excluded_because(&file, &source) {
            excluded.push((file, why.to_string()));
            continue;
        }
        match trial_cycles(&corpus_dir.join("c3d").join(&file), &file, &source) {
            Ok((row, _)) if row.left_cycles + row.right_cycles == 0 => {
                excluded.push((file, "no complete gait cycle".into()));
            }
            Ok((row, cs)) => {
                trials.push(row);
                for (p, c) in pooled.iter_mut().zip(cs) {
                    p.extend(c);
                }
            }
            // The reason without the path (the stored file is the same on every machine).
            Err(e) => excluded.push((file, format!("cannot be analysed: {}", e.root_cause()))),
        }
    }
    let bands = QUANTITIES
        .iter()
        .zip(&pooled)
        .filter_map(|((q, unit), cs)| {
            Some(Band {
                quantity: q.to_string(),
                unit: unit.to_string(),
                stats: CycleStats::of(cs)?,
            })
        })
        .collect();
    Ok(Norms {
        name: format!("corpus walks ({} trials)", trials.len()),
        how: "gait-corpus (../shared/data/gait-corpus) C3D walks chosen by MANIFEST.tsv's source column (a clinical bilateral marker set named), each analysed as `locoproof analyze` does (default options), sagittal angles per side cut heel strike to heel strike (the file's events, else the detected ones), 0-100 % in 101 points; cycles with a gap or within 0.2 s of the model's ends left out; mean and sample SD over all cycles kept, both sides pooled; made by `cargo test --test all norms::write_the_stored_norms -- --ignored`. The subjects' health and age are not stated by the corpus: adult walks as the c3d.org gait samples are, not a clinical normative database. Joint moments are not banded: no trial has both feet's whole stances on plates.".into(),
        trials,
        excluded,
        bands,
    })
}
