//! Retargeting and interpolation of a captured walk (Pronost & Dumont §6.2–6.3), applied
//! parametrically to the articular centres of one trial, and the comparison of the adapted
//! motion's dynamics with the original's.
//!
//! How each parameter changes the motion (the feet stay on the ground: every change is made
//! about a point on the floor or keeps the feet where they were):
//! - `scale` s: every centre is scaled by s about the floor point under the mean pelvis; time
//!   is unchanged. Mass follows the model: with `--mass` M it becomes M·s² (the estimator's
//!   law: height ∝ s at constant body-mass index), else it is estimated from the new lengths.
//! - `femur-tibia` r: each leg keeps its hip and ankle trajectories and its total length
//!   L = thigh + shank (means over the motion); the knee is placed, in the plane of hip, knee and
//!   ankle, so that thigh/shank becomes r times the leg's own (1: the original).
//! - `dof` (38 or 26): the centres are those rebuilt by the chain with that many degrees of
//!   freedom (pin knees, ankles and elbows for 26); heels turn with the rebuilt foot.
//! - `step-length` α: the leg centres' fore-aft excursions from the pelvis are scaled by α
//!   (timing unchanged, so speed × α); the knees are then re-placed to keep the bone lengths.
//! - `style` θ: the erect percentile E = pelvis height / leg length becomes θ·E by raising or
//!   lowering the pelvis, trunk, head and arms; the feet stay, the knees are re-placed to keep the
//!   bone lengths (frames where the leg cannot reach are counted).
//! - `speed` γ: the motion is played γ times faster (the same steps at a higher cadence).
//!
//! Every value goes through the same path, the identity (1; 38 for `dof`) included, and gives
//! the original back (its GRF to about 1e-10 N): nothing is re-fitted, re-filtered or detected
//! again (the adapted motion keeps the original's events, [`analyze_adapted`]). A knee is
//! re-placed by a rule that is continuous and smooth near the identity (`knee`): a nearly
//! straight leg that a change would straighten further stretches smoothly instead of being
//! clamped straight. Missing markers (NaN) give missing centres, never a panic.
//!
//! Blending several trials of the same subject over the normalised gait cycle (the paper's
//! database interpolation) is in [`blend`].

pub mod blend;

use glam::DVec3;
use serde::Serialize;
use thiserror::Error;

use crate::dynamics::analysis::{self, Analysis, AnalysisError, AnalysisOptions};
use crate::model::markerset::Centres;
use crate::model::pipeline::{self, Model, ModelError};
use crate::trial::Trial;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Param {
    Scale,
    FemurTibia,
    Dof,
    StepLength,
    Style,
    Speed,
}

impl Param {
    pub fn parse(s: &str) -> Option<Param> {
        Some(match s {
            "scale" => Param::Scale,
            "femur-tibia" => Param::FemurTibia,
            "dof" => Param::Dof,
            "step-length" => Param::StepLength,
            "style" => Param::Style,
            "speed" => Param::Speed,
            _ => return None,
        })
    }
    pub fn name(self) -> &'static str {
        match self {
            Param::Scale => "scale",
            Param::FemurTibia => "femur-tibia",
            Param::Dof => "dof",
            Param::StepLength => "step-length",
            Param::Style => "style",
            Param::Speed => "speed",
        }
    }
    /// The paper's eight values (figures 5–11); 38 and 26 for `dof`.
    pub fn default_values(self) -> Vec<f64> {
        match self {
            Param::Scale => vec![0.5, 0.7, 0.8, 1.0, 1.2, 1.3, 1.5, 2.0],
            Param::FemurTibia => vec![0.6, 0.7, 0.8, 0.9, 0.95, 1.1, 1.2, 1.3],
            Param::Dof => vec![38.0, 26.0],
            Param::StepLength => vec![0.6, 0.7, 0.8, 0.9, 0.95, 1.1, 1.2, 1.3],
            Param::Style => vec![0.8, 0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15],
            Param::Speed => vec![0.67, 0.75, 0.83, 0.92, 1.0, 1.1, 1.22, 1.33],
        }
    }
    /// The values that make sense, inclusive (a value outside is refused before anything is
    /// computed, with [`Param::check`]'s message). Not fitted to any trial: each is a few times
    /// wider than the paper's range (figures 5–11) and stops where the adapted motion stops being
    /// a body that walks: `scale` a body a fifth to five times the subject's; `femur-tibia` a
    /// thigh from a quarter to four times the shank; `step-length` fore-aft excursions a tenth to
    /// three times the measured ones; `style` an erect percentile from half to one and a half
    /// times the subject's (beyond, every frame's legs are clamped straight); `speed` a tenth to
    /// ten times the measured pace; `dof` only 38 or 26.
    pub fn range(self) -> (f64, f64) {
        match self {
            Param::Scale => (0.2, 5.0),
            Param::FemurTibia => (0.25, 4.0),
            Param::Dof => (26.0, 38.0),
            Param::StepLength => (0.1, 3.0),
            Param::Style => (0.5, 1.5),
            Param::Speed => (0.1, 10.0),
        }
    }

    /// Whether `value` is one this parameter takes ([`Param::range`]); the message names the
    /// parameter, the value (with a sensible precision) and the range.
    pub fn check(self, value: f64) -> Result<(), String> {
        let (lo, hi) = self.range();
        let shown = number(value);
        if self == Param::Dof {
            if value == 38.0 || value == 26.0 {
                return Ok(());
            }
            return Err(format!(
                "dof = {shown}: the chain has 38 or 26 degrees of freedom"
            ));
        }
        if !value.is_finite() || value < lo || value > hi {
            return Err(format!(
                "{} = {shown}: must be between {} and {} (1 leaves the motion unchanged)",
                self.name(),
                number(lo),
                number(hi)
            ));
        }
        Ok(())
    }

    /// The value that leaves the motion unchanged.
    pub fn identity(self) -> f64 {
        match self {
            Param::Dof => 38.0,
            _ => 1.0,
        }
    }
}

