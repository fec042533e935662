//! Blending several trials of one subject over the normalised gait cycle — the paper's
//! interpolation in a motion database (§6.3), for users who bring several captured trials.
//!
//! How: each trial gives one full right gait cycle (two successive right heel strikes with every
//! centre measured between). Each cycle is expressed in its own walking frame — origin on the
//! floor under the pelvis at the first heel strike, axes along the progression, to the left and
//! up, heights above the trial's floor — so that trials recorded in different directions or
//! places line up. The cycles are sampled at the same phases φ ∈ [0, 1) and every centre is the
//! weighted mean of the trials' centres at φ. A captured cycle does not close exactly (its end
//! is not its start moved by one stride): the mismatch of each centre is taken off linearly over
//! the cycle, so that repeated cycles join without a jump. The blended cycle lasts Σ wᵢ Tᵢ; it is played
//! `cycles` times, each shifted by the weighted stride (the pelvis's displacement over a cycle),
//! and placed in the first trial's walking frame. Weights are normalised to sum to one.
//!
//! The result is a trial whose markers are the articular centres (the `locoproof-centres` set
//! reads it back, also from a written TRC), analysed like any captured motion.

use std::collections::BTreeMap;

use glam::DVec3;

use crate::adapt::AdaptError;
use crate::events::Events;
use crate::model::markerset::{CentreDef, MarkerSet};
use crate::model::pipeline::Model;
use crate::trial::{Markers, Trial};
use serde::Serialize;

/// One trial to blend: its clock and axes, its model (the centres) and its events.
pub struct BlendInput<'a> {
    pub trial: &'a Trial,
    pub model: &'a Model,
    pub events: &'a Events,
}

#[derive(Debug)]
pub struct Blend {
    /// Markers named as the centres, at the first trial's rate, starting at t = 0.
    pub trial: Trial,
    /// The marker set that reads `trial` (each centre is the marker of its name).
    pub set: MarkerSet,
    pub cycle_s: f64,
    /// The normalised weights, and each trial's cycle `[start, end]` on its clock.
    pub weights: Vec<f64>,
    pub cycles: Vec<[f64; 2]>,
}

const DERIVED: [&str; 3] = ["mid_hip", "r_hand_end", "l_hand_end"];

fn bad(why: String) -> AdaptError {
    AdaptError::Blend(why)
}

/// Linear interpolation of a trajectory at a time on the trial's clock.
fn sample(t: &Trial, track: &[DVec3], time_s: f64) -> DVec3 {
    let f = (time_s - t.first_frame_time_s) * t.point_rate_hz;
    let i = (f.floor().max(0.0) as usize).min(track.len().saturating_sub(2));
    let a = (f - i as f64).clamp(0.0, 1.0);
    track[i] * (1.0 - a) + track[i + 1] * a
}

struct Cycle {
    start_s: f64,
    end_s: f64,
    origin: DVec3,
    prog: DVec3,
    left: DVec3,
    up: DVec3,
    floor_m: f64,
}

impl Cycle {
    fn local(&self, p: DVec3) -> DVec3 {
        let d = p - self.origin;
        DVec3::new(
            d.dot(self.prog),
            d.dot(self.left),
            p.dot(self.up) - self.floor_m,
        )
    }
    fn lab(&self, q: DVec3) -> DVec3 {
        self.origin + self.prog * q.x + self.left * q.y + self.up * (q.z + self.floor_m)
    }
}

