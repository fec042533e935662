//! One trial, end to end: model → events → segment dynamics → estimated ground reactions (every
//! double-support method) → joint moments top-down (estimated GRF) and bottom-up (measured GRF)
//! → residuals → validation against the plates and the literature (§6.1).

use glam::DVec3;
use serde::Serialize;
use thiserror::Error;

use super::joints::{all_joints, EndLoad, JointLoad};
use super::{
    contacts, estimate_grf, right_axis, sagittal_of, segment_motions, whole_body, DoubleSupport,
    Estimate, Sagittal, GRAVITY_M_S2,
};
use crate::events::{self, Events, Thresholds};
use crate::model::pipeline::{self, Model, ModelError, ModelOptions};
use crate::trial::{GroundReaction, Side, Trial};

#[derive(Debug, Error)]
pub enum AnalysisError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("events: {0}")]
    Events(String),
}

#[derive(Clone, Debug)]
pub struct AnalysisOptions {
    pub model: ModelOptions,
    /// Event method (`best`, `speed`, …, `forceplate`); None: the automatic choice.
    pub events: Option<String>,
    pub double_support: DoubleSupport,
    /// Trim at each end for the RMS figures, s.
    pub trim_s: f64,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        AnalysisOptions {
            model: ModelOptions::default(),
            events: None,
            double_support: DoubleSupport::Smooth,
            trim_s: 0.2,
        }
    }
}

/// Ground reactions per foot at the frames.
#[derive(Clone, Debug, Default, Serialize)]
pub struct FeetGrf {
    pub left: Vec<DVec3>,
    pub right: Vec<DVec3>,
    #[serde(skip)]
    pub left_cop: Vec<DVec3>,
    #[serde(skip)]
    pub right_cop: Vec<DVec3>,
    #[serde(skip)]
    pub left_free: Vec<f64>,
    #[serde(skip)]
    pub right_free: Vec<f64>,
    /// Frames where the measurement covers the foot: always for a per-foot record (.mot), and
    /// around the contacts for force plates (a foot off the plates is not measured).
    #[serde(skip)]
    pub left_covered: Vec<bool>,
    #[serde(skip)]
    pub right_covered: Vec<bool>,
}

/// RMS errors of one estimate against the measurement, per foot and component.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Rmse {
    /// [vertical, fore-aft, lateral], N.
    pub left_n: [f64; 3],
    pub right_n: [f64; 3],
    /// The same in body weights.
    pub left_bw: [f64; 3],
    pub right_bw: [f64; 3],
    /// Over double-support frames only, both feet, N.
    pub double_support_n: [f64; 3],
    pub frames: usize,
}