/// A number for a message: as written when it is short (`1.25`, `38`), else in scientific
/// notation with four significant digits (`1.000e300`, not three hundred digits).
pub fn number(v: f64) -> String {
    let plain = format!("{v}");
    if plain.len() <= 12 {
        plain
    } else {
        format!("{v:.3e}")
    }
}

#[derive(Debug, Error)]
pub enum AdaptError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    #[error("blend: {0}")]
    Blend(String),
    /// A capture whose analysis failed, named by its file.
    #[error("{file}")]
    Trial {
        file: String,
        #[source]
        source: Box<AnalysisError>,
    },
    /// A value out of the parameter's range ([`Param::check`]'s message).
    #[error("{0}")]
    Refused(String),
    #[error("{param} = {}: {why}", number(*value))]
    BadValue {
        param: &'static str,
        value: f64,
        why: String,
    },
}

/// One adapted motion: its model, the trial clock it plays on, and the leg-frames whose leg
/// could not reach (stretched, see `knee`).
pub struct Adapted {
    pub model: Model,
    pub trial: Trial,
    pub clamped_frames: usize,
}

fn set(c: &mut Centres, name: &str, t: Vec<DVec3>) {
    c.push(name, t);
}

/// A finite length above zero.
fn positive(x: f64) -> bool {
    x > 0.0 && x.is_finite()
}

/// The knee that makes a thigh of `lt` and a shank of `ls` between hip `h` and ankle `a`;
/// `bend` is the measured knee's offset from its own hip–ankle line and `slack0_m` the measured
/// leg's slack (thigh + shank − hip–ankle distance, ≥ 0). The knee keeps that offset's direction,
/// and any bend the new leg needs beyond the measured one goes `forward`; `true` when the leg
/// cannot reach (its bones are then stretched, see below).
///
/// The side is not taken from the old knee against the new hip–ankle line: a lowered or moved
/// hip can put the old knee on the wrong side of that line, and near full extension the measured
/// offset is mostly lateral noise, so the knee would bend sideways or backward and jump from
/// frame to frame. Unchanged hips and ankles with the measured lengths give back the measured
/// knee exactly.
///
/// Where the change takes slack away (s < s₀), the knee is placed for the slack
/// s₀·exp((s − s₀)/s₀) instead of s, and both bones are stretched by the same factor to reach
/// the ankle: that slack is never zero, equals s at s = s₀ with the same slope, and is smooth in
/// time. Clamping the leg straight (slack max(s, 0)) instead makes the knee's offset
/// √(2·L·s) reach zero with an infinite speed, a spike of the segments' accelerations (and of the
/// estimated GRF) for any change, however small, that straightens a leg already nearly
/// straight. Any missing input (NaN: a missing marker) gives a missing knee.
fn knee_in_plane(
    h: DVec3,
    bend: DVec3,
    a: DVec3,
    (lt, ls): (f64, f64),
    slack0_m: f64,
    forward: DVec3,
) -> (DVec3, bool) {
    let d_vec = a - h;
    let d = d_vec.length();
    if !(positive(d) && positive(lt) && positive(ls) && bend.is_finite() && slack0_m.is_finite()) {
        return (DVec3::NAN, false);
    }
    let u = d_vec / d;
    let slack = lt + ls - d;
    let s0 = slack0_m.max(0.0);
    let eff = if slack >= slack0_m {
        d
    } else if s0 > 0.0 {
        lt + ls - s0 * ((slack - s0) / s0).exp()
    } else {
        (lt + ls).min(d)
    };
    let stretch = d / eff;
    let along = (lt * lt - ls * ls + eff * eff) / (2.0 * eff);
    let r = (lt * lt - along * along).max(0.0).sqrt();
    let ahead = (forward - u * forward.dot(u)).normalize_or_zero();
    let measured = bend - u * bend.dot(u);
    let extra = (r - bend.length()).max(0.0);
    let v = (measured + ahead * extra).try_normalize().unwrap_or(ahead);
    (
        h + (u * along.clamp(-lt, lt) + v * r) * stretch,
        slack < 0.0,
    )
}

