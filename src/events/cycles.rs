//! Gait cycles: a curve over time cut at one foot's heel strikes (heel strike to the next heel
//! strike of the same foot), each cycle resampled at 0, 1, …, 100 % by linear interpolation,
//! and the mean and standard deviation over cycles at each percent; a normative band (mean ± SD
//! of a quantity over reference cycles) as stored in `assets/norms/`.

use serde::{Deserialize, Serialize};

/// Points per normalised cycle: 0, 1, …, 100 %.
pub const CYCLE_POINTS: usize = 101;

/// The value of the curve `(time_s, value)` (time sorted) at `t`, linearly interpolated; NaN
/// outside it or next to a NaN.
pub fn value_at(time_s: &[f64], value: &[f64], t: f64) -> f64 {
    let n = time_s.len().min(value.len());
    let time_s = &time_s[..n];
    let i = time_s.partition_point(|&x| x < t);
    if i < n && time_s[i] == t {
        return value[i];
    }
    if i == 0 || i >= n {
        return f64::NAN;
    }
    let (t0, t1) = (time_s[i - 1], time_s[i]);
    let span = t1 - t0;
    if span <= 0.0 {
        return value[i - 1];
    }
    value[i - 1] + (value[i] - value[i - 1]) * (t - t0) / span
}

/// One gait cycle of a curve: where it starts and ends (s) and its values at 0–100 %.
#[derive(Clone, Debug, PartialEq)]
pub struct Cycle {
    pub start_s: f64,
    pub end_s: f64,
    pub values: Vec<f64>,
}

impl Cycle {
    /// Every percent has a value (no gap, inside the curve's span).
    pub fn complete(&self) -> bool {
        self.values.iter().all(|v| v.is_finite())
    }
}

/// The curve `(time_s, value)` cut into cycles between consecutive `heel_strikes_s` (sorted
/// here; pairs not increasing are skipped), each resampled at [`CYCLE_POINTS`] points.
pub fn cut(time_s: &[f64], value: &[f64], heel_strikes_s: &[f64]) -> Vec<Cycle> {
    let mut hs: Vec<f64> = heel_strikes_s
        .iter()
        .copied()
        .filter(|t| t.is_finite())
        .collect();
    hs.sort_by(f64::total_cmp);
    hs.windows(2)
        .filter(|w| w[1] > w[0])
        .map(|w| {
            let (t0, t1) = (w[0], w[1]);
            let values = (0..CYCLE_POINTS)
                .map(|p| {
                    let f = p as f64 / (CYCLE_POINTS - 1) as f64;
                    value_at(time_s, value, t0 + (t1 - t0) * f)
                })
                .collect();
            Cycle {
                start_s: t0,
                end_s: t1,
                values,
            }
        })
        .collect()
}

/// The mean and sample standard deviation (n − 1; 0 for one cycle) over cycles at each
/// percent, from the complete cycles only.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CycleStats {
    /// Complete cycles the statistics are made of.
    pub cycles: usize,
    pub mean: Vec<f64>,
    pub sd: Vec<f64>,
}

impl CycleStats {
    /// `None` when no cycle is complete.
    pub fn of(cycles: &[Cycle]) -> Option<CycleStats> {
        let full: Vec<&Cycle> = cycles.iter().filter(|c| c.complete()).collect();
        Self::of_values(&full.iter().map(|c| c.values.as_slice()).collect::<Vec<_>>())
    }

    /// From rows of [`CYCLE_POINTS`] finite values each; `None` without a row or with a row of
    /// another length.
    pub fn of_values(rows: &[&[f64]]) -> Option<CycleStats> {
        if rows.is_empty() || rows.iter().any(|r| r.len() != CYCLE_POINTS) {
            return None;
        }
        let n = rows.len() as f64;
        let mean: Vec<f64> = (0..CYCLE_POINTS)
            .map(|p| rows.iter().map(|r| r[p]).sum::<f64>() / n)
            .collect();
        let sd = (0..CYCLE_POINTS)
            .map(|p| {
                if rows.len() < 2 {
                    return 0.0;
                }
                let ss: f64 = rows.iter().map(|r| (r[p] - mean[p]).powi(2)).sum();
                (ss / (n - 1.0)).sqrt()
            })
            .collect();
        Some(CycleStats {
            cycles: rows.len(),
            mean,
            sd,
        })
    }

