//! A learned foot-contact detector (after Ikemoto, Arikan & Forsyth 2006, "Knowing when to put
//! your foot down"): a classifier of "this foot is in contact" on a fixed time grid, from the
//! foot's kinematics over a short window; heel strikes and toe offs are its transitions, after
//! runs shorter than a minimum stance or swing are merged into their neighbours.
//!
//! Features (per foot, at each of [`TAPS_S`] around the grid time, positions interpolated at
//! fixed times so that 50–250 Hz trials give the same features; velocities by a central
//! difference over ±[`DIFF_S`], shrunk at the trial's ends, the window's taps clamped to the
//! trial there, so that a foot is judged up to the first and last frame):
//! the rear point (the heel, or the ankle when the set has no heel) and the toe, each its height
//! above its own lowest level in the trial, its vertical velocity, its horizontal speed (relative
//! to a treadmill's belt), its position along the local direction of travel from the pelvis
//! (Zeni's feature), its vertical acceleration (a second difference over ±[`DIFF_S`]: the impact
//! Hreljac & Marshall time the heel strike by; added 2026-12-25); and the lower point's height and
//! horizontal speed. Lengths are divided by the
//! leg length (the pelvis's median height above the floor), speeds by √(g·leg), accelerations by g.
//!
//! The model is boosted decision stumps (an additive model of the logit, one threshold of one
//! feature per term), trained by `events::train`; the shipped weights are
//! `assets/events/weights.json`, with a model per left-out lab for scoring out of sample.

use std::sync::OnceLock;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::{local_heading, Events, FootEvents, Input, Walk};
use crate::kinematics::signal::percentile;
use crate::trial::Side;

/// The grid the classifier is evaluated on, s (200 Hz).
pub const STEP_S: f64 = 0.005;
/// The window's taps around the grid time, s.
pub const TAPS_S: [f64; 5] = [-0.06, -0.03, 0.0, 0.03, 0.06];
/// Half the interval of the central difference of velocities, s.
pub const DIFF_S: f64 = 0.02;
/// Contacts and swings shorter than these are merged into their neighbours, s.
pub const MIN_STANCE_S: f64 = 0.08;
pub const MIN_SWING_S: f64 = 0.1;
/// The format of the weights file this code reads.
pub const WEIGHTS_VERSION: u32 = 2;

const PER_TAP: [&str; 12] = [
    "rear_height",
    "rear_vz",
    "rear_vh",
    "rear_fwd",
    "rear_az",
    "toe_height",
    "toe_vz",
    "toe_vh",
    "toe_fwd",
    "toe_az",
    "low_height",
    "low_vh",
];

/// The features' names, in order (`NAME@TAPms`): a weights file must list the same.
pub fn feature_names() -> Vec<String> {
    TAPS_S
        .iter()
        .flat_map(|t| {
            PER_TAP
                .iter()
                .map(move |n| format!("{n}@{}ms", (t * 1000.0).round() as i64))
        })
        .collect()
}

/// One term of the model: `below` when the feature is under `threshold`, else `above`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Stump {
    pub feature: usize,
    pub threshold: f64,
    pub below: f64,
    pub above: f64,
}

/// A classifier: the logit of "in contact" is `bias` plus every stump's value.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Model {
    pub bias: f64,
    pub stumps: Vec<Stump>,
}

impl Model {
    pub fn logit(&self, x: &[f64]) -> f64 {
        self.bias
            + self
                .stumps
                .iter()
                .map(|s| {
                    if x[s.feature] < s.threshold {
                        s.below
                    } else {
                        s.above
                    }
                })
                .sum::<f64>()
    }
}

/// The model trained without one lab's trials.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Fold {
    pub lab: String,
    /// The options chosen for it, by leave-one-lab-out over the labs it is trained on.
    pub options: TrainOptions,
    pub model: Model,
}

/// A trial the shipped model was trained on: its lab, its file (as listed) and the
/// fingerprint of its markers ([`fingerprint`]), by which `events --score` knows it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct TrainedTrial {
    pub lab: String,
    pub file: String,
    pub fingerprint: String,
    /// The frames of each foot that were labelled (stance or swing), at the training stride.
    pub labelled_samples: usize,
}