/// The spread of a captured leg's length (thigh + shank centre distances, 5th to 95th percentile
/// over the trial, [`leg_length_spread_m`]) as a share of its mean: soft tissue moves the markers,
/// and with them the centres, by centimetres over a gait cycle (Leardini et al. 2005, Gait &
/// Posture 21:212). 3.4 % is the median over the legs of the shared gait corpus' skin-marker
/// captures (rigid skeletons, trials of under 100 modelled frames, duplicate files and the two
/// corpus trials of `tests/adapt.rs`'s continuity tests left out;
/// `adapt::legs_spread_as_the_corpus_legs_do` measures it). It replaced the slack of a knee
/// flexed 20° (1.5 % of the leg) after `style`'s sweeps showed its response saturating 1 % away
/// from the identity (the carried leg then gave way to the rigid triangle within a centimetre);
/// the value is the corpus' measured spread, not fitted to those sweeps.
pub const LEG_LENGTH_SPREAD: f64 = 0.034;

/// The knee between the new hip `h` and ankle `a` for a thigh of `lt` and a shank of `ls`, from
/// the measured hip, knee and ankle `h0`, `k0`, `a0` of the same frame; `true` when the leg
/// cannot reach.
///
/// Two placements, blended: the triangle of `knee_in_plane` (the bones keep their lengths; the
/// measured knee moved by the triangle's change), and
/// the measured leg carried onto the new hip–ankle segment (rotated and scaled, the knee moved
/// along it to the new thigh/shank proportion: the knee angle kept, the bones stretched or
/// shortened with the segment). Near full extension the triangle's knee moves as the square root
/// of the change (a millimetre of slack taken from a straight leg moves its knee by centimetres,
/// with a speed that has no bound), so a 1 % change would move the GRF as much as a 20 % one;
/// the carried leg moves in proportion to the change. The triangle's weight is
/// s²/(s² + c²), s the larger of the measured and the new slack (thigh + shank − hip–ankle
/// distance) and c the spread of leg length that skin markers give ([`LEG_LENGTH_SPREAD`] of the
/// leg, the slack of a knee flexed about 30°): a bent leg, or one that the change bends, keeps its
/// bones; a straight leg that the change would straighten further stretches smoothly instead.
/// The carried share (1 − w) of a change Δ of the hip–ankle distance changes the leg's length by
/// at most Δ·c²/(Δ² + c²) ≤ c/2: the adapted leg stays within half the spread a captured leg's
/// length shows. Both placements give back the measured knee when nothing changed. Missing
/// inputs (NaN) give a missing knee.
fn knee(
    [h0, k0, a0]: [DVec3; 3],
    h: DVec3,
    a: DVec3,
    (lt, ls): (f64, f64),
    forward: DVec3,
) -> (DVec3, bool) {
    let (lt0, ls0, d0) = ((k0 - h0).length(), (a0 - k0).length(), (a0 - h0).length());
    let d = (a - h).length();
    if ![d0, d, lt0, ls0, lt, ls].into_iter().all(positive) || !k0.is_finite() {
        return (DVec3::NAN, false);
    }
    let u0 = (a0 - h0) / d0;
    let u = (a - h) / d;
    let along0 = (k0 - h0).dot(u0);
    let bend = (k0 - h0) - u0 * along0;
    // The measured slack with the new lengths (their sum is the measured one's for every
    // parameter that re-places knees).
    let slack0 = lt + ls - d0;
    // The triangle's knee moves by the rule's change from the measured leg to the new one; the
    // rule is given the measured bend less any backward part (a hyperextended knee, mostly
    // noise near full extension): bending such a knee further would swing it from behind the
    // hip–ankle line to in front of it within a millimetre of change.
    let ahead0 = (forward - u0 * forward.dot(u0)).normalize_or_zero();
    let bend_ahead = bend - ahead0 * bend.dot(ahead0).min(0.0);
    let (moved, straight) = knee_in_plane(h, bend_ahead, a, (lt, ls), slack0, forward);
    let (rule0, _) = knee_in_plane(h0, bend_ahead, a0, (lt0, ls0), lt0 + ls0 - d0, forward);
    let triangle = k0 + (moved - rule0);
    let along = along0 + d0 * (lt / (lt + ls) - lt0 / (lt0 + ls0));
    let carried = h + glam::DQuat::from_rotation_arc(u0, u) * (u0 * along + bend) * (d / d0);
    let c = LEG_LENGTH_SPREAD * (lt + ls);
    let s = slack0.max(lt + ls - d).max(0.0);
    let w = s * s / (s * s + c * c);
    (carried + (triangle - carried) * w, straight)
}