#[derive(Clone, Debug, Serialize)]
pub struct Check {
    pub name: String,
    pub passed: bool,
    pub detail: String,
    /// Frames where the check fails.
    pub frames: Vec<usize>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Validation {
    pub rmse: Option<Rmse>,
    pub checks: Vec<Check>,
    pub verdict: String,
    pub reasons: Vec<String>,
}

pub struct Analysis {
    pub model: Model,
    pub rate_hz: f64,
    pub time_s: Vec<f64>,
    pub body_weight_n: f64,
    pub events_method: String,
    pub events: Events,
    pub estimate: Estimate,
    /// The method `estimate` was made with.
    pub double_support: DoubleSupport,
    /// Every double-support method, for the side-by-side figures (empty when there is no
    /// measured ground reaction to compare them with).
    pub methods: Vec<(DoubleSupport, Estimate)>,
    pub measured: Option<FeetGrf>,
    pub moments_estimated: (Sagittal, Sagittal),
    pub moments_measured: Option<(Sagittal, Sagittal)>,
    /// Every joint's load with the estimated ground reactions (see [`crate::dynamics::joints`]).
    pub joints_estimated: Vec<JointLoad>,
    /// The same with the measured ground reactions (the bottom-up solution).
    pub joints_measured: Option<Vec<JointLoad>>,
    /// Whole-body residual with measured GRF: Σ m(a − g) − F_measured, and the moment.
    pub residual_force_n: Vec<DVec3>,
    pub residual_moment_nm: Vec<DVec3>,
    pub up: DVec3,
    pub progression: DVec3,
    pub right: Vec<DVec3>,
    pub validation: Validation,
}

impl Analysis {
    /// The largest estimated vertical ground reaction of either foot, N.
    pub fn peak_vertical_grf_n(&self) -> f64 {
        self.estimate
            .left_n
            .iter()
            .chain(&self.estimate.right_n)
            .map(|f| f.dot(self.up))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Measured ground reactions per foot at the frame times: each series averaged over the frame's
/// window; a series without a foot goes, sample window by window, to the foot nearest its COP.
pub fn measured_per_foot(
    series: &[GroundReaction],
    times: &[f64],
    rate_hz: f64,
    model: &Model,
    up: DVec3,
) -> FeetGrf {
    let n = times.len();
    let mut out = FeetGrf {
        left: vec![DVec3::ZERO; n],
        right: vec![DVec3::ZERO; n],
        left_cop: vec![DVec3::NAN; n],
        right_cop: vec![DVec3::NAN; n],
        left_free: vec![0.0; n],
        right_free: vec![0.0; n],
        left_covered: vec![false; n],
        right_covered: vec![false; n],
    };
    let c = &model.centres;
    let mid = |s: &str, i: usize| -> DVec3 {
        match (
            c.get(i, &format!("{s}_heel")),
            c.get(i, &format!("{s}_toe")),
        ) {
            (Some(h), Some(t)) => (h + t) / 2.0,
            _ => DVec3::NAN,
        }
    };
    let mut wsum_l = vec![0.0; n];
    let mut wsum_r = vec![0.0; n];
    let mut cop_l = vec![DVec3::ZERO; n];
    let mut cop_r = vec![DVec3::ZERO; n];
    for g in series {
        for (i, &t) in times.iter().enumerate() {
            let a = ((t - 0.5 / rate_hz - g.first_time_s) * g.rate_hz)
                .ceil()
                .max(0.0) as usize;
            let b = (((t + 0.5 / rate_hz - g.first_time_s) * g.rate_hz)
                .floor()
                .max(-1.0)
                + 1.0) as usize;
            let b = b.min(g.len());
            if a >= b {
                continue;
            }
            let k = (b - a) as f64;
            let f: DVec3 = g.force_n[a..b].iter().sum::<DVec3>() / k;
            let cops: Vec<DVec3> = g.cop_m[a..b]
                .iter()
                .copied()
                .filter(|p| p.is_finite())
                .collect();
            let cop = if cops.is_empty() {
                DVec3::NAN
            } else {
                cops.iter().sum::<DVec3>() / cops.len() as f64
            };
            let free: f64 = g.free_moment_nm[a..b]
                .iter()
                .filter(|v| v.is_finite())
                .sum::<f64>()
                / k;
            let side = g.side.or_else(|| {
                if !cop.is_finite() {
                    return None;
                }
                events::nearest_foot(cop, mid("l", i), mid("r", i), up)
            });
            let Some(side) = side else { continue };
            let w = f.dot(up).max(0.0);
            if g.side.is_some() || w > crate::io::forceplate::COP_THRESHOLD_N {
                if side == Side::Left {
                    out.left_covered[i] = true;
                } else {
                    out.right_covered[i] = true;
                }
            }
            if side == Side::Left {
                out.left[i] += f;
                out.left_free[i] += free;
                if cop.is_finite() && w > 0.0 {
                    cop_l[i] += cop * w;
                    wsum_l[i] += w;
                }
            } else {
                out.right[i] += f;
                out.right_free[i] += free;
                if cop.is_finite() && w > 0.0 {
                    cop_r[i] += cop * w;
                    wsum_r[i] += w;
                }
            }
        }
    }
    // Plate contacts cover 0.1 s either side (detection errors at heel strike and toe off count).
    let pad = (0.1 * rate_hz).round() as usize;
    for cov in [&mut out.left_covered, &mut out.right_covered] {
        let src = cov.clone();
        for (i, &c) in src.iter().enumerate() {
            if c {
                for v in cov
                    .iter_mut()
                    .take((i + pad + 1).min(n))
                    .skip(i.saturating_sub(pad))
                {
                    *v = true;
                }
            }
        }
    }
    for i in 0..n {
        if wsum_l[i] > 0.0 {
            out.left_cop[i] = cop_l[i] / wsum_l[i];
        }
        if wsum_r[i] > 0.0 {
            out.right_cop[i] = cop_r[i] / wsum_r[i];
        }
    }
    out
}

fn components(f: DVec3, up: DVec3, prog: DVec3, right: DVec3) -> [f64; 3] {
    [f.dot(up), f.dot(prog), f.dot(right)]
}

/// RMS of estimate − measurement over frames `range` where both are finite.
pub fn rmse(
    est: &Estimate,
    meas: &FeetGrf,
    range: std::ops::Range<usize>,
    up: DVec3,
    prog: DVec3,
    right: &[DVec3],
    bw: f64,
) -> Rmse {
    let mut r = Rmse::default();
    let mut acc = [[0.0; 3]; 2];
    let mut dacc = [0.0; 3];
    let (mut counts, mut nd) = ([0usize; 2], 0usize);
    for i in range {
        let z = right[i];
        if !z.is_finite() {
            continue;
        }
        let pairs = [
            (est.left_n[i], meas.left[i], meas.left_covered[i]),
            (est.right_n[i], meas.right[i], meas.right_covered[i]),
        ];
        for (k, (a, b, covered)) in pairs.iter().enumerate() {
            if !(*covered && a.is_finite() && b.is_finite()) {
                continue;
            }
            let d = components(*a - *b, up, prog, z);
            for c in 0..3 {
                acc[k][c] += d[c] * d[c];
                if est.double_support[i] {
                    dacc[c] += d[c] * d[c];
                }
            }
            counts[k] += 1;
            if est.double_support[i] {
                nd += 1;
            }
        }
    }
    let n = counts[0].max(counts[1]);
    let f = |s: f64, n: usize| {
        if n > 0 {
            (s / n as f64).sqrt()
        } else {
            f64::NAN
        }
    };
    for c in 0..3 {
        r.left_n[c] = f(acc[0][c], counts[0]);
        r.right_n[c] = f(acc[1][c], counts[1]);
        r.left_bw[c] = r.left_n[c] / bw;
        r.right_bw[c] = r.right_n[c] / bw;
        r.double_support_n[c] = f(dacc[c], nd);
    }
    r.frames = n;
    r
}

/// Literature checks of walking GRF on each complete stance of the estimate (§6.1).
fn literature_checks(
    est: &Estimate,
    events: &Events,
    times: &[f64],
    up: DVec3,
    prog: DVec3,
    right: &[DVec3],
    bw: f64,
) -> Vec<Check> {
    let mut hump = Check {
        name: "vertical double hump above body weight".into(),
        passed: true,
        detail: String::new(),
        frames: vec![],
    };
    let mut fore = hump.clone();
    fore.name = "fore-aft range about a third of vertical (0.15–0.5)".into();
    let mut brake = hump.clone();
    brake.name = "braking then propulsion".into();
    let mut lat = hump.clone();
    // The peak lateral force against the peak vertical one (the literature's 5–10 % BW against
    // about 1.1 BW); a range-to-range ratio would fail subject01's own plates (0.100 left).
    lat.name = "lateral peak under a tenth of the vertical peak, mostly medial".into();
    let mut stance = hump.clone();
    stance.name = "stance about 60 % of the cycle (50–70 %)".into();
    let frame = |t: f64| times.partition_point(|&x| x < t);
    let mut stances = 0;
    for side in [Side::Left, Side::Right] {
        let f = events.foot(side);
        let grf = if side == Side::Left {
            &est.left_n
        } else {
            &est.right_n
        };
        let medial_sign = if side == Side::Left { 1.0 } else { -1.0 };
        for &hs in &f.heel_strike {
            let Some(&to) = f.toe_off.iter().find(|&&t| t > hs) else {
                continue;
            };
            let (a, b) = (frame(hs), frame(to).min(grf.len()));
            if b <= a + 4 {
                continue;
            }
            stances += 1;
            let v: Vec<f64> = (a..b).map(|i| grf[i].dot(up)).collect();
            let half = v.len() / 2;
            let p1 = v[..half].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let p2 = v[half..].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let valley = v[v.len() / 4..3 * v.len() / 4]
                .iter()
                .cloned()
                .fold(f64::INFINITY, f64::min);
            if !(p1 > bw && p2 > bw && valley < p1.min(p2)) {
                hump.passed = false;
                hump.frames.push(a);
                hump.detail += &format!(
                    "{side:?} stance at frame {a}: peaks {:.2} and {:.2} BW, valley {:.2} BW; ",
                    p1 / bw,
                    p2 / bw,
                    valley / bw
                );
            }
            let ap: Vec<f64> = (a..b).map(|i| grf[i].dot(prog)).collect();
            let vr = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                - v.iter().cloned().fold(f64::INFINITY, f64::min);
            let apr = ap.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                - ap.iter().cloned().fold(f64::INFINITY, f64::min);
            let ratio = apr / vr;
            if !(0.15..=0.5).contains(&ratio) {
                fore.passed = false;
                fore.frames.push(a);
                fore.detail += &format!("{side:?} stance at frame {a}: ratio {ratio:.2}; ");
            }
            let m1 = ap[..half].iter().sum::<f64>() / half.max(1) as f64;
            let m2 = ap[half..].iter().sum::<f64>() / (ap.len() - half).max(1) as f64;
            if !(m1 < 0.0 && m2 > 0.0) {
                brake.passed = false;
                brake.frames.push(a);
                brake.detail += &format!(
                    "{side:?} stance at frame {a}: mean fore-aft {m1:.0} N then {m2:.0} N; "
                );
            }
            let ml: Vec<f64> = (a..b).map(|i| grf[i].dot(right[i]) * medial_sign).collect();
            let ml_peak = ml.iter().map(|x| x.abs()).fold(0.0, f64::max);
            let v_peak = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let medial = ml.iter().filter(|&&x| x > 0.0).count() as f64 / ml.len() as f64;
            if !(ml_peak < 0.1 * v_peak && medial > 0.5) {
                lat.passed = false;
                lat.frames.push(a);
                lat.detail += &format!(
                    "{side:?} stance at frame {a}: lateral peak {:.2} of the vertical peak, {:.0} % medial; ",
                    ml_peak / v_peak,
                    medial * 100.0
                );
            }
            if let Some(&next) = f.heel_strike.iter().find(|&&t| t > hs + 0.2) {
                let share = (to - hs) / (next - hs);
                if !(0.5..=0.7).contains(&share) {
                    stance.passed = false;
                    stance.frames.push(a);
                    stance.detail += &format!(
                        "{side:?} stance at frame {a}: {:.0} % of the cycle; ",
                        share * 100.0
                    );
                }
            }
        }
    }
    let mut checks = vec![hump, fore, brake, lat, stance];
    for c in &mut checks {
        if c.detail.is_empty() {
            c.detail = if stances == 0 {
                "no complete stance".into()
            } else {
                format!("{stances} stance(s) checked")
            };
            if stances == 0 {
                c.passed = false;
            }
        }
    }
    checks
}

pub fn analyze(
    trial: &Trial,
    forces: Option<&Trial>,
    opts: &AnalysisOptions,
) -> Result<Analysis, AnalysisError> {
    let model = pipeline::build(trial, &opts.model)?;
    let mut a = analyze_model(trial, model, forces, opts)?;
    if opts.model.subject.mass_kg.is_none() && trial.subject.mass_kg.is_none() {
        // Mass unknown to the user and the file: weigh the subject on the plates if they carry
        // all of a whole or half gait cycle, and analyse again with that mass (the centres and
        // angles do not depend on it: only the body is made again).
        if let Some((kg, why)) = mass_from_plates(&a) {
            let mut subject = opts.model.subject;
            subject.plates_mass_kg = Some(kg);
            let mut model = a.model;
            model.body = crate::model::body::build(&model.centres, &trial.subject, subject);
            a = analyze_model(trial, model, forces, opts)?;
            a.model.body.notes.push(why);
        }
    }
    Ok(a)
}

/// Body mass from the measured ground reactions: the mean total vertical force over windows
/// that the plates cover entirely, divided by g. A window runs between successive events of the
/// same kind on opposite feet (a half cycle; over it the vertical momentum of a steady, symmetric
/// walk returns to its start) or on the same foot (a cycle); it qualifies when, at 90 % of its
/// frames or more, every foot on the ground (by the kinematic events) stands on a plate. A
/// treadmill's plates cover every window. The mean over the qualifying windows is returned with
/// a note saying which.
pub fn mass_from_plates(a: &Analysis) -> Option<(f64, String)> {
    let m = a.measured.as_ref()?;
    let n = a.time_s.len();
    let cts = contacts(&a.events, &a.time_s);
    let t0 = *a.time_s.first()?;
    let frame = |t: f64| -> Option<usize> {
        let f = ((t - t0) * a.rate_hz).round();
        (f.is_finite() && f >= 0.0).then(|| (f as usize).min(n - 1))
    };
    let mut events: Vec<(f64, bool, bool)> = Vec::new(); // (time, left foot, heel strike)
    for (foot, left) in [(&a.events.left, true), (&a.events.right, false)] {
        events.extend(foot.heel_strike.iter().map(|&t| (t, left, true)));
        events.extend(foot.toe_off.iter().map(|&t| (t, left, false)));
    }
    events.sort_by(|x, y| x.0.total_cmp(&y.0));
    let ok = |k: usize| {
        (cts.left[k].is_none() || m.left_covered[k])
            && (cts.right[k].is_none() || m.right_covered[k])
    };
    let mut windows: Vec<(usize, usize, f64)> = Vec::new();
    for (i, &(t0, left0, hs0)) in events.iter().enumerate() {
        // The next event of the same kind (on the other foot, else on the same foot).
        let Some(&(t1, _, _)) = events[i + 1..].iter().find(|e| e.2 == hs0 && e.1 != left0) else {
            continue;
        };
        let (Some(f0), Some(f1)) = (frame(t0), frame(t1)) else {
            continue;
        };
        if f1 <= f0 + 2 {
            continue;
        }
        let good = (f0..f1).filter(|&k| ok(k)).count();
        if (good as f64) < 0.9 * (f1 - f0) as f64 {
            continue;
        }
        let mean = (f0..f1)
            .map(|k| (m.left[k] + m.right[k]).dot(a.up))
            .sum::<f64>()
            / (f1 - f0) as f64;
        windows.push((f0, f1, mean));
    }
    if windows.is_empty() {
        return None;
    }
    let w = windows.iter().map(|x| x.2).sum::<f64>() / windows.len() as f64;
    let kg = w / GRAVITY_M_S2;
    (kg.is_finite() && kg > 5.0).then(|| {
        let list: Vec<String> = windows
            .iter()
            .map(|(f0, f1, _)| format!("{:.2}–{:.2} s", a.time_s[*f0], a.time_s[*f1]))
            .collect();
        (
            kg,
            format!(
                "mass {kg:.1} kg from the plates: mean vertical force over {} half cycle(s) on the plates ({})",
                windows.len(),
                list.join(", ")
            ),
        )
    })
}

/// The analysis of an already built (possibly adapted) model; `trial` gives the clock, the
/// rate and the axes (its markers are not read again).
pub fn analyze_model(
    trial: &Trial,
    model: Model,
    forces: Option<&Trial>,
    opts: &AnalysisOptions,
) -> Result<Analysis, AnalysisError> {
    let rate = trial.point_rate_hz;
    let n = trial.frames();
    let up = trial.vertical_axis.unit();
    let times: Vec<f64> = (0..n).map(|f| trial.frame_time_s(f)).collect();
    let input = events::input_from_model(&model, trial);
    let walk = input.walk();
    let prog = DVec3::from_array(walk.progression);
    let gr_src: Option<&Trial> = if trial.ground_reactions.is_empty() {
        forces
    } else {
        Some(trial)
    };
    let (chosen, support) = events::choose(&input);
    let method = opts.events.clone().unwrap_or_else(|| chosen.to_string());
    let ev = if method == "forceplate" {
        let g = gr_src.ok_or_else(|| {
            AnalysisError::Events("forceplate events need ground reactions".into())
        })?;
        events::from_force(
            &g.ground_reactions,
            g.vertical_axis.unit(),
            crate::io::forceplate::COP_THRESHOLD_N,
            Some(&input),
        )
    } else {
        events::detect(&input, &method, support, &Thresholds::default()).ok_or_else(|| {
            AnalysisError::Events(format!("unknown or unusable method '{method}'"))
        })?
    };
    let motions = segment_motions(&model, rate);
    let (total_f, total_m) = whole_body(&motions, up, n);
    let cts = contacts(&ev, &times);
    // Every double-support method when there is a measurement to rank them against.
    let estimate = estimate_grf(&model, &total_f, &total_m, &cts, up, opts.double_support);
    let methods: Vec<(DoubleSupport, Estimate)> = if gr_src.is_some() {
        [
            DoubleSupport::Paper,
            DoubleSupport::Smooth,
            DoubleSupport::Hybrid,
        ]
        .into_iter()
        .map(|m| {
            let e = if m == opts.double_support {
                estimate.clone()
            } else {
                estimate_grf(&model, &total_f, &total_m, &cts, up, m)
            };
            (m, e)
        })
        .collect()
    } else {
        Vec::new()
    };
    let right = right_axis(&model, up);
    let bw = model.body.mass_kg * GRAVITY_M_S2;
    let zeros = vec![0.0; n];
    let joints_estimated = all_joints(
        &model,
        &motions,
        Some(EndLoad {
            force_n: &estimate.left_n,
            point_m: &estimate.left_cop_m,
            free_nm: &zeros,
        }),
        Some(EndLoad {
            force_n: &estimate.right_n,
            point_m: &estimate.right_cop_m,
            free_nm: &zeros,
        }),
        up,
    );
    let moments_estimated = (
        sagittal_of(&joints_estimated, Side::Left, &right),
        sagittal_of(&joints_estimated, Side::Right, &right),
    );
    let measured = gr_src.map(|g| {
        // Measured series are in the GRF file's frame; both OpenSim files and C3D share the lab.
        measured_per_foot(&g.ground_reactions, &times, rate, &model, up)
    });
    let mut residual_force_n = Vec::new();
    let mut residual_moment_nm = Vec::new();
    let mut joints_measured = None;
    let moments_measured = measured.as_ref().map(|m| {
        let all = all_joints(
            &model,
            &motions,
            Some(EndLoad {
                force_n: &m.left,
                point_m: &m.left_cop,
                free_nm: &m.left_free,
            }),
            Some(EndLoad {
                force_n: &m.right,
                point_m: &m.right_cop,
                free_nm: &m.right_free,
            }),
            up,
        );
        let sag = (
            sagittal_of(&all, Side::Left, &right),
            sagittal_of(&all, Side::Right, &right),
        );
        joints_measured = Some(all);
        for i in 0..n {
            let f = m.left[i] + m.right[i];
            residual_force_n.push(total_f[i] - f);
            let mut mm = DVec3::ZERO;
            for (fi, ci, ti) in [
                (m.left[i], m.left_cop[i], m.left_free[i]),
                (m.right[i], m.right_cop[i], m.right_free[i]),
            ] {
                if ci.is_finite() {
                    mm += ci.cross(fi) + up * ti;
                }
            }
            residual_moment_nm.push(total_m[i] - mm);
        }
        sag
    });
    let trim = (opts.trim_s * rate).round() as usize;
    let range = trim.min(n)..n.saturating_sub(trim).max(trim.min(n));
    let rm = measured
        .as_ref()
        .map(|m| rmse(&estimate, m, range.clone(), up, prog, &right, bw));
    let checks = literature_checks(&estimate, &ev, &times, up, prog, &right, bw);
    let mut reasons: Vec<String> = checks
        .iter()
        .filter(|c| !c.passed)
        .map(|c| format!("{}: {}", c.name, c.detail))
        .collect();
    if let Some(r) = &rm {
        let worst = r
            .left_bw
            .iter()
            .chain(&r.right_bw)
            .cloned()
            .fold(0.0, f64::max);
        if worst > 0.10 {
            reasons.push(format!(
                "estimated GRF differs from the plates by up to {:.1} % of body weight (RMS)",
                worst * 100.0
            ));
        }
    }
    let verdict = if reasons.is_empty() {
        "valid"
    } else {
        "not valid"
    }
    .to_string();
    Ok(Analysis {
        rate_hz: rate,
        time_s: times,
        body_weight_n: bw,
        events_method: method,
        events: ev,
        estimate,
        double_support: opts.double_support,
        methods,
        measured,
        moments_estimated,
        moments_measured,
        joints_estimated,
        joints_measured,
        residual_force_n,
        residual_moment_nm,
        up,
        progression: prog,
        right,
        validation: Validation {
            rmse: rm,
            checks,
            verdict,
            reasons,
        },
        model,
    })
}
