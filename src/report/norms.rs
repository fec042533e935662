//! The normative bands of the gait-cycle plots, made from the corpus' walks
//! (`../shared/data/gait-corpus`): the trials chosen by what its `MANIFEST.tsv` says of them
//! (a C3D capture whose source names a clinical bilateral marker set: Plug-in Gait, Helen
//! Hayes, or a Vicon session; one-sided sets, duplicate labels, cluster and wand sets, custom
//! 205-point sets and plate-type test files left out, each with why; a crouch gait, whose knee
//! stays flexed past [`CROUCH_DEG`] through stance, is left out too), each analysed as
//! `analyze` does, its sagittal hip, knee and ankle angles, its hip adduction and its sagittal
//! hip, knee and ankle moments measured from the plates (per kilogram) cut into gait cycles per
//! side (heel strike to heel strike: the file's events when it has two heel strikes of that
//! foot, else the analysis's detected events), each cycle at 0–100 %; a cycle with a gap or
//! within [`crate::dynamics::TRIM_S`] of the model's ends is left out, and a moment's cycle
//! whose stance of that foot the plates do not measure completely. The band is the mean ± SD
//! over every cycle kept, both sides pooled. `cargo test --test all norms::write_the_stored_norms --
//! --ignored` writes `assets/norms/corpus_walks.json`; `tests/norms.rs` checks the stored file is what [`compute`]
//! gives.

use std::path::Path;

use anyhow::{Context, Result};

use crate::dynamics::analysis::{analyze, Analysis, AnalysisOptions};
use crate::events::cycles::{self, Band, Cycle, CycleStats, NormTrial, Norms};
use crate::io::{self, OpenOptions};
use crate::trial::Side;

/// The licence of the corpus' C3D files, as its README says.
const C3D_LICENCE: &str = "c3d.org sample files, distributed for testing software (via biomechanics-foundation/c3dio tests/c3d_org_samples, commit 7950807d12f7)";

/// The quantities banded: (name, unit). The angles (degrees; flexion, dorsiflexion and
/// adduction positive) and the sagittal internal moments measured bottom-up from the plates
/// (`Analysis::moments_measured`; hip and knee extension, ankle plantar flexion positive) per
/// kilogram of the mass the analysis used.
pub const QUANTITIES: [(&str, &str); 7] = [
    ("hip_flexion_deg", "deg"),
    ("knee_flexion_deg", "deg"),
    ("ankle_dorsiflexion_deg", "deg"),
    ("hip_adduction_deg", "deg"),
    ("hip_moment_nm_per_kg", "N·m/kg"),
    ("knee_moment_nm_per_kg", "N·m/kg"),
    ("ankle_moment_nm_per_kg", "N·m/kg"),
];

/// The angles among [`QUANTITIES`]: a cycle counts when each of them is complete.
const ANGLES: std::ops::Range<usize> = 0..4;
/// The moments: a cycle counts when each is complete and the plates measure the foot's stance
/// in it completely ([`crate::dynamics::contacts::FeetGrf::cycle_stance_measured`]).
const MOMENTS: std::ops::Range<usize> = 4..7;

/// Fewer cycles than this, and a band's `from` and the notes say it is thin.
pub const FEW_CYCLES: usize = 5;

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

/// One side's series, in the order of [`QUANTITIES`] (moments NaN without plates).
fn side_series(a: &Analysis, side: Side) -> [Vec<f64>; 7] {
    let angles = match side {
        Side::Left => &a.model.angles.left,
        _ => &a.model.angles.right,
    };
    let mass_kg = a.model.body.mass_kg;
    let per_kg = |v: &[f64]| -> Vec<f64> { v.iter().map(|x| x / mass_kg).collect() };
    let moments = a.moments_measured.as_ref().map(|(l, r)| match side {
        Side::Left => l,
        _ => r,
    });
    let nan = vec![f64::NAN; a.time_s.len()];
    [
        angles.hip_flexion_deg.clone(),
        angles.knee_flexion_deg.clone(),
        angles.ankle_dorsiflexion_deg.clone(),
        angles.hip_adduction_deg.clone(),
        moments.map_or(nan.clone(), |m| per_kg(&m.hip)),
        moments.map_or(nan.clone(), |m| per_kg(&m.knee)),
        moments.map_or(nan, |m| per_kg(&m.ankle)),
    ]
}

