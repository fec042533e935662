//! Scoring detected events against a reference, as the paper's Table 1: failures (a reference
//! contact with no detection within the tolerance, or a detection with no reference within the
//! reference's time span), mean absolute error in frames and ms, its standard deviation, and the
//! normalised standard deviation of thresholds fitted per trial (Table 2 was made that way).

use serde::Serialize;

use super::{Events, FootEvents};

/// A detection further than this from every reference event does not match it.
pub const TOLERANCE_S: f64 = 0.2;

#[derive(Clone, Debug, Default, Serialize)]
pub struct Score {
    pub contacts: usize,
    pub failures: usize,
    pub missing: usize,
    pub spurious: usize,
    pub mean_abs_error_frames: f64,
    pub mean_abs_error_ms: f64,
    pub sd_frames: f64,
    /// The standard deviation of the absolute errors, ms (as `sd_frames`, on the seconds' clock).
    pub sd_ms: f64,
    pub heel_strike_mae_ms: f64,
    pub toe_off_mae_ms: f64,
    /// Signed errors (detected − reference), seconds.
    #[serde(skip)]
    pub errors_s: Vec<f64>,
    #[serde(skip)]
    pub heel_strike_errors_s: Vec<f64>,
    #[serde(skip)]
    pub toe_off_errors_s: Vec<f64>,
    /// The same errors in frames of each trial's own rate.
    #[serde(skip)]
    pub errors_frames: Vec<f64>,
}

fn match_list(reference: &[f64], detected: &[f64], errors: &mut Vec<f64>) -> (usize, usize) {
    let mut missing = 0;
    for &r in reference {
        match detected
            .iter()
            .map(|&d| d - r)
            .filter(|e| e.abs() <= TOLERANCE_S)
            .min_by(|a, b| a.abs().total_cmp(&b.abs()))
        {
            Some(e) => errors.push(e),
            None => missing += 1,
        }
    }
    let (lo, hi) = reference
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
            (a.min(r), b.max(r))
        });
    let spurious = detected
        .iter()
        .filter(|&&d| d >= lo - TOLERANCE_S && d <= hi + TOLERANCE_S)
        .filter(|&&d| reference.iter().all(|&r| (d - r).abs() > TOLERANCE_S))
        .count();
    (missing, spurious)
}

fn mean_abs(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().map(|e| e.abs()).sum::<f64>() / v.len() as f64
    }
}

/// The standard deviation of the absolute values (NaN for none).
fn sd_abs(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let n = v.len() as f64;
    let m = v.iter().map(|e| e.abs()).sum::<f64>() / n;
    (v.iter().map(|x| (x.abs() - m).powi(2)).sum::<f64>() / n).sqrt()
}

impl Score {
    /// Accumulates one trial (rate for errors in frames).
    pub fn add(&mut self, reference: &Events, detected: &Events, rate_hz: f64) {
        for (r, d) in [
            (&reference.left, &detected.left),
            (&reference.right, &detected.right),
        ] {
            self.add_foot(r, d, rate_hz);
        }
        self.finish();
    }
    /// Accumulates another score's trials (their errors pooled, as [`Score::add`] would have).
    pub fn merge(&mut self, other: &Score) {
        self.extend(other);
        self.finish();
    }
    fn extend(&mut self, other: &Score) {
        self.contacts += other.contacts;
        self.missing += other.missing;
        self.spurious += other.spurious;
        self.errors_frames.extend(&other.errors_frames);
        self.errors_s.extend(&other.errors_s);
        self.heel_strike_errors_s
            .extend(&other.heel_strike_errors_s);
        self.toe_off_errors_s.extend(&other.toe_off_errors_s);
    }
    fn add_foot(&mut self, r: &FootEvents, d: &FootEvents, rate_hz: f64) {
        let (mut hs, mut to) = (Vec::new(), Vec::new());
        let (m1, s1) = match_list(&r.heel_strike, &d.heel_strike, &mut hs);
        let (m2, s2) = match_list(&r.toe_off, &d.toe_off, &mut to);
        self.contacts += r.heel_strike.len() + r.toe_off.len();
        self.missing += m1 + m2;
        self.spurious += s1 + s2;
        self.errors_frames
            .extend(hs.iter().chain(&to).map(|e| e * rate_hz));
        self.errors_s.extend(hs.iter().chain(&to));
        self.heel_strike_errors_s.extend(hs);
        self.toe_off_errors_s.extend(to);
    }
    fn finish(&mut self) {
        self.failures = self.missing + self.spurious;
        self.mean_abs_error_ms = mean_abs(&self.errors_s) * 1000.0;
        self.mean_abs_error_frames = mean_abs(&self.errors_frames);
        self.heel_strike_mae_ms = mean_abs(&self.heel_strike_errors_s) * 1000.0;
        self.toe_off_mae_ms = mean_abs(&self.toe_off_errors_s) * 1000.0;
        self.sd_frames = sd_abs(&self.errors_frames);
        self.sd_ms = sd_abs(&self.errors_s) * 1000.0;
    }
}