/// How much a captured leg's length (thigh + shank, hip–knee plus knee–ankle centre distance)
/// varies over the trial: the spread between its 5th and 95th percentiles over the frames that
/// have all three centres, m (0 with fewer than two such frames). Soft tissue moves the markers,
/// and with them the centres, by centimetres over a gait cycle (Leardini et al. 2005): 14–51 mm
/// on the corpus' walks, 0 on a rigid synthetic skeleton.
pub fn leg_length_spread_m(h: &[DVec3], k: &[DVec3], a: &[DVec3]) -> f64 {
    let mut lengths: Vec<f64> = h
        .iter()
        .zip(k)
        .zip(a)
        .map(|((h, k), a)| (*k - *h).length() + (*a - *k).length())
        .filter(|l| l.is_finite())
        .collect();
    if lengths.len() < 2 {
        return 0.0;
    }
    lengths.sort_by(f64::total_cmp);
    let at = |q: f64| lengths[((lengths.len() - 1) as f64 * q).round() as usize];
    at(0.95) - at(0.05)
}

/// Re-places the knee of each leg, keeping hip and ankle, in the plane of the current hip, knee
/// and ankle, so that each frame's thigh and shank are `factors` (thigh, shank) times the lengths
/// they have at that frame in `reference` (the measured centres before the change; 1, 1 with
/// unchanged hips and ankles gives back the measured knee). Returns the leg-frames where the
/// leg cannot reach (see `knee`).
fn place_knees(
    reference: &Centres,
    c: &mut Centres,
    factors: [(f64, f64); 2],
    forward: DVec3,
) -> usize {
    let mut clamped = 0;
    for (k, s) in ["r", "l"].iter().enumerate() {
        let names = [
            format!("{s}_hip"),
            format!("{s}_knee"),
            format!("{s}_ankle"),
        ];
        let (Some(h0), Some(k0), Some(a0)) = (
            reference.trajectory(&names[0]),
            reference.trajectory(&names[1]),
            reference.trajectory(&names[2]),
        ) else {
            continue;
        };
        let (Some(h), Some(a)) = (c.trajectory(&names[0]), c.trajectory(&names[2])) else {
            continue;
        };
        let (ft, fs) = factors[k];
        let current = c.trajectory(&names[1]).map(<[DVec3]>::to_vec);
        let new: Vec<DVec3> = (0..c.frames)
            .map(|f| {
                // A knee whose hip, ankle or reference triangle is not seen cannot be placed:
                // it keeps where it is (else the identity blanked the knees the original has).
                let seen = [h[f], a[f], h0[f], k0[f], a0[f]]
                    .iter()
                    .all(|p| p.is_finite());
                if !seen {
                    return current.as_ref().map_or(DVec3::NAN, |k| k[f]);
                }
                let lengths = ((k0[f] - h0[f]).length() * ft, (a0[f] - k0[f]).length() * fs);
                let (knee, straight) = knee([h0[f], k0[f], a0[f]], h[f], a[f], lengths, forward);
                clamped += usize::from(straight);
                knee
            })
            .collect();
        set(c, &names[1], new);
    }
    clamped
}

fn mean_length(c: &Centres, a: &str, b: &str) -> f64 {
    crate::model::body::mean_distance(
        c.trajectory(a).unwrap_or(&[]),
        c.trajectory(b).unwrap_or(&[]),
    )
    .unwrap_or(f64::NAN)
}

fn leg_lengths(c: &Centres) -> [(f64, f64); 2] {
    [
        (
            mean_length(c, "r_hip", "r_knee"),
            mean_length(c, "r_knee", "r_ankle"),
        ),
        (
            mean_length(c, "l_hip", "l_knee"),
            mean_length(c, "l_knee", "l_ankle"),
        ),
    ]
}

/// The femur/tibia length ratio of the model (both legs' means).
pub fn femur_tibia_ratio(model: &Model) -> f64 {
    let l = leg_lengths(&model.centres);
    (l[0].0 + l[1].0) / (l[0].1 + l[1].1)
}

const LEG: [&str; 8] = [
    "r_knee", "l_knee", "r_ankle", "l_ankle", "r_heel", "l_heel", "r_toe", "l_toe",
];

/// `dof`: the centres rebuilt on the chain `mech` (its reconstruction of the measured
/// posture), each heel turned with its rebuilt foot about the ankle.
fn rebuild_on_chain(c: &mut Centres, mech: &crate::model::chain::Mechanics) {
    let posture = crate::model::chain::reconstruct(mech, c);
    for s in ["r", "l"] {
        // Heels turn with the rebuilt foot about the ankle.
        let (Some(a), Some(toe), Some(heel), Some(toe2)) = (
            c.trajectory(&format!("{s}_ankle")),
            c.trajectory(&format!("{s}_toe")),
            c.trajectory(&format!("{s}_heel")),
            posture.rebuilt(&format!("{s}_toe")),
        ) else {
            continue;
        };
        let a2 = posture.rebuilt(&format!("{s}_ankle")).unwrap_or(a);
        let heel2: Vec<DVec3> = (0..c.frames)
            .map(|f| {
                let q = glam::DQuat::from_rotation_arc(
                    (toe[f] - a[f]).normalize_or_zero(),
                    (toe2[f] - a2[f]).normalize_or_zero(),
                );
                a2[f] + q * (heel[f] - a[f])
            })
            .collect();
        set(c, &format!("{s}_heel"), heel2);
    }
    for (name, traj) in posture.names.iter().zip(&posture.rebuilt) {
        if traj.iter().any(|p| p.is_finite()) {
            set(c, name, traj.clone());
        }
    }
}