/// One side's cycles kept, per quantity: an angle's when every angle of the cycle is complete,
/// a moment's when every moment is complete and the plates measure the foot's stance in it
/// completely.
fn side_cycles(a: &Analysis, side: Side, hs: &[f64]) -> [Vec<Cycle>; 7] {
    let cut: Vec<Vec<Cycle>> = side_series(a, side)
        .iter()
        .map(|v| cycles::cut(&a.time_s, &trimmed(v, a.rate_hz), hs))
        .collect();
    let mut out: [Vec<Cycle>; 7] = Default::default();
    for (c, first) in cut[0].iter().enumerate() {
        let (t0, t1) = (first.start_s, first.end_s);
        let measured = a
            .measured
            .as_ref()
            .is_some_and(|m| m.cycle_stance_measured(side, &a.time_s, t0, t1));
        for (group, ok) in [(ANGLES, true), (MOMENTS, measured)] {
            if ok && group.clone().all(|q| cut[q][c].complete()) {
                for q in group {
                    out[q].push(cut[q][c].clone());
                }
            }
        }
    }
    out
}

/// One trial's cycles kept per quantity (both sides; [`side_cycles`]), and the trial's row.
fn trial_cycles(path: &Path, file: &str, source: &str) -> Result<(NormTrial, [Vec<Cycle>; 7])> {
    let trial = io::open_capture(path, None, &OpenOptions::default())
        .with_context(|| format!("cannot open {}", path.display()))?;
    let a = analyze(&trial, &AnalysisOptions::default())
        .with_context(|| format!("cannot analyse {}", path.display()))?;
    let file_events = crate::events::from_labels(&trial.events);
    let mut out: [Vec<Cycle>; 7] = Default::default();
    let mut counts = [[0usize; 2]; 2];
    let mut from = Vec::new();
    for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
        let (hs, what) = if file_events.foot(side).heel_strike.len() >= 2 {
            (&file_events.foot(side).heel_strike, "the file's events")
        } else {
            (&a.events.foot(side).heel_strike, "detected events")
        };
        from.push(format!("{side:?}: {what}").to_lowercase());
        let kept = side_cycles(&a, side, hs);
        counts[0][k] = kept[ANGLES.start].len();
        counts[1][k] = kept[MOMENTS.start].len();
        for (o, c) in out.iter_mut().zip(kept) {
            o.extend(c);
        }
    }
    let row = NormTrial {
        file: file.to_string(),
        manifest_source: source.to_string(),
        licence: C3D_LICENCE.to_string(),
        events: from.join(", "),
        left_cycles: counts[0][0],
        right_cycles: counts[0][1],
        left_moment_cycles: counts[1][0],
        right_moment_cycles: counts[1][1],
    };
    Ok((row, out))
}

/// What a band of quantity `q` (an index of [`QUANTITIES`]) holds: its cycles, of which trials
/// and sides, and a word when they are few.
fn band_from(q: usize, trials: &[NormTrial]) -> String {
    let per_side = |t: &NormTrial| -> [usize; 2] {
        if MOMENTS.contains(&q) {
            [t.left_moment_cycles, t.right_moment_cycles]
        } else {
            [t.left_cycles, t.right_cycles]
        }
    };
    let parts: Vec<String> = trials
        .iter()
        .filter(|t| per_side(t).iter().sum::<usize>() > 0)
        .map(|t| {
            let [l, r] = per_side(t);
            format!("{}: {l} left, {r} right", t.file)
        })
        .collect();
    let n: usize = trials
        .iter()
        .map(|t| per_side(t).iter().sum::<usize>())
        .sum();
    let few = if n < FEW_CYCLES {
        format!("; fewer than {FEW_CYCLES} cycles: a shape to read, not a spread to trust")
    } else {
        String::new()
    };
    format!(
        "{n} cycles of {} trials ({}){few}",
        parts.len(),
        parts.join("; ")
    )
}

/// A stance knee flexed past this all through stance is a crouch gait (Perry & Burnfield 2010,
/// Gait Analysis: normal walking flexes the knee about 15–20° in loading response and nearly
/// straightens it in mid-stance), °. Set from that definition, not from the corpus.
pub const CROUCH_DEG: f64 = 30.0;