/// The scores summed over trials (errors pooled; NaN figures for none).
pub fn pooled<'a>(scores: impl IntoIterator<Item = &'a Score>) -> Score {
    let mut s = Score::default();
    for x in scores {
        s.extend(x);
    }
    s.finish();
    s
}

/// Normalised standard deviation of per-trial fitted thresholds: Σ_p sd(threshold_p) /
/// (p · mean threshold_p), over the `p` thresholds of a method (the paper's "S.D. norm.").
pub fn normalised_sd(fitted: &[Vec<f64>]) -> f64 {
    let p = fitted.len();
    if p == 0 {
        return f64::NAN;
    }
    let mut sum = 0.0;
    for values in fitted {
        let n = values.len() as f64;
        let m = values.iter().sum::<f64>() / n;
        let sd = (values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt();
        sum += sd / m;
    }
    sum / p as f64
}

/// The threshold pair (heel strike, toe off) of `method` ("speed" or "height") that best fits a
/// reference on one trial: each is searched on a grid around its default, minimising the mean
/// absolute error with a missing event counted as the tolerance.
pub fn fit_thresholds(
    input: &super::Input,
    reference: &Events,
    method: &str,
    support: super::SupportSet,
) -> Option<(f64, f64)> {
    let base = super::Thresholds::default();
    let (hs0, to0) = match method {
        "speed" => (base.speed_heel_strike_m_s, base.speed_toe_off_m_s),
        "height" => (base.height_heel_strike, base.height_toe_off),
        _ => return None,
    };
    let cost = |hs: f64, to: f64, which_hs: bool| {
        let mut t = base;
        if method == "speed" {
            t.speed_heel_strike_m_s = hs;
            t.speed_toe_off_m_s = to;
        } else {
            t.height_heel_strike = hs;
            t.height_toe_off = to;
        }
        let det = super::detect(input, method, support, &t)?;
        let mut total = 0.0;
        let mut n = 0.0;
        for (r, d) in [(&reference.left, &det.left), (&reference.right, &det.right)] {
            let (rl, dl) = if which_hs {
                (&r.heel_strike, &d.heel_strike)
            } else {
                (&r.toe_off, &d.toe_off)
            };
            let mut errors = Vec::new();
            let (missing, spurious) = match_list(rl, dl, &mut errors);
            total += errors.iter().map(|e| e.abs()).sum::<f64>()
                + (missing + spurious) as f64 * TOLERANCE_S;
            n += (errors.len() + missing + spurious) as f64;
        }
        Some(if n > 0.0 { total / n } else { f64::INFINITY })
    };
    let grid = |x0: f64| (1..=60).map(move |k| x0 * k as f64 / 20.0);
    let best_hs = grid(hs0)
        .filter_map(|h| cost(h, to0, true).map(|c| (h, c)))
        .min_by(|a, b| a.1.total_cmp(&b.1))?
        .0;
    let best_to = grid(to0)
        .filter_map(|t| cost(hs0, t, false).map(|c| (t, c)))
        .min_by(|a, b| a.1.total_cmp(&b.1))?
        .0;
    Some((best_hs, best_to))
}

/// Why a capture cannot be scored.
#[derive(Debug, thiserror::Error)]
pub enum ScoreError {
    #[error(transparent)]
    Session(#[from] crate::session::SessionError),
    #[error("{file}: no {reference} reference events")]
    NoReference { file: String, reference: String },
    #[error("the same markers as {first} (a capture counts once)")]
    SameCapture { first: String },
}

/// Table 1 over captures, one at a time ([`Scorer::add`]): per method, the score against the
/// reference, and the thresholds fitted per trial.
pub struct Scorer {
    support: crate::events::SupportSet,
    reference: String,
    scores: Vec<(String, Score)>,
    /// Per method (as `scores`), each trial's heel-strike and toe-off MAE, ms.
    per_trial: Vec<[Vec<f64>; 2]>,
    fitted: Vec<(&'static str, Vec<f64>, Vec<f64>)>,
    trials: usize,
    learned: LearnedScoring,
    skipped: Vec<SkippedTrial>,
    /// The counted captures' fingerprints ([`super::learned::fingerprint`]) and files.
    counted: Vec<(String, String)>,
}

/// A capture Table 1 could not count, and why (it cannot be read or modelled, or it has no
/// reference events): a folder of mixed files is scored on what can be scored.
#[derive(Clone, Debug, Serialize)]
pub struct SkippedTrial {
    pub file: String,
    pub why: String,
}

/// How the `learned` row was scored: a trial the shipped model was trained on is detected by
/// the model trained without its lab (leave-one-lab-out), any other trial by the shipped model.
#[derive(Clone, Debug, Default, Serialize)]
pub struct LearnedScoring {
    /// Trials of the training data, each scored by its lab's left-out fold (out of sample).
    pub held_out_trials: usize,
    /// The labs those trials came from.
    pub held_out_labs: Vec<String>,
    /// Trials the detector was never trained on, scored by the shipped model.
    pub unseen_trials: usize,
}

/// The `events --score` table.
#[derive(Debug, Serialize)]
pub struct ScoreTable {
    pub reference: String,
    pub support: &'static str,
    pub trials: usize,
    pub methods: Vec<MethodScore>,
    /// How the learned detector's row was made (always out of sample).
    pub learned: LearnedScoring,
    /// The captures given that the table does not count.
    pub skipped: Vec<SkippedTrial>,
}

/// One method's row of [`ScoreTable`].
#[derive(Debug, Serialize)]
pub struct MethodScore {
    pub method: String,
    #[serde(flatten)]
    pub score: Score,
    /// The thresholds fitted per trial (speed and height methods).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fitted_thresholds: Option<FittedThresholds>,
    /// Their normalised standard deviation ([`normalised_sd`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sd_norm: Option<f64>,
    /// The median over trials of each trial's heel-strike and toe-off MAE, ms (`None`: no
    /// trial has one): a lab's figure, where the pooled MAE is weighted by the longer trials.
    pub heel_strike_trial_median_ms: Option<f64>,
    pub toe_off_trial_median_ms: Option<f64>,
}

#[derive(Debug, Serialize)]
pub struct FittedThresholds {
    pub heel_strike: Vec<f64>,
    pub toe_off: Vec<f64>,
}

impl Scorer {
    pub fn new(support: crate::events::SupportSet, reference: &str) -> Scorer {
        Scorer {
            support,
            reference: reference.to_string(),
            scores: crate::events::METHODS
                .iter()
                .map(|m| (m.to_string(), Score::default()))
                .collect(),
            per_trial: crate::events::METHODS
                .iter()
                .map(|_| Default::default())
                .collect(),
            fitted: vec![("speed", vec![], vec![]), ("height", vec![], vec![])],
            trials: 0,
            learned: LearnedScoring::default(),
            skipped: Vec::new(),
            counted: Vec::new(),
        }
    }

    /// A capture left out of the table, with the reason.
    pub fn skip(&mut self, file: &str, why: &str) {
        self.skipped.push(SkippedTrial {
            file: file.to_string(),
            why: why.to_string(),
        });
    }

    /// One capture's methods scored against its reference events. A capture whose markers are
    /// those of one counted already (the same motion in two files, as c3d.org's newwalk and
    /// TYPE-2a) is refused: it would count twice in the per-trial medians.
    pub fn add(&mut self, src: &super::sources::EventSources) -> Result<(), ScoreError> {
        let file = src
            .trial
            .path
            .as_deref()
            .map(|p| p.display().to_string())
            .unwrap_or_default();
        let fingerprint = super::learned::fingerprint(&src.trial);
        if let Some((_, first)) = self.counted.iter().find(|(f, _)| *f == fingerprint) {
            return Err(ScoreError::SameCapture {
                first: first.clone(),
            });
        }
        let mut all = super::sources::all_events(src, self.support)?;
        // The reference first: a capture without it changes nothing of the table.
        let Some(at) = all.iter().position(|(n, _)| *n == self.reference) else {
            return Err(ScoreError::NoReference {
                file,
                reference: self.reference.clone(),
            });
        };
        // (The learned row is replaced in place: the reference stays at `at`.)
        self.learned_out_of_sample(src, &fingerprint, &mut all);
        let refe = &all[at].1;
        let rate_hz = src.trial.point_rate_hz;
        for ((name, s), trial) in self.scores.iter_mut().zip(self.per_trial.iter_mut()) {
            if let Some((_, det)) = all.iter().find(|(n, _)| n == name) {
                let mut one = Score::default();
                one.add(refe, det, rate_hz);
                s.merge(&one);
                for (v, mae) in trial
                    .iter_mut()
                    .zip([one.heel_strike_mae_ms, one.toe_off_mae_ms])
                {
                    if mae.is_finite() {
                        v.push(mae);
                    }
                }
            }
        }
        for (m, hs, to) in self.fitted.iter_mut() {
            if let Some((a, b)) = fit_thresholds(&src.input, refe, m, self.support) {
                hs.push(a);
                to.push(b);
            }
        }
        self.trials += 1;
        self.counted.push((fingerprint, file));
        Ok(())
    }

    /// The learned row of a trial it was trained on replaced by its lab's left-out fold's.
    fn learned_out_of_sample(
        &mut self,
        src: &super::sources::EventSources,
        fingerprint: &str,
        all: &mut [(String, Events)],
    ) {
        let Ok(weights) = super::learned::shipped() else {
            return;
        };
        let (model, lab) = weights.model_for(fingerprint);
        let Some(lab) = lab else {
            self.learned.unseen_trials += 1;
            return;
        };
        self.learned.held_out_trials += 1;
        if !self.learned.held_out_labs.iter().any(|l| l == lab) {
            self.learned.held_out_labs.push(lab.to_string());
        }
        let det = super::learned::detect(&src.input, &src.input.walk(), model);
        for (name, e) in all.iter_mut() {
            if name == "learned" {
                *e = det.clone().unwrap_or_default();
            }
        }
    }

    pub fn table(self) -> ScoreTable {
        let fitted = self.fitted;
        let median = |v: &[f64]| {
            (!v.is_empty()).then(|| crate::kinematics::signal::percentile(v.to_vec(), 0.5))
        };
        let methods = self
            .scores
            .into_iter()
            .zip(self.per_trial)
            .map(|((method, score), [hs, to])| {
                let f = fitted.iter().find(|(m, _, _)| *m == method);
                MethodScore {
                    heel_strike_trial_median_ms: median(&hs),
                    toe_off_trial_median_ms: median(&to),
                    sd_norm: f.map(|(_, hs, to)| normalised_sd(&[hs.clone(), to.clone()])),
                    fitted_thresholds: f.map(|(_, hs, to)| FittedThresholds {
                        heel_strike: hs.clone(),
                        toe_off: to.clone(),
                    }),
                    method,
                    score,
                }
            })
            .collect();
        ScoreTable {
            reference: self.reference,
            support: self.support.name(),
            trials: self.trials,
            methods,
            learned: self.learned,
            skipped: self.skipped,
        }
    }
}