/// `style`: every centre above the legs raised (or lowered) by (value − 1) times the pelvis's
/// height above the floor at that frame, so that 1 is the identity.
fn raise_upper_body(c: &mut Centres, value: f64, up: DVec3, floor: f64) {
    let mid = c.trajectory("mid_hip").unwrap_or(&[]).to_vec();
    let lower: Vec<&str> = LEG.to_vec();
    for k in 0..c.names.len() {
        if lower.contains(&c.names[k].as_str()) {
            continue;
        }
        for (p, m) in c.track_mut(k).iter_mut().zip(&mid) {
            // Where the hips are not seen there is no height to raise by: the centre stays
            // (0 × NaN blanked it at the identity). The height was divided and multiplied by
            // the leg's length, which a one-sided set does not have: every centre was blanked.
            if m.is_finite() {
                *p += up * ((m.dot(up) - floor) * (value - 1.0));
            }
        }
    }
}

/// Adapts a measured model; `up` and `prog` are the lab vertical and the progression direction.
pub fn adapt(
    original: &Model,
    trial: &Trial,
    param: Param,
    value: f64,
    opts: &AnalysisOptions,
    up: DVec3,
    prog: DVec3,
) -> Result<Adapted, AdaptError> {
    let bad = |why: &str| AdaptError::BadValue {
        param: param.name(),
        value,
        why: why.to_string(),
    };
    if let Err(why) = param.check(value) {
        return Err(AdaptError::Refused(why));
    }
    let mut c = original.centres.clone();
    let mut t = trial.clone();
    if t.ground_reactions_file.is_some() {
        // A force file's reactions stay with the original motion, as when the reader gave them
        // apart (a C3D's own plates are carried, as they always were): the sweeps keep their
        // numbers.
        t = t.without_plates();
    }
    let mut mopts = opts.model.clone();
    let mut clamped = 0;
    let floor = crate::dynamics::floor_height(original, up);
    match param {
        Param::Scale => {
            let mid = c.trajectory("mid_hip").unwrap_or(&[]);
            let finite: Vec<DVec3> = mid.iter().copied().filter(|p| p.is_finite()).collect();
            let mean = finite.iter().sum::<DVec3>() / finite.len().max(1) as f64;
            let o = mean - up * (mean.dot(up) - floor);
            for p in &mut c.positions_m {
                *p = o + (*p - o) * value;
            }
            if let Some(m) = mopts.subject.mass_kg {
                mopts.subject.mass_kg = Some(m * value * value);
            }
            if let Some(h) = mopts.subject.height_m {
                mopts.subject.height_m = Some(h * value);
            }
        }
        Param::FemurTibia => {
            // The value multiplies each leg's thigh/shank ratio at its constant length, and each
            // frame keeps its own length variation (so 1 gives back the original knees).
            let l = leg_lengths(&c);
            let factors = l.map(|(a, b)| {
                let r = a / b * value;
                let total = a + b;
                (total * r / (1.0 + r) / a, total / (1.0 + r) / b)
            });
            clamped = place_knees(&original.centres, &mut c, factors, prog);
        }
        Param::Dof => {
            let dof = value.round() as usize;
            let mech =
                crate::model::chain::Mechanics::preset(dof).ok_or_else(|| bad("38 or 26"))?;
            rebuild_on_chain(&mut c, &mech);
            mopts.dof = dof;
        }
        Param::StepLength => {
            let mid = c.trajectory("mid_hip").unwrap_or(&[]).to_vec();
            for name in LEG {
                let Some(i) = c.index(name) else { continue };
                for (p, m) in c.track_mut(i).iter_mut().zip(&mid) {
                    // Where the hips are not seen there is nothing to stretch the step from:
                    // the leg keeps its place (0 × NaN is NaN: the identity blanked it).
                    if m.is_finite() {
                        *p += prog * ((*p - *m).dot(prog) * (value - 1.0));
                    }
                }
            }
            clamped = place_knees(&original.centres, &mut c, [(1.0, 1.0); 2], prog);
        }
        Param::Style => {
            raise_upper_body(&mut c, value, up, floor);
            clamped = place_knees(&original.centres, &mut c, [(1.0, 1.0); 2], prog);
        }
        Param::Speed => {
            t.point_rate_hz = trial.point_rate_hz * value;
            t.first_frame_time_s = trial.first_frame_time_s / value;
        }
    }
    // The adapted centres are used as they are (no low-pass): their jumps are the motion's.
    // `speed` changes only the clock: every centre keeps its positions frame by frame, so the
    // original's jumps (measured before its low-pass) are the adapted motion's too, and the
    // identity is judged as the original is.
    let (jumps, centre_jump) = if param == Param::Speed {
        (
            original.length_jumps.clone(),
            original.centre_jump_m.clone(),
        )
    } else {
        (pipeline::length_jumps(&c), pipeline::centre_jumps(&c))
    };
    let mut model = pipeline::finish(
        &t,
        original.set.clone(),
        c,
        None,
        original.calibrated.clone(),
        &mopts,
    )?;
    model.length_jumps = jumps;
    model.centre_jump_m = centre_jump;
    // The adapted motion is made of the original's frames: a centre is observed where the
    // original's is (no adaptation adds a landmark), so the checks look at the same frames.
    model.gaps = original.gaps.clone();
    Ok(Adapted {
        model,
        trial: t,
        clamped_frames: clamped,
    })
}

