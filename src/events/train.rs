//! Training the learned detector (`events::learned`): per-frame labels from visible ground truth
//! only, boosted stumps fitted by Newton steps on the logistic loss, one model per left-out lab.
//!
//! Labels: a force-plate contact (vertical force over the threshold, ≥ 50 ms, 0.1–2 s long) is
//! stance from its heel strike to its toe off, and swing over [`TrainOptions::swing_margin_s`]
//! before and after it (a foot leaves the floor for longer than that in walking and running);
//! a trial's own events (or hand labels) give stance from each heel strike to the next toe off
//! and swing from each toe off to the next heel strike (intervals under 2 s). Every other frame is
//! unlabelled. A plate's label wins over an event's. Deterministic: no random draws at all (the
//! same data and options give the same weights to the bit).

use super::learned::{
    feature_names, features, Fold, FootFeatures, Model, Stump, TrainOptions, TrainedTrial, Weights,
    WEIGHTS_VERSION,
};
use super::{Events, FootEvents, Input, Walk};

/// One trial of the training data: its lab (for leave-one-lab-out), file, fingerprint, the
/// detector's input and its visible references.
pub struct LabTrial {
    pub lab: String,
    pub file: String,
    pub fingerprint: String,
    pub input: Input,
    pub walk: Walk,
    /// Force-plate contacts (its own plates or per-foot .mot series).
    pub plates: Option<Events>,
    /// The file's events or the hand labels beside it.
    pub visual: Option<Events>,
}

impl LabTrial {
    /// A capture's training trial: its plates' contacts and its visual reference (hand labels
    /// beside it, else its own events).
    pub fn of(
        lab: &str,
        file: &str,
        src: &super::sources::EventSources,
    ) -> Result<LabTrial, crate::session::SessionError> {
        let thr = super::Thresholds::default();
        let hand = super::sources::session_labels(&src.trial)?.unwrap_or_default();
        Ok(LabTrial {
            lab: lab.to_string(),
            file: file.to_string(),
            fingerprint: super::learned::fingerprint(&src.trial),
            walk: src.input.walk(),
            input: src.input.clone(),
            plates: super::from_trial_forces(&src.trial, thr.force_n, Some(&src.input)),
            visual: super::visual_reference(&hand, &src.trial.events),
        })
    }
}

/// Labelled training samples: features and whether the foot is in contact.
pub type Samples = Vec<(Vec<f64>, bool)>;

/// Per grid sample: `Some(true)` stance, `Some(false)` swing, `None` unlabelled.
fn label_foot(
    times: &[f64],
    plates: Option<&FootEvents>,
    visual: Option<&FootEvents>,
    margin_s: f64,
) -> Vec<Option<bool>> {
    let mut out = vec![None; times.len()];
    let idx = |t: f64| times.partition_point(|&x| x < t);
    let set = |a: f64, b: f64, v: bool, out: &mut Vec<Option<bool>>| {
        for o in &mut out[idx(a)..idx(b).min(times.len())] {
            *o = Some(v);
        }
    };
    if let Some(v) = visual {
        let mut all: Vec<(f64, bool)> = v
            .heel_strike
            .iter()
            .map(|&t| (t, true))
            .chain(v.toe_off.iter().map(|&t| (t, false)))
            .collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        for w in all.windows(2) {
            let ((a, ka), (b, kb)) = (w[0], w[1]);
            if ka != kb && b - a < 2.0 {
                set(a, b, ka, &mut out);
            }
        }
    }
    if let Some(p) = plates {
        let contacts: Vec<(f64, f64)> = p
            .heel_strike
            .iter()
            .filter_map(|&h| {
                let to = p.toe_off.iter().copied().find(|&t| t > h)?;
                let next_hs = p.heel_strike.iter().copied().find(|&x| x > h);
                (next_hs.is_none_or(|n| n > to) && (0.1..2.0).contains(&(to - h)))
                    .then_some((h, to))
            })
            .collect();
        for &(h, to) in &contacts {
            set(h - margin_s, h, false, &mut out);
            set(to, to + margin_s, false, &mut out);
        }
        for &(h, to) in &contacts {
            set(h, to, true, &mut out);
        }
    }
    out
}

/// The labelled training samples of a trial (features, label), every `stride`-th grid sample.
pub fn samples(trial: &LabTrial, opts: &TrainOptions) -> Samples {
    let Some(feet) = features(&trial.input, &trial.walk) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for (k, f) in feet.iter().enumerate() {
        let side = super::learned::side_of(k);
        let labels = label_foot(
            &f.times_s,
            trial.plates.as_ref().map(|e| e.foot(side)),
            trial.visual.as_ref().map(|e| e.foot(side)),
            opts.swing_margin_s,
        );
        for i in (0..f.x.len()).step_by(opts.stride.max(1)) {
            if let (Some(x), Some(y)) = (&f.x[i], labels[i]) {
                out.push((x.clone(), y));
            }
        }
    }
    out
}

/// Quantile bin edges of one feature (distinct, ascending).
fn edges(values: &mut [f64], bins: usize) -> Vec<f64> {
    values.sort_by(f64::total_cmp);
    let mut e: Vec<f64> = (1..bins)
        .map(|k| values[k * (values.len() - 1) / bins])
        .collect();
    e.dedup();
    e
}