/// Trial `k`'s first complete right gait cycle (two right heel strikes with every centre of
/// `names` and the pelvis measured between) and its walking frame.
fn cycle_of(k: usize, b: &BlendInput, names: &[String], up: DVec3) -> Result<Cycle, AdaptError> {
    let which = format!("trial {}", k + 1);
    if b.trial.vertical_axis.unit() != up {
        return Err(bad(format!(
            "{which} has another vertical axis than trial 1"
        )));
    }
    let c = &b.model.centres;
    let tracks: Vec<&[DVec3]> = names
        .iter()
        .map(|n| {
            c.trajectory(n)
                .ok_or_else(|| bad(format!("{which} has no centre {n} (trial 1 has)")))
        })
        .collect::<Result<_, _>>()?;
    let mid = c
        .trajectory("mid_hip")
        .ok_or_else(|| bad(format!("{which} has no pelvis")))?;
    let mut hs = b.events.right.heel_strike.clone();
    hs.sort_by(f64::total_cmp);
    let last = b.trial.frame_time_s(b.trial.frames().saturating_sub(1));
    let complete = hs.windows(2).find(|p| {
        let (a, e) = (p[0], p[1]);
        let (fa, fe) = (
            b.trial.frame_at(a).max(0) as usize,
            b.trial.frame_at(e) as usize + 1,
        );
        a >= b.trial.first_frame_time_s
            && e <= last
            && e > a
            && tracks
                .iter()
                .chain(std::iter::once(&mid))
                .all(|t| t[fa..fe.min(t.len())].iter().all(|p| p.is_finite()))
    });
    let Some(p) = complete else {
        return Err(bad(format!(
            "{which} has no complete right gait cycle (two right heel strikes with every centre measured between)"
        )));
    };
    let input = crate::events::input_from_model(b.model, b.trial);
    let prog = DVec3::from_array(input.walk().progression);
    let prog = (prog - up * prog.dot(up)).normalize_or(DVec3::NAN);
    if !prog.is_finite() {
        return Err(bad(format!("{which}: no walking direction")));
    }
    let m0 = sample(b.trial, mid, p[0]);
    Ok(Cycle {
        start_s: p[0],
        end_s: p[1],
        origin: m0 - up * m0.dot(up),
        prog,
        left: up.cross(prog),
        up,
        floor_m: crate::dynamics::floor_height(b.model, up),
    })
}

/// The marker set that reads a blend: each centre the marker of its name.
fn centres_set(names: &[String]) -> MarkerSet {
    MarkerSet {
        name: "locoproof-centres".into(),
        description: "the blended articular centres".into(),
        requires: Vec::new(),
        pelvis: None,
        centres: names
            .iter()
            .map(|n| {
                (
                    n.clone(),
                    CentreDef::Mean {
                        mean: vec![n.clone()],
                    },
                )
            })
            .collect::<BTreeMap<_, _>>(),
        optional: Vec::new(),
    }
}