/// How the models were trained (for the record and for retraining the same way).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct TrainOptions {
    pub rounds: usize,
    pub learning_rate: f64,
    /// The leaves' ridge, as a fraction of the total weight of the samples.
    pub ridge: f64,
    pub bins: usize,
    /// Every `stride`-th grid sample is a training sample.
    pub stride: usize,
    /// Frames this far beyond a plate contact's ends are labelled swing, s.
    pub swing_margin_s: f64,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            rounds: 150,
            learning_rate: 0.2,
            ridge: 0.001,
            bins: 32,
            stride: 2,
            swing_margin_s: 0.15,
        }
    }
}

/// The weights file: the model trained on every listed lab, one model per left-out lab, and the
/// trials.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Weights {
    pub version: u32,
    pub features: Vec<String>,
    pub options: TrainOptions,
    pub model: Model,
    pub folds: Vec<Fold>,
    pub trials: Vec<TrainedTrial>,
}

/// Why a weights file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum WeightsError {
    #[error("the weights are not valid JSON of the expected form: {0}")]
    Json(#[from] serde_json::Error),
    #[error("weights version {found}, this program reads version {WEIGHTS_VERSION}")]
    Version { found: u32 },
    #[error("the weights' features differ from this program's ({found} listed, {expected} expected, first difference at {at})")]
    Features {
        found: usize,
        expected: usize,
        at: usize,
    },
    #[error("{model}: stump {index} reads feature {feature}, there are {count}")]
    FeatureIndex {
        model: String,
        index: usize,
        feature: usize,
        count: usize,
    },
    #[error("{model}: a value is not finite (stump {index})")]
    NotFinite { model: String, index: usize },
}

impl Weights {
    /// Reads and checks a weights file's text.
    pub fn from_json(text: &str) -> Result<Weights, WeightsError> {
        let w: Weights = serde_json::from_str(text)?;
        if w.version != WEIGHTS_VERSION {
            return Err(WeightsError::Version { found: w.version });
        }
        let names = feature_names();
        if w.features != names {
            let at = w
                .features
                .iter()
                .zip(&names)
                .position(|(a, b)| a != b)
                .unwrap_or(w.features.len().min(names.len()));
            return Err(WeightsError::Features {
                found: w.features.len(),
                expected: names.len(),
                at,
            });
        }
        let models = std::iter::once(("all labs".to_string(), &w.model)).chain(
            w.folds
                .iter()
                .map(|f| (format!("fold {}", f.lab), &f.model)),
        );
        for (name, m) in models {
            if !m.bias.is_finite() {
                return Err(WeightsError::NotFinite {
                    model: name,
                    index: 0,
                });
            }
            for (i, s) in m.stumps.iter().enumerate() {
                if s.feature >= names.len() {
                    return Err(WeightsError::FeatureIndex {
                        model: name,
                        index: i,
                        feature: s.feature,
                        count: names.len(),
                    });
                }
                if !(s.threshold.is_finite() && s.below.is_finite() && s.above.is_finite()) {
                    return Err(WeightsError::NotFinite {
                        model: name,
                        index: i,
                    });
                }
            }
        }
        Ok(w)
    }

    /// The model to score a trial with: the fold that left its lab out when the trial is one of
    /// the training trials (by fingerprint), with that lab; else the model of every lab.
    pub fn model_for(&self, fingerprint: &str) -> (&Model, Option<&str>) {
        let lab = self
            .trials
            .iter()
            .find(|t| t.fingerprint == fingerprint)
            .map(|t| t.lab.as_str());
        match lab.and_then(|l| self.folds.iter().find(|f| f.lab == l)) {
            Some(f) => (&f.model, Some(f.lab.as_str())),
            None => (&self.model, None),
        }
    }
}

/// The weights shipped in `assets/events/weights.json` (read once).
pub fn shipped() -> Result<&'static Weights, &'static WeightsError> {
    static W: OnceLock<Result<Weights, WeightsError>> = OnceLock::new();
    W.get_or_init(|| Weights::from_json(include_str!("../../assets/events/weights.json")))
        .as_ref()
}