/// The order in which [`adapt_all`] applies the parameters given together: the chain's
/// structure first, then the legs, the gait, the size, the clock.
pub const CHAIN_ORDER: [Param; 6] = [
    Param::Dof,
    Param::FemurTibia,
    Param::StepLength,
    Param::Style,
    Param::Scale,
    Param::Speed,
];

/// Several parameters at once: each `(param, value)` of `steps` is applied, in the order given,
/// to the previous step's motion (the first to `original` on `trial`). The mass is carried from
/// step to step (so `scale` gives the current mass × s²), as are the chain's dof and a given
/// height; the clamped frames add up. No step gives the original model on the original clock.
pub fn adapt_all(
    original: &Model,
    trial: &Trial,
    steps: &[(Param, f64)],
    opts: &AnalysisOptions,
    up: DVec3,
    prog: DVec3,
) -> Result<Adapted, AdaptError> {
    let mut current = Adapted {
        model: original.clone(),
        trial: trial.clone(),
        clamped_frames: 0,
    };
    let mut aopts = opts.clone();
    for &(param, value) in steps {
        aopts.model.subject.mass_kg = Some(current.model.body.mass_kg);
        if opts.model.subject.height_m.is_some() {
            aopts.model.subject.height_m = Some(current.model.body.height_m);
        }
        let next = adapt(
            &current.model,
            &current.trial,
            param,
            value,
            &aopts,
            up,
            prog,
        )?;
        if param == Param::Dof {
            aopts.model.dof = value.round() as usize;
        }
        current = Adapted {
            clamped_frames: current.clamped_frames + next.clamped_frames,
            ..next
        };
    }
    Ok(current)
}

/// The analysis of an adapted motion ([`analysis::analyze_model`], no plates) with the original
/// analysis's events, carried onto the adapted clock (a frame keeps its events: `speed` γ
/// divides their times by γ). No parameter changes when a foot lands or leaves: the original's
/// timing is the adapted motion's by construction, whereas detecting the events again on each
/// adapted motion makes a small change move an event across a frame (a foot's contact, the
/// double-support split) and jump the estimated GRF. An original without events (standing)
/// leaves the adapted motion's to the detectors. Returns the analysis and the clamped frames.
pub fn analyze_adapted(
    original: &Analysis,
    adapted: Adapted,
    opts: &AnalysisOptions,
) -> Result<(Analysis, usize), AdaptError> {
    let Adapted {
        model,
        mut trial,
        clamped_frames,
    } = adapted;
    let mut aopts = opts.clone();
    // The original's walking bounds (widened by its plates): an adaptation meets the same ones.
    aopts.original_walking_bounds = original.validation.walking_bounds.clone();
    // Standing has no events (both feet down throughout): detected again.
    let carried = original.events.count() > 0;
    if carried {
        let t0 = original.time_s.first().copied().unwrap_or(0.0);
        let (rate0, rate) = (original.rate_hz, trial.point_rate_hz);
        let first = trial.first_frame_time_s;
        let mut events = Vec::new();
        for (side, foot) in [
            (crate::trial::Side::Left, &original.events.left),
            (crate::trial::Side::Right, &original.events.right),
        ] {
            for (label, times) in [
                ("Foot Strike", &foot.heel_strike),
                ("Foot Off", &foot.toe_off),
            ] {
                for &t in times {
                    let frame = (t - t0) * rate0;
                    events.push(crate::trial::Event {
                        label: label.to_string(),
                        context: side,
                        time_s: first + frame / rate,
                        frame: frame.round() as i64,
                    });
                }
            }
        }
        trial.events = events;
        aopts.events = Some("file".to_string());
    }
    let mut r = analysis::analyze_model(&trial, model, &aopts)?;
    if carried {
        r.events_method = format!("the original's ({})", original.events_method);
    }
    Ok((r, clamped_frames))
}

