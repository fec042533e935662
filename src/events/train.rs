//! Training the learned detector (`events::learned`): per-frame labels from visible ground truth
//! only, boosted stumps fitted by Newton steps on the logistic loss, one model per left-out lab,
//! each with its learning rate and rounds chosen by leave-one-lab-out over the labs it is trained
//! on ([`LEARNING_RATES`], [`ROUNDS`]).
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
fn train_on(data: &[Prepared], keep: impl Fn(&str) -> bool, opts: &TrainOptions) -> Model {
    let kept = || data.iter().filter(|p| keep(&p.trial.lab));
    let mut per_lab: std::collections::BTreeMap<&str, usize> = Default::default();
    for p in kept() {
        *per_lab.entry(p.trial.lab.as_str()).or_default() += p.samples.len();
    }
    let (mut x, mut y, mut w) = (Vec::new(), Vec::new(), Vec::new());
    for p in kept() {
        let wt = 1.0 / per_lab[p.trial.lab.as_str()].max(1) as f64;
        for (xi, yi) in &p.samples {
            x.push(xi.clone());
            y.push(*yi);
            w.push(wt);
        }
    }
    fit(&x, &y, &w, opts)
}

/// The learning rates and numbers of rounds the training chooses among, for every model it
/// makes: by leave-one-lab-out over the labs that model is trained on (nested for the
/// folds: a fold's choice never sees its left-out lab). The detector's first options (150
/// rounds at 0.2) are among them.
pub const LEARNING_RATES: [f64; 2] = [0.05, 0.2];
pub const ROUNDS: [usize; 5] = [25, 50, 100, 150, 300];

/// A trial's training samples and its features for detection.
struct Prepared<'a> {
    trial: &'a LabTrial,
    samples: Samples,
    feet: Option<[FootFeatures; 2]>,
}

/// The options' figure of merit on held-out trials: the median over trial-references of the
/// heel strikes' MAE plus that of the toe offs' (issue 26's per-trial medians; the upper
/// median, as its test takes it), ms. Lower is better.
fn merit(scores: &[crate::events::score::Score]) -> f64 {
    let median = |f: fn(&crate::events::score::Score) -> f64| {
        let mut v: Vec<f64> = scores.iter().map(f).filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::INFINITY)
    };
    median(|s| s.heel_strike_mae_ms) + median(|s| s.toe_off_mae_ms)
}

/// The trial's scores (against its plates, against its own events) for `events`.
fn scores_of(t: &LabTrial, events: &Events) -> Vec<crate::events::score::Score> {
    [&t.plates, &t.visual]
        .into_iter()
        .flatten()
        .map(|r| {
            let mut s = crate::events::score::Score::default();
            s.add(r, events, t.input.rate_hz);
            s
        })
        .collect()
}

/// Every model's training set, as the labs it leaves out (sorted), with its learning rate's
/// index: one model per set at the largest number of rounds, the smaller ones its prefixes
/// (boosting adds one stump a round, so `r` rounds are the first `r` stumps).
type Cache = std::collections::BTreeMap<(Vec<String>, usize), Model>;

/// The options chosen for a model trained on every lab but `outer` (None: every lab).
fn choose(
    data: &[Prepared],
    cache: &Cache,
    outer: Option<&str>,
    base: &TrainOptions,
) -> TrainOptions {
    let held: Vec<&str> = scored_labs(data)
        .into_iter()
        .filter(|l| Some(*l) != outer)
        .collect();
    let mut best: Option<(f64, TrainOptions)> = None;
    for (k, &rate) in LEARNING_RATES.iter().enumerate() {
        for &rounds in &ROUNDS {
            let mut scores = Vec::new();
            for lab in &held {
                let model = prefix(&cache[&(left_out(outer, Some(lab)), k)], rounds);
                for p in data.iter().filter(|p| p.trial.lab == *lab) {
                    if let Some(feet) = &p.feet {
                        let ev = super::learned::detect_features(feet, &model);
                        scores.extend(scores_of(p.trial, &ev));
                    }
                }
            }
            let m = merit(&scores);
            if best.as_ref().is_none_or(|b| m < b.0) {
                let o = TrainOptions {
                    rounds,
                    learning_rate: rate,
                    ..*base
                };
                best = Some((m, o));
            }
        }
    }
    best.map_or(*base, |b| b.1)
}