/// A fingerprint of a trial's markers (FNV-1a over the frame count, the rate and every
/// coordinate's bits, NaN as one value): how the scorer knows a trial it was trained on.
pub fn fingerprint(trial: &crate::trial::Trial) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bits: u64| {
        for b in bits.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    eat(trial.markers.frames as u64);
    eat(trial.point_rate_hz.to_bits());
    for p in &trial.markers.positions_m {
        for c in p.to_array() {
            eat(if c.is_nan() { u64::MAX } else { c.to_bits() });
        }
    }
    format!("{h:016x}")
}

/// One foot's features on the grid.
#[derive(Clone, Debug, Default)]
pub struct FootFeatures {
    /// The grid's times, s on the file's clock.
    pub times_s: Vec<f64>,
    /// One feature vector per grid time; `None` where a feature is missing (a marker unseen).
    pub x: Vec<Option<Vec<f64>>>,
}

/// A series sampled at a fractional frame, linearly, clamped to the series.
fn at(p: &[DVec3], frame: f64) -> DVec3 {
    let n = p.len();
    if n == 0 {
        return DVec3::NAN;
    }
    let f = frame.clamp(0.0, (n - 1) as f64);
    let i = (f.floor() as usize).min(n - 1);
    let j = (i + 1).min(n - 1);
    let u = f - i as f64;
    p[i] * (1.0 - u) + p[j] * u
}

/// What scales and orients the features of a trial.
struct Frame<'a> {
    input: &'a Input,
    heading: Vec<DVec3>,
    belt: DVec3,
    leg_m: f64,
    last_frame: f64,
}

impl Frame<'_> {
    /// Position and velocity of a point at a time (frames, fractional), the difference shrunk
    /// at the trial's ends.
    fn state(&self, p: &[DVec3], f: f64) -> (DVec3, DVec3) {
        let d = DIFF_S * self.input.rate_hz;
        let (a, b) = ((f - d).max(0.0), (f + d).min(self.last_frame));
        let v = if b > a {
            (at(p, b) - at(p, a)) * self.input.rate_hz / (b - a)
        } else {
            DVec3::NAN
        };
        (at(p, f), v)
    }

    /// Vertical acceleration of a point at a time (frames, fractional), by the second difference
    /// over ±[`DIFF_S`], its centre moved inside the trial at its ends.
    fn vertical_accel(&self, p: &[DVec3], f: f64) -> f64 {
        let d = DIFF_S * self.input.rate_hz;
        if self.last_frame < 2.0 * d {
            return f64::NAN;
        }
        let c = f.clamp(d, self.last_frame - d);
        let second = at(p, c + d) - at(p, c) * 2.0 + at(p, c - d);
        second.dot(self.input.up) * (self.input.rate_hz / d).powi(2)
    }
}

/// Each foot's features on the [`STEP_S`] grid from the first frame to the last; `None` when the
/// trial gives no leg length (no pelvis, or no feet) or has under two frames.
pub fn features(input: &Input, walk: &Walk) -> Option<[FootFeatures; 2]> {
    let n = input.pelvis.len();
    if n < 2 || !(input.rate_hz.is_finite() && input.rate_hz > 0.0) {
        return None;
    }
    let up = input.up;
    let rear = |f: &super::Foot| -> Vec<DVec3> {
        if f.heel.iter().any(|p| p.is_finite()) {
            f.heel.clone()
        } else {
            f.ankle.clone()
        }
    };
    let feet = [
        (rear(&input.left), input.left.toe.clone()),
        (rear(&input.right), input.right.toe.clone()),
    ];
    let floor_of = |p: &[DVec3]| percentile(p.iter().map(|q| q.dot(up)).collect(), 0.05);
    let floors: Vec<[f64; 2]> = feet
        .iter()
        .map(|(r, t)| [floor_of(r), floor_of(t)])
        .collect();
    let floor = floors
        .iter()
        .flatten()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let leg_m = percentile(input.pelvis.iter().map(|q| q.dot(up)).collect(), 0.5) - floor;
    if !(leg_m.is_finite() && (0.2..=3.0).contains(&leg_m)) {
        return None;
    }
    let frame = Frame {
        input,
        heading: local_heading(input, DVec3::from_array(walk.progression), walk.treadmill),
        belt: DVec3::from_array(walk.belt_velocity_m_s),
        leg_m,
        last_frame: (n - 1) as f64,
    };
    let duration = (n - 1) as f64 / input.rate_hz;
    let steps = (duration / STEP_S).floor() as usize + 1;
    let times: Vec<f64> = (0..steps).map(|k| k as f64 * STEP_S).collect();
    let foot = |k: usize| FootFeatures {
        times_s: times.iter().map(|t| input.first_time_s + t).collect(),
        x: times
            .iter()
            .map(|&t| sample(&frame, &feet[k], floors[k], t))
            .collect(),
    };
    Some([foot(0), foot(1)])
}