pub fn blend(inputs: &[BlendInput], weights: &[f64], cycles: usize) -> Result<Blend, AdaptError> {
    let Some(first) = inputs.first() else {
        return Err(bad("no trial to blend".into()));
    };
    if weights.len() != inputs.len() {
        return Err(bad(format!(
            "{} weights for {} trials",
            weights.len(),
            inputs.len()
        )));
    }
    if weights.iter().any(|w| !w.is_finite() || *w < 0.0) || weights.iter().sum::<f64>() <= 0.0 {
        return Err(bad(format!(
            "weights must be non-negative with a positive sum, not {weights:?}"
        )));
    }
    if cycles == 0 {
        return Err(bad("at least one cycle".into()));
    }
    let total: f64 = weights.iter().sum();
    let w: Vec<f64> = weights.iter().map(|x| x / total).collect();
    let names: Vec<String> = first
        .model
        .centres
        .names
        .iter()
        .filter(|n| !DERIVED.contains(&n.as_str()))
        .cloned()
        .collect();
    let up = first.trial.vertical_axis.unit();
    let mut cyc = Vec::new();
    for (k, b) in inputs.iter().enumerate() {
        cyc.push(cycle_of(k, b, &names, up)?);
    }
    let cycle_s: f64 = cyc
        .iter()
        .zip(&w)
        .map(|(c, w)| (c.end_s - c.start_s) * w)
        .sum();
    let rate = first.trial.point_rate_hz;
    let per_cycle = (cycle_s * rate).round().max(2.0) as usize;
    // The weighted stride: the pelvis's horizontal displacement over a cycle.
    let stride: DVec3 = inputs
        .iter()
        .zip(&cyc)
        .zip(&w)
        .map(|((b, c), w)| {
            let mid = b.model.centres.trajectory("mid_hip").unwrap_or(&[]);
            let d =
                c.local(sample(b.trial, mid, c.end_s)) - c.local(sample(b.trial, mid, c.start_s));
            DVec3::new(d.x, d.y, 0.0) * *w
        })
        .sum();
    // Every trial's tracks of the blended centres, looked up once.
    let tracks: Vec<Vec<&[DVec3]>> = inputs
        .iter()
        .map(|b| {
            names
                .iter()
                .map(|n| b.model.centres.trajectory(n).unwrap_or(&[]))
                .collect()
        })
        .collect();
    // Each trial's loop mismatch per centre: what its cycle's end misses of its start moved by
    // its stride; taken off linearly over the cycle so that the repeated cycles join.
    let mismatch: Vec<Vec<DVec3>> = inputs
        .iter()
        .zip(&cyc)
        .zip(&tracks)
        .map(|((b, c), tr)| {
            let mid = b.model.centres.trajectory("mid_hip").unwrap_or(&[]);
            let d =
                c.local(sample(b.trial, mid, c.end_s)) - c.local(sample(b.trial, mid, c.start_s));
            let own = DVec3::new(d.x, d.y, 0.0);
            tr.iter()
                .map(|t| {
                    c.local(sample(b.trial, t, c.end_s))
                        - c.local(sample(b.trial, t, c.start_s))
                        - own
                })
                .collect()
        })
        .collect();
    let frames = per_cycle * cycles + 1;
    let mut markers = Markers::new(names.clone(), frames);
    for ci in 0..names.len() {
        for f in 0..frames {
            let (rep, k) = (f / per_cycle, f % per_cycle);
            let (rep, phase) = if rep == cycles {
                (cycles - 1, 1.0)
            } else {
                (rep, k as f64 / per_cycle as f64)
            };
            let q: DVec3 = inputs
                .iter()
                .zip(&cyc)
                .zip(&w)
                .zip(tracks.iter().zip(&mismatch))
                .map(|(((b, c), w), (tr, mm))| {
                    let t = c.start_s + phase * (c.end_s - c.start_s);
                    (c.local(sample(b.trial, tr[ci], t)) - mm[ci] * phase) * *w
                })
                .sum();
            markers.set(f, ci, cyc[0].lab(q + stride * rep as f64));
        }
    }
    let mut trial = Trial::empty(first.trial.format);
    trial.point_rate_hz = rate;
    trial.vertical_axis = first.trial.vertical_axis;
    trial.subject = first.trial.subject.clone();
    trial.markers = markers;
    let set = centres_set(&names);
    Ok(Blend {
        trial,
        set,
        cycle_s,
        weights: w,
        cycles: cyc.iter().map(|c| [c.start_s, c.end_s]).collect(),
    })
}

/// The analysis of a blend: its centres are already low-passed, so they are not filtered again.
pub fn analyze_blend(
    b: &Blend,
    opts: &crate::dynamics::analysis::AnalysisOptions,
) -> Result<crate::dynamics::analysis::Analysis, AdaptError> {
    let mut o = opts.clone();
    o.model.markerset = Some(b.set.clone());
    o.model.cutoff_hz = None;
    o.model.static_trial = None;
    o.model.osim = None;
    Ok(crate::dynamics::analysis::analyze(&b.trial, &o)?)
}
/// Walking speed over the analysis: the pelvis's horizontal travel per second (0 on a
/// treadmill).
fn pelvis_speed(a: &crate::dynamics::analysis::Analysis) -> f64 {
    let Some(m) = a.model.centres.trajectory("mid_hip") else {
        return f64::NAN;
    };
    let ok: Vec<(usize, glam::DVec3)> = m
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, p)| p.is_finite())
        .collect();
    match (ok.first(), ok.last()) {
        (Some((i, p)), Some((j, q))) if j > i => {
            let d = *q - *p;
            (d - a.up * d.dot(a.up)).length() / ((j - i) as f64 / a.rate_hz)
        }
        _ => f64::NAN,
    }
}