/// One value of a sweep.
#[derive(Clone, Debug, Serialize)]
pub struct SweepValue {
    pub value: f64,
    pub verdict: crate::dynamics::verdict::Verdict,
    /// RMS difference of the adapted estimated GRF from the original's over the normalised
    /// time, per component [vertical, fore-aft, lateral], both feet, N.
    pub rmse_n: [f64; 3],
    pub peak_vertical_grf_n: f64,
    pub mass_kg: f64,
    pub clamped_frames: usize,
    /// The least-squares factor k with F_adapted ≈ k·F_original (vertical), figure 5b.
    pub grf_scale: f64,
    /// Mean summed distance between the limbs' centres of gravity and the original's, m.
    pub limb_cog_distance_m: f64,
    /// Every physics check of the adapted motion (the laws every motion obeys): id, status,
    /// value, in the verdict's order, so that the limits of an adaptation show in more than
    /// the GRF's RMS.
    pub physics: Vec<CheckValue>,
    #[serde(skip)]
    pub vertical_left_n: Vec<f64>,
    #[serde(skip)]
    pub vertical_right_n: Vec<f64>,
}

/// One check's outcome as a sweep reports it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckValue {
    pub id: crate::dynamics::verdict::CheckId,
    pub status: crate::dynamics::verdict::Status,
    /// The measured value that decides, in the check's own unit (see its bound).
    pub value: Option<f64>,
}

/// The physics checks of an analysis (family [`crate::dynamics::verdict::Family::Physics`]),
/// in the verdict's order.
pub fn physics_checks(a: &Analysis) -> Vec<CheckValue> {
    a.validation
        .checks
        .iter()
        .filter(|c| c.family() == crate::dynamics::verdict::Family::Physics)
        .map(|c| CheckValue {
            id: c.id,
            status: c.status,
            value: c.value,
        })
        .collect()
}

/// Resamples `v` (n samples over the normalised time 0..1) at `m` points.
fn resample(v: &[f64], m: usize) -> Vec<f64> {
    let n = v.len();
    (0..m)
        .map(|i| {
            let x = i as f64 / (m - 1).max(1) as f64 * (n - 1) as f64;
            let k = (x.floor() as usize).min(n.saturating_sub(2));
            let w = x - k as f64;
            v[k] * (1.0 - w) + v[(k + 1).min(n - 1)] * w
        })
        .collect()
}

/// Summary of one adapted analysis against the original.
pub fn compare(original: &Analysis, adapted: &Analysis, value: f64, clamped: usize) -> SweepValue {
    let up = original.up;
    let prog = original.progression;
    let n = original.time_s.len();
    let comp = |a: &Analysis, k: usize, left: bool| -> Vec<f64> {
        let f = if left {
            &a.estimate.left_n
        } else {
            &a.estimate.right_n
        };
        let z = |i: usize| a.right.get(i).copied().unwrap_or(DVec3::NAN);
        let v: Vec<f64> = (0..f.len())
            .map(|i| match k {
                0 => f[i].dot(up),
                1 => f[i].dot(prog),
                _ => f[i].dot(z(i)),
            })
            .collect();
        resample(&v, n)
    };
    let mut rmse = [0.0; 3];
    let (mut num, mut den) = (0.0, 0.0);
    for (k, r) in rmse.iter_mut().enumerate() {
        let (mut s, mut m) = (0.0, 0);
        for left in [true, false] {
            let (a, b) = (comp(original, k, left), comp(adapted, k, left));
            for (x, y) in a.iter().zip(&b) {
                let d = x - y;
                if d.is_finite() {
                    s += d * d;
                    m += 1;
                    if k == 0 {
                        num += x * y;
                        den += x * x;
                    }
                }
            }
        }
        *r = if m > 0 {
            (s / m as f64).sqrt()
        } else {
            f64::NAN
        };
    }
    let vl = comp(adapted, 0, true);
    let vr = comp(adapted, 0, false);
    let peak = vl
        .iter()
        .chain(&vr)
        .cloned()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let d = if original.model.body.segments.len() == adapted.model.body.segments.len() {
        let cog = crate::model::chain::limb_cog_distance(
            &original.model.body,
            &original.model.posture(),
            &adapted.model.posture(),
        );
        let cog = resample(&cog, n);
        cog.iter().sum::<f64>() / n.max(1) as f64
    } else {
        f64::NAN
    };
    SweepValue {
        value,
        verdict: adapted.validation.verdict,
        rmse_n: rmse,
        peak_vertical_grf_n: peak,
        mass_kg: adapted.model.body.mass_kg,
        clamped_frames: clamped,
        grf_scale: if den > 0.0 { num / den } else { f64::NAN },
        limb_cog_distance_m: d,
        physics: physics_checks(adapted),
        vertical_left_n: vl,
        vertical_right_n: vr,
    }
}