/// The feature vector of one foot at `t` s from the first frame.
fn sample(
    fr: &Frame,
    (rear, toe): &(Vec<DVec3>, Vec<DVec3>),
    floors: [f64; 2],
    t: f64,
) -> Option<Vec<f64>> {
    let input = fr.input;
    let up = input.up;
    let (leg, speed) = (fr.leg_m, (9.81 * fr.leg_m).sqrt());
    let horizontal = |v: DVec3| v - up * v.dot(up);
    let mut x = Vec::with_capacity(TAPS_S.len() * PER_TAP.len());
    for tap in TAPS_S {
        let f = ((t + tap) * input.rate_hz).clamp(0.0, fr.last_frame);
        let pelvis = at(&input.pelvis, f);
        let heading = fr.heading[(f.round() as usize).min(fr.heading.len() - 1)];
        let mut low = (f64::INFINITY, f64::NAN);
        for (k, p) in [rear, toe].into_iter().enumerate() {
            let (pos, v) = fr.state(p, f);
            let h = (pos.dot(up) - floors[k]) / leg;
            let vh = horizontal(v - fr.belt).length() / speed;
            let az = fr.vertical_accel(p, f) / 9.81;
            x.extend([
                h,
                v.dot(up) / speed,
                vh,
                (pos - pelvis).dot(heading) / leg,
                az,
            ]);
            if h < low.0 {
                low = (h, vh);
            }
        }
        x.extend([low.0, low.1]);
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Runs of one state over contiguous visible samples: (contact, first, last), inclusive.
fn runs(state: &[Option<bool>]) -> Vec<(bool, usize, usize)> {
    let mut out: Vec<(bool, usize, usize)> = Vec::new();
    for (i, s) in state.iter().enumerate() {
        let Some(s) = *s else { continue };
        match out.last_mut() {
            Some(r) if r.0 == s && r.2 + 1 == i => r.2 = i,
            _ => out.push((s, i, i)),
        }
    }
    out
}

/// Merges interior runs shorter than the minimum stance or swing into their neighbours, the
/// shortest first (a run at the ends of the visible stretch is kept: it may be cut short).
///
/// The runs are a linked list and the short interior ones a queue ordered by (length, first
/// sample), so a long noisy stretch costs n log n, not a rescan per merge. A flipped run joins
/// its two neighbours, which hold the other state; no other run's length or contacts change.
fn clean(state: &mut [Option<bool>]) {
    let min = |contact: bool| {
        ((if contact { MIN_STANCE_S } else { MIN_SWING_S }) / STEP_S).round() as usize
    };
    let mut r = runs(state);
    let n = r.len();
    let mut prev: Vec<Option<usize>> = (0..n).map(|k| k.checked_sub(1)).collect();
    let mut next: Vec<Option<usize>> = (0..n).map(|k| (k + 1 < n).then_some(k + 1)).collect();
    let key = |r: &[(bool, usize, usize)], k: usize| (r[k].2 - r[k].1, r[k].1, k);
    let short = |r: &[(bool, usize, usize)], p: Option<usize>, k: usize, q: Option<usize>| {
        matches!((p, q), (Some(p), Some(q)) if r[p].2 + 1 == r[k].1 && r[k].2 + 1 == r[q].1)
            && r[k].2 - r[k].1 + 1 < min(r[k].0)
    };
    let mut queue: std::collections::BTreeSet<(usize, usize, usize)> = (0..n)
        .filter(|&k| short(&r, prev[k], k, next[k]))
        .map(|k| key(&r, k))
        .collect();
    while let Some((_, _, k)) = queue.pop_first() {
        let (Some(p), Some(q)) = (prev[k], next[k]) else {
            continue;
        };
        queue.remove(&key(&r, p));
        queue.remove(&key(&r, q));
        for s in &mut state[r[k].1..=r[k].2] {
            *s = Some(!r[k].0);
        }
        r[p].2 = r[q].2;
        next[p] = next[q];
        if let Some(after) = next[q] {
            prev[after] = Some(p);
        }
        if short(&r, prev[p], p, next[p]) {
            queue.insert(key(&r, p));
        }
    }
}

/// One foot's events from its logits on the grid (`None`: unseen).
pub fn foot_events(times_s: &[f64], logits: &[Option<f64>]) -> FootEvents {
    let mut state: Vec<Option<bool>> = logits.iter().map(|l| l.map(|l| l > 0.0)).collect();
    clean(&mut state);
    let mut out = FootEvents::default();
    for i in 1..state.len() {
        let (Some(a), Some(b)) = (state[i - 1], state[i]) else {
            continue;
        };
        if a == b {
            continue;
        }
        // Where the logit crosses zero between the two samples.
        let (la, lb) = (logits[i - 1].unwrap_or(0.0), logits[i].unwrap_or(0.0));
        let u = if (la > 0.0) != (lb > 0.0) && la != lb {
            (la / (la - lb)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let t = times_s[i - 1] + u * (times_s[i] - times_s[i - 1]);
        if b {
            out.heel_strike.push(t);
        } else {
            out.toe_off.push(t);
        }
    }
    out
}

/// Both feet's events by a model from precomputed features.
pub fn detect_features(feet: &[FootFeatures; 2], model: &Model) -> Events {
    let one = |f: &FootFeatures| {
        let logits: Vec<Option<f64>> =
            f.x.iter()
                .map(|x| x.as_ref().map(|x| model.logit(x)))
                .collect();
        foot_events(&f.times_s, &logits)
    };
    Events {
        left: one(&feet[0]),
        right: one(&feet[1]),
    }
}

/// The learned detector's events by a model; `None` when the trial gives no features.
pub fn detect(input: &Input, walk: &Walk, model: &Model) -> Option<Events> {
    Some(detect_features(&features(input, walk)?, model))
}

/// The learned detector with the shipped model of every lab (`None`: no features, or the
/// shipped weights unreadable, which a test forbids).
pub fn detect_shipped(input: &Input, walk: &Walk) -> Option<Events> {
    detect(input, walk, &shipped().ok()?.model)
}

/// The foot of an index of [`features`]' pair.
pub fn side_of(k: usize) -> Side {
    if k == 0 {
        Side::Left
    } else {
        Side::Right
    }
}

#[cfg(test)]
mod clean_tests {
    use super::{clean, runs, MIN_STANCE_S, MIN_SWING_S, STEP_S};

    /// The first form of `clean`: a rescan of every run after each merge (quadratic).
    fn clean_by_rescan(state: &mut [Option<bool>]) {
        let min = |contact: bool| {
            ((if contact { MIN_STANCE_S } else { MIN_SWING_S }) / STEP_S).round() as usize
        };
        loop {
            let r = runs(state);
            let short = (1..r.len().saturating_sub(1))
                .filter(|&k| r[k - 1].2 + 1 == r[k].1 && r[k].2 + 1 == r[k + 1].1)
                .filter(|&k| r[k].2 - r[k].1 + 1 < min(r[k].0))
                .min_by_key(|&k| r[k].2 - r[k].1);
            let Some(k) = short else { break };
            for s in &mut state[r[k].1..=r[k].2] {
                *s = Some(!r[k].0);
            }
        }
    }

    #[test]
    fn the_queue_merges_exactly_as_the_rescan_did() {
        // A deterministic generator: noisy contacts with unseen stretches, 200 sequences.
        let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let mut flips = 0;
        for _ in 0..200 {
            let len = 50 + (next() % 600) as usize;
            let mut state = Vec::with_capacity(len);
            let mut current = next() % 2 == 0;
            for _ in 0..len {
                let u = next() % 100;
                if u < 12 {
                    current = !current;
                }
                state.push(if u >= 97 { None } else { Some(current) });
            }
            let mut a = state.clone();
            let mut b = state.clone();
            clean(&mut a);
            clean_by_rescan(&mut b);
            assert_eq!(a, b);
            flips += a.iter().zip(&state).filter(|(x, y)| x != y).count();
        }
        assert!(
            flips > 1000,
            "the sequences must need merging: {flips} samples flipped"
        );
    }
}