/// Why a crouch gait is left out, `least_deg` its knee's least flexion over stance.
fn crouch_reason(least_deg: f64) -> String {
    format!(
        "a crouch gait: the knee stays flexed {least_deg:.0}° or more through stance (mean over its cycles), past the {CROUCH_DEG:.0}° of a crouch (Perry & Burnfield 2010): not a healthy adult walk"
    )
}

/// The least knee flexion over stance (10–50 % of the cycle), mean over a trial's knee cycles, °;
/// `None` without cycles.
fn crouch_deg(knee_cycles: &[Cycle]) -> Option<f64> {
    let least: Vec<f64> = knee_cycles
        .iter()
        .filter_map(|c| c.values.get(10..=50))
        .map(|stance| stance.iter().copied().fold(f64::INFINITY, f64::min))
        .filter(|v| v.is_finite())
        .collect();
    (!least.is_empty()).then(|| least.iter().sum::<f64>() / least.len() as f64)
}

/// The norms made from the corpus at `corpus_dir` (the folder of `MANIFEST.tsv`).
pub fn compute(corpus_dir: &Path) -> Result<Norms> {
    let manifest = std::fs::read_to_string(corpus_dir.join("MANIFEST.tsv"))
        .with_context(|| format!("cannot read {}/MANIFEST.tsv", corpus_dir.display()))?;
    let mut trials = Vec::new();
    let mut excluded = Vec::new();
    let mut pooled: [Vec<Cycle>; 7] = Default::default();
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
                if let Some(least) = crouch_deg(&cs[1]).filter(|k| *k > CROUCH_DEG) {
                    excluded.push((file, crouch_reason(least)));
                    continue;
                }
                trials.push(row);
                for (p, c) in pooled.iter_mut().zip(cs) {
                    p.extend(c);
                }
            }
            // The reason without the path (the stored file is the same on every machine).
            Err(e) => excluded.push((file, format!("cannot be analysed: {}", e.root_cause()))),
        }
    }
    let bands: Vec<Band> = QUANTITIES
        .iter()
        .zip(&pooled)
        .enumerate()
        .filter_map(|(k, ((q, unit), cs))| {
            Some(Band {
                quantity: q.to_string(),
                unit: unit.to_string(),
                stats: CycleStats::of(cs)?,
                from: band_from(k, &trials),
            })
        })
        .collect();
    Ok(Norms {
        name: format!("corpus walks ({} trials)", trials.len()),
        how: how(&bands),
        trials,
        excluded,
        bands,
    })
}

/// The norms' `how`: the trials, the cycles, the rules, and what each moment band holds.
fn how(bands: &[Band]) -> String {
    let moments: Vec<String> = MOMENTS
        .map(|q| {
            let name = QUANTITIES[q].0;
            match bands.iter().find(|b| b.quantity == name) {
                Some(b) => format!("{name}: {}", b.from),
                None => format!("{name}: no cycle, not banded"),
            }
        })
        .collect();
    format!(
        "gait-corpus (../shared/data/gait-corpus) C3D walks chosen by MANIFEST.tsv's source column (a clinical bilateral marker set named), a crouch gait left out (the knee flexed past 30° all through stance, mean over its cycles: Perry & Burnfield 2010's crouch), each analysed as `locoproof analyze` does (default options), each side cut heel strike to heel strike (the file's events, else the detected ones), 0-100 % in 101 points; cycles with a gap or within 0.2 s of the model's ends left out; mean and sample SD over all cycles kept, both sides pooled; made by `cargo test --test all norms::write_the_stored_norms -- --ignored`. Angles (deg): hip, knee flexion and ankle dorsiflexion, hip adduction (+). Moments (N·m/kg, internal, hip and knee extension +, ankle plantar flexion +): measured bottom-up from the plates (the foot's measured ground reaction, not the estimate from the motion), divided by the mass the analysis used, over the cycles whose stance of that foot the plates measure completely (the analysis's measured stances: its middle frames carried by plates that carry no other foot; the swing needs no force). {}. The subjects' health and age are not stated by the corpus: adult walks as the c3d.org gait samples are, not a clinical normative database.",
        moments.join("; ")
    )
}