    /// The fraction of percents (0–1) where `curve` lies within `k` SD of the mean.
    pub fn fraction_inside(&self, curve: &[f64], k: f64) -> f64 {
        let n = curve.len().min(self.mean.len());
        if n == 0 {
            return 0.0;
        }
        let inside = (0..n)
            .filter(|&p| (curve[p] - self.mean[p]).abs() <= k * self.sd[p])
            .count();
        inside as f64 / n as f64
    }
}

/// A quantity's normative band: its name (`knee_flexion_deg`, `knee_moment_nm_per_kg` …), unit,
/// and the statistics over the reference cycles (both sides pooled).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Band {
    pub quantity: String,
    pub unit: String,
    pub stats: CycleStats,
    /// The cycles it holds and their trials: "6 cycles of 3 trials (…)".
    #[serde(default)]
    pub from: String,
}

/// One reference trial of a set of norms: its file, why it was chosen, and the cycles it gave.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NormTrial {
    pub file: String,
    pub manifest_source: String,
    pub licence: String,
    pub events: String,
    /// The angles' cycles per side.
    pub left_cycles: usize,
    pub right_cycles: usize,
    /// The moments' cycles per side: those whose stance of that foot the plates measure
    /// completely.
    #[serde(default)]
    pub left_moment_cycles: usize,
    #[serde(default)]
    pub right_moment_cycles: usize,
}

/// A set of normative bands, with the trials they are made of and how.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Norms {
    /// What the window says: "corpus walks (N trials)".
    pub name: String,
    pub how: String,
    pub trials: Vec<NormTrial>,
    /// Trials of the corpus considered and left out, with why.
    pub excluded: Vec<(String, String)>,
    pub bands: Vec<Band>,
}

impl Norms {
    pub fn band(&self, quantity: &str) -> Option<&Band> {
        self.bands.iter().find(|b| b.quantity == quantity)
    }

    /// The bands stored with the program (`assets/norms/corpus_walks.json`, made by `cargo test --test all
    /// norms::write_the_stored_norms -- --ignored`), read once.
    pub fn stored() -> Result<&'static Norms, String> {
        static STORED_NORMS: std::sync::OnceLock<Result<Norms, String>> =
            std::sync::OnceLock::new();
        STORED_NORMS
            .get_or_init(|| {
                serde_json::from_str(STORED)
                    .map_err(|e| format!("the stored norms do not read: {e}"))
            })
            .as_ref()
            .map_err(Clone::clone)
    }
}

/// The stored norms' JSON.
pub const STORED: &str = include_str!("../../assets/norms/corpus_walks.json");

#[cfg(test)]
mod tests {
    use super::*;

    /// A sine of period 1 s cut at heel strikes one period apart gives the sine at each percent
    /// whatever the phase, and an offset per cycle gives the known mean and SD.
    #[test]
    fn a_known_signal_cut_by_known_events() {
        let time: Vec<f64> = (0..=4000).map(|i| i as f64 / 1000.0).collect();
        // Cycle k (starting at k + 0.25 s) is the sine raised by k: mean +1, SD 1 over 0, 1, 2.
        let value: Vec<f64> = time
            .iter()
            .map(|&t| {
                let k = (t - 0.25).floor().max(0.0);
                (2.0 * std::f64::consts::PI * (t - 0.25)).sin() + k
            })
            .collect();
        let cycles = cut(&time, &value, &[2.25, 0.25, 1.25, 3.25]);
        assert_eq!(cycles.len(), 3, "sorted, three cycles");
        let stats = CycleStats::of(&cycles).unwrap();
        assert_eq!(stats.cycles, 3);
        for p in 0..100 {
            let want = (2.0 * std::f64::consts::PI * p as f64 / 100.0).sin() + 1.0;
            assert!(
                (stats.mean[p] - want).abs() < 2e-3,
                "{p}: {}",
                stats.mean[p]
            );
            assert!((stats.sd[p] - 1.0).abs() < 2e-3, "{p}: {}", stats.sd[p]);
        }
        assert!((stats.fraction_inside(&stats.mean, 0.0) - 1.0).abs() < 1e-12);
        // A cycle past the curve's end is incomplete and left out.
        let past = cut(&time, &value, &[3.25, 4.25]);
        assert!(!past[0].complete());
        assert_eq!(CycleStats::of(&past), None);
    }

    #[test]
    fn the_stored_norms_read() {
        let n = Norms::stored().unwrap();
        assert!(n.band("knee_flexion_deg").is_some());
        assert!(n.bands.iter().all(|b| b.stats.mean.len() == CYCLE_POINTS));
    }
}