/// Boosted stumps on weighted samples (each lab's samples weigh 1 in all).
pub fn fit(x: &[Vec<f64>], y: &[bool], w: &[f64], opts: &TrainOptions) -> Model {
    let (n, nf) = (x.len(), x.first().map_or(0, Vec::len));
    let total: f64 = w.iter().sum();
    if n == 0 || total <= 0.0 {
        return Model {
            bias: 0.0,
            stumps: Vec::new(),
        };
    }
    let pos: f64 = w.iter().zip(y).filter(|(_, &y)| y).map(|(w, _)| w).sum();
    let p0 = (pos / total).clamp(1e-6, 1.0 - 1e-6);
    let bias = (p0 / (1.0 - p0)).ln();
    let edge: Vec<Vec<f64>> = (0..nf)
        .map(|j| edges(&mut x.iter().map(|r| r[j]).collect::<Vec<_>>(), opts.bins))
        .collect();
    let bin: Vec<Vec<u8>> = x
        .iter()
        .map(|r| {
            (0..nf)
                .map(|j| edge[j].partition_point(|&e| e <= r[j]) as u8)
                .collect()
        })
        .collect();
    let lambda = opts.ridge * total;
    let mut f = vec![bias; n];
    let mut stumps = Vec::with_capacity(opts.rounds);
    for _ in 0..opts.rounds {
        let (g, h): (Vec<f64>, Vec<f64>) = (0..n)
            .map(|i| {
                let p = 1.0 / (1.0 + (-f[i]).exp());
                let t = if y[i] { 1.0 } else { 0.0 };
                (w[i] * (t - p), w[i] * (p * (1.0 - p)).max(1e-12))
            })
            .unzip();
        let Some(s) = best_stump(&bin, &edge, &g, &h, lambda, opts.learning_rate) else {
            break;
        };
        for (i, fi) in f.iter_mut().enumerate() {
            *fi += if x[i][s.feature] < s.threshold {
                s.below
            } else {
                s.above
            };
        }
        stumps.push(s);
    }
    Model { bias, stumps }
}

/// The split of largest gain over every feature's bins (first found wins a tie).
fn best_stump(
    bin: &[Vec<u8>],
    edge: &[Vec<f64>],
    g: &[f64],
    h: &[f64],
    lambda: f64,
    rate: f64,
) -> Option<Stump> {
    let (gt, ht): (f64, f64) = (g.iter().sum(), h.iter().sum());
    let score = |g: f64, h: f64| g * g / (h + lambda);
    let mut best: Option<(f64, Stump)> = None;
    for (j, e) in edge.iter().enumerate() {
        let mut hist = vec![(0.0, 0.0); e.len() + 1];
        for (i, b) in bin.iter().enumerate() {
            let c = &mut hist[b[j] as usize];
            c.0 += g[i];
            c.1 += h[i];
        }
        let (mut gl, mut hl) = (0.0, 0.0);
        for k in 1..=e.len() {
            gl += hist[k - 1].0;
            hl += hist[k - 1].1;
            let (gr, hr) = (gt - gl, ht - hl);
            let gain = score(gl, hl) + score(gr, hr) - score(gt, ht);
            if gain > 1e-12 && best.as_ref().is_none_or(|b| gain > b.0) {
                let stump = Stump {
                    feature: j,
                    threshold: e[k - 1],
                    below: rate * gl / (hl + lambda),
                    above: rate * gr / (hr + lambda),
                };
                best = Some((gain, stump));
            }
        }
    }
    best.map(|b| b.1)
}

/// A model trained on the trials for which `keep` holds, each lab weighing the same.
fn train_on(
    trials: &[(&LabTrial, Samples)],
    keep: impl Fn(&str) -> bool,
    opts: &TrainOptions,
) -> Model {
    let mut per_lab: std::collections::BTreeMap<&str, usize> = Default::default();
    for (t, s) in trials.iter().filter(|(t, _)| keep(&t.lab)) {
        *per_lab.entry(t.lab.as_str()).or_default() += s.len();
    }
    let (mut x, mut y, mut w) = (Vec::new(), Vec::new(), Vec::new());
    for (t, s) in trials.iter().filter(|(t, _)| keep(&t.lab)) {
        let wt = 1.0 / per_lab[t.lab.as_str()].max(1) as f64;
        for (xi, yi) in s {
            x.push(xi.clone());
            y.push(*yi);
            w.push(wt);
        }
    }
    fit(&x, &y, &w, opts)
}

/// The weights file: the model of every lab, and one per lab trained without it.
pub fn train(trials: &[LabTrial], opts: &TrainOptions) -> Weights {
    let data: Vec<(&LabTrial, Samples)> = trials.iter().map(|t| (t, samples(t, opts))).collect();
    let mut labs: Vec<&str> = trials.iter().map(|t| t.lab.as_str()).collect();
    labs.sort_unstable();
    labs.dedup();
    Weights {
        version: WEIGHTS_VERSION,
        features: feature_names(),
        options: *opts,
        model: train_on(&data, |_| true, opts),
        folds: labs
            .iter()
            .map(|&lab| Fold {
                lab: lab.to_string(),
                model: train_on(&data, |l| l != lab, opts),
            })
            .collect(),
        trials: data
            .iter()
            .map(|(t, s)| TrainedTrial {
                lab: t.lab.clone(),
                file: t.file.clone(),
                fingerprint: t.fingerprint.clone(),
                labelled_samples: s.len(),
            })
            .collect(),
    }
}

/// Each trial's events by the model that left its lab out (the fold of its lab in `weights`);
/// `None` for a trial without features or whose lab has no fold.
pub fn leave_one_lab_out(weights: &Weights, trials: &[LabTrial]) -> Vec<Option<Events>> {
    trials
        .iter()
        .map(|t| {
            let fold = weights.folds.iter().find(|f| f.lab == t.lab)?;
            let feet: [FootFeatures; 2] = features(&t.input, &t.walk)?;
            Some(super::learned::detect_features(&feet, &fold.model))
        })
        .collect()
}