/// The `blend` command's work on its captures: each analysed, blended, the blend analysed.
/// Returns the report and the blend (whose trial the command may write).
pub fn blend_captures(
    trials: &[Trial],
    weights: Option<&[f64]>,
    cycles: usize,
    opts: &crate::dynamics::analysis::AnalysisOptions,
) -> Result<(BlendReport, Blend), AdaptError> {
    if trials.is_empty() {
        return Err(AdaptError::Refused("blend needs at least one trial".into()));
    }
    let mut analyses = Vec::new();
    for t in trials {
        let a =
            crate::dynamics::analysis::analyze(t, opts).map_err(|source| AdaptError::Trial {
                file: t
                    .path
                    .as_deref()
                    .map(|p| p.display().to_string())
                    .unwrap_or_default(),
                source: Box::new(source),
            })?;
        analyses.push(a);
    }
    let inputs: Vec<crate::adapt::blend::BlendInput> = trials
        .iter()
        .zip(&analyses)
        .map(|(t, a)| crate::adapt::blend::BlendInput {
            trial: t,
            model: &a.model,
            events: &a.events,
        })
        .collect();
    let equal = vec![1.0; trials.len()];
    let b = crate::adapt::blend::blend(&inputs, weights.unwrap_or(&equal), cycles)?;
    // The same subject: the first trial's mass unless one is given.
    let mut bopts = opts.clone();
    bopts.model.subject.mass_kg = Some(
        opts.model
            .subject
            .mass_kg
            .unwrap_or(analyses[0].model.body.mass_kg),
    );
    let a = crate::adapt::blend::analyze_blend(&b, &bopts)?;
    let blended = trials
        .iter()
        .zip(&analyses)
        .zip(&b.cycles)
        .map(|((t, x), c)| BlendedTrial {
            file: t.path.clone(),
            cycle_s: c[1] - c[0],
            cycle_start_s: c[0],
            speed_m_s: pelvis_speed(x),
            peak_vertical_grf_n: x.peak_vertical_grf_n(),
            verdict: x.validation.verdict,
            mass_kg: x.model.body.mass_kg,
        })
        .collect();
    let report = BlendReport {
        weights: b.weights.clone(),
        cycles,
        cycle_s: b.cycle_s,
        speed_m_s: pelvis_speed(&a),
        mass_kg: a.model.body.mass_kg,
        peak_vertical_grf_n: a.peak_vertical_grf_n(),
        verdict: a.validation.verdict,
        reasons: a.validation.reasons,
        trials: blended,
        out: None,
    };
    Ok((report, b))
}

/// The `blend` document ([`blend_captures`]).
#[derive(Clone, Debug, Serialize)]
pub struct BlendReport {
    pub weights: Vec<f64>,
    pub cycles: usize,
    pub cycle_s: f64,
    pub speed_m_s: f64,
    pub mass_kg: f64,
    pub peak_vertical_grf_n: f64,
    pub verdict: crate::dynamics::verdict::Verdict,
    pub reasons: Vec<String>,
    pub trials: Vec<BlendedTrial>,
    /// The file the blend was written to (set by the command that wrote it).
    pub out: Option<std::path::PathBuf>,
}

/// One trial of a [`BlendReport`]: its cycle, speed, peak vertical GRF, verdict and mass.
#[derive(Clone, Debug, Serialize)]
pub struct BlendedTrial {
    pub file: Option<std::path::PathBuf>,
    pub cycle_s: f64,
    pub cycle_start_s: f64,
    pub speed_m_s: f64,
    pub peak_vertical_grf_n: f64,
    pub verdict: crate::dynamics::verdict::Verdict,
    pub mass_kg: f64,
}