/// A least-squares line y = a·x + b and its R².
pub fn line_fit(x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let syy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    let a = sxy / sxx;
    let b = my - a * mx;
    let r2 = if syy > 0.0 {
        (sxy * sxy) / (sxx * syy)
    } else {
        1.0
    };
    (a, b, r2)
}

/// Runs a whole sweep: the original analysed once, then every value adapted and analysed.
pub fn sweep(
    trial: &Trial,
    param: Param,
    values: &[f64],
    opts: &AnalysisOptions,
    mut progress: impl FnMut(usize),
) -> Result<(Analysis, Vec<SweepValue>), AdaptError> {
    // The original is analysed as `analyze` does (with its plates, which may weigh the subject),
    // so that the sweep's value 1 gives the same numbers.
    let measured = analysis::analyze(trial, opts)?;
    let mut out = Vec::with_capacity(values.len());
    let mut aopts = opts.clone();
    // Every adapted motion keeps the original's mass (scaled for `scale`) and its events.
    aopts.model.subject.mass_kg = Some(measured.model.body.mass_kg);
    let adapted = |v: f64| {
        let a = adapt(
            &measured.model,
            trial,
            param,
            v,
            &aopts,
            measured.up,
            measured.progression,
        )?;
        analyze_adapted(&measured, a, &aopts)
    };
    // The structures are compared with each other, as in the paper's figure 8: the reference is
    // the 38-dof reconstruction, not the measured centres. Every structure, the reference's
    // included, is built from the measured centres (a rebuild of the rebuild sees the neck on
    // fewer frames: the 38 row was not the reference).
    let reference = match param {
        Param::Dof => Some(adapted(38.0)?.0),
        _ => None,
    };
    let original = reference.as_ref().unwrap_or(&measured);
    for (k, &v) in values.iter().enumerate() {
        let (r, clamped) = adapted(v)?;
        out.push(compare(original, &r, v, clamped));
        progress(k + 1);
    }
    Ok((reference.unwrap_or(measured), out))
}

/// `compare ORIGINAL ADAPTED`: both captures analysed, the adapted one's GRF against the original's
/// over the normalised time (figures 6b–11b), the GRF scale factor, the limb-COG distance and
/// the body-mass change equivalent to the largest vertical difference (§6.2.3).
pub fn compare_captures(
    original: &Trial,
    adapted: &Trial,
    opts: &AnalysisOptions,
) -> Result<Comparison, AdaptError> {
    let a = analysis::analyze(original, opts)?;
    let b = analysis::analyze(adapted, opts)?;
    let c = crate::adapt::compare(&a, &b, f64::NAN, 0);
    // The body-mass change equivalent to the largest vertical GRF difference (§6.2.3).
    let max_diff = c
        .vertical_left_n
        .iter()
        .chain(&c.vertical_right_n)
        .zip(
            a.estimate
                .left_n
                .iter()
                .chain(&a.estimate.right_n)
                .map(|f| f.dot(a.up)),
        )
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    Ok(Comparison {
        original: Compared {
            file: original.path.clone(),
            mass_kg: a.model.body.mass_kg,
            verdict: a.validation.verdict,
            reasons: None,
        },
        adapted: Compared {
            file: adapted.path.clone(),
            mass_kg: b.model.body.mass_kg,
            verdict: b.validation.verdict,
            reasons: Some(b.validation.reasons),
        },
        rmse_n: c.rmse_n,
        components: ["vertical", "fore_aft", "lateral"],
        grf_scale: c.grf_scale,
        peak_vertical_grf_n: PeakVertical {
            original: a.peak_vertical_grf_n(),
            adapted: c.peak_vertical_grf_n,
        },
        limb_cog_distance_m: c.limb_cog_distance_m,
        largest_vertical_difference_n: max_diff,
        equivalent_mass_change_kg: max_diff / crate::dynamics::GRAVITY_M_S2,
    })
}

/// The `compare` document ([`compare_captures`]).
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub original: Compared,
    pub adapted: Compared,
    /// RMS difference of the adapted GRF from the original's, per component
    /// ([`Comparison::components`]), N.
    pub rmse_n: [f64; 3],
    pub components: [&'static str; 3],
    pub grf_scale: f64,
    pub peak_vertical_grf_n: PeakVertical,
    pub limb_cog_distance_m: f64,
    pub largest_vertical_difference_n: f64,
    /// The body mass whose weight is the largest vertical difference, kg.
    pub equivalent_mass_change_kg: f64,
}

/// One side of a [`Comparison`]: its file, mass and verdict (the adapted one's reasons too).
#[derive(Clone, Debug, Serialize)]
pub struct Compared {
    pub file: Option<std::path::PathBuf>,
    pub mass_kg: f64,
    pub verdict: crate::dynamics::verdict::Verdict,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reasons: Option<Vec<String>>,
}

#[derive(Clone, Copy, Debug, Serialize)]
pub struct PeakVertical {
    pub original: f64,
    pub adapted: f64,
}