/// The first `rounds` stumps of a model: the model boosting makes in `rounds` rounds (each round
/// adds one stump and reads only those before it).
fn prefix(full: &Model, rounds: usize) -> Model {
    Model {
        bias: full.bias,
        stumps: full.stumps.iter().take(rounds).cloned().collect(),
    }
}

/// The labs with a trial that gives training samples and a reference to score against.
fn scored_labs<'a>(data: &'a [Prepared]) -> Vec<&'a str> {
    let mut labs: Vec<&str> = data
        .iter()
        .filter(|p| !p.samples.is_empty() && p.feet.is_some())
        .filter(|p| p.trial.plates.is_some() || p.trial.visual.is_some())
        .map(|p| p.trial.lab.as_str())
        .collect();
    labs.sort_unstable();
    labs.dedup();
    labs
}

fn left_out(a: Option<&str>, b: Option<&str>) -> Vec<String> {
    let mut v: Vec<String> = [a, b].into_iter().flatten().map(str::to_string).collect();
    v.sort();
    v.dedup();
    v
}

/// The weights file: the model of every lab, and one per lab trained without it, each with
/// the learning rate and rounds chosen by leave-one-lab-out over the labs it is trained on
/// ([`LEARNING_RATES`], [`ROUNDS`]; `base` gives the other options).
pub fn train(trials: &[LabTrial], base: &TrainOptions) -> Weights {
    use rayon::prelude::*;
    let data: Vec<Prepared> = trials
        .iter()
        .map(|t| Prepared {
            trial: t,
            samples: samples(t, base),
            feet: features(&t.input, &t.walk),
        })
        .collect();
    let mut labs: Vec<&str> = trials.iter().map(|t| t.lab.as_str()).collect();
    labs.sort_unstable();
    labs.dedup();
    let held = scored_labs(&data);
    // The training sets every choice reads: every lab but one scored lab, and every lab but
    // one lab and one scored lab.
    let mut sets: Vec<Vec<String>> = held.iter().map(|h| left_out(None, Some(h))).collect();
    for l in &labs {
        sets.extend(held.iter().map(|h| left_out(Some(l), Some(h))));
    }
    sets.sort();
    sets.dedup();
    let pairs: Vec<(Vec<String>, usize)> = sets
        .into_iter()
        .flat_map(|s| (0..LEARNING_RATES.len()).map(move |k| (s.clone(), k)))
        .collect();
    let cache: Cache = pairs
        .into_par_iter()
        .map(|(set, k)| {
            let o = TrainOptions {
                rounds: ROUNDS[ROUNDS.len() - 1],
                learning_rate: LEARNING_RATES[k],
                ..*base
            };
            let m = train_on(&data, |l| !set.iter().any(|s| s == l), &o);
            ((set, k), m)
        })
        .collect();
    let options = choose(&data, &cache, None, base);
    let folds = labs
        .par_iter()
        .map(|&lab| {
            let o = choose(&data, &cache, Some(lab), base);
            // A scored lab's fold is a prefix of a model the choices trained already.
            let k = LEARNING_RATES.iter().position(|r| *r == o.learning_rate);
            let model = match k.and_then(|k| cache.get(&(left_out(None, Some(lab)), k))) {
                Some(full) => prefix(full, o.rounds),
                None => train_on(&data, |l| l != lab, &o),
            };
            Fold {
                lab: lab.to_string(),
                options: o,
                model,
            }
        })
        .collect();
    Weights {
        version: WEIGHTS_VERSION,
        features: feature_names(),
        options,
        model: train_on(&data, |_| true, &options),
        folds,
        trials: data
            .iter()
            .map(|p| TrainedTrial {
                lab: p.trial.lab.clone(),
                file: p.trial.file.clone(),
                fingerprint: p.trial.fingerprint.clone(),
                labelled_samples: p.samples.len(),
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
