//! Newton–Euler inverse dynamics (Pronost & Dumont §5.3, eq. 4–7): ground reactions from
//! kinematics alone, forces and moments at the leg joints, and the bottom-up solution from
//! measured ground reactions with its whole-body residual.
//!
//! How it works:
//! - Segment kinematics: each segment runs between two articular centres; its COM is on that
//!   line (de Leva fraction), its axis `u` turns with ω = u × u̇ (the minimal rotation: the spin
//!   about the long axis is not observable from two centres, and the limbs' longitudinal inertia
//!   is small). Its angular momentum about the COM is H = I·ω with I = I_t (1 − u uᵀ) + I_l u uᵀ;
//!   linear accelerations and dH/dt are central differences of the (already low-passed) centres.
//! - Whole body (eq. 4/5): F = Σ m (a − g) is the total ground reaction; the total moment about
//!   the lab origin M = Σ [c × m (a − g) + dH/dt] fixes the COP (on the floor) and the free
//!   moment in single support.
//! - Double support: eq. 5–6 with point contacts O1, O2 cannot balance the moment about the line
//!   O1O2 and leave the force along O1O2 free. Writing F1 = F/2 + D, F2 = F/2 − D with
//!   d = O1 − O2, the moment equation is d × D = B, solvable only for B ⟂ d: the component of B
//!   along d is the unbalanced moment (reported), and D = B × d / |d|² + λ d with λ free.
//!   `paper` takes λ = 0 (the minimum-norm solution of the equations as stated);
//!   `smooth` shares every component by a smooth transition (cubic smoothstep from the trailing
//!   foot to the leading one, Ren et al. 2008); `hybrid` keeps what the moment equation
//!   determines (the vertical and cross-line parts, with O moving from heel to toe over each
//!   stance) and takes λ so that the along-line force follows the smooth transition; `blend`
//!   moves `smooth`'s vertical loads towards `paper`'s, by 2φ(1 − φ) of the way at the double
//!   support's phase φ; `pivot` (the default) keeps `blend`'s vertical loads and sets each foot's
//!   fore-aft force by the virtual pivot point: each foot's force points from its COP to a point
//!   above the body's centre of mass (Maus et al. 2010; used to predict ground reactions from
//!   kinematics by Wagner, Schmitz & Boström 2024), the whole body's fore-aft force less the two
//!   shared by their vertical loads.
//!   Whatever the split, both assumed COPs are then moved by one horizontal offset so that the
//!   feet's loads make the body's moment, as single support's COP does (`cops_making_moment`):
//!   the COPs, and the joint moments from them, run on without a step where double support
//!   begins and ends.
//! - Joints (eq. 7), from the foot up: the force and moment that the proximal segment exerts on
//!   the distal one, in the lab frame; sagittal moments are projected on the pelvis's right axis
//!   with signs hip extension +, knee extension +, ankle plantar-flexion +.

pub mod analysis;
pub mod bouts;
pub mod contacts;
pub mod gait;
pub mod joints;
pub mod verdict;

use glam::DVec3;
use serde::Serialize;

use crate::events::Events;
use crate::model::pipeline::Model;
use crate::trial::Side;

pub const GRAVITY_M_S2: f64 = 9.81;

/// Trim at each end of a trial, s: the low-pass filter's and the derivatives' edges, where the
/// checks and the window's GRF statistics do not look.
pub const TRIM_S: f64 = 0.2;

/// How double support is shared between the feet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DoubleSupport {
    Paper,
    Smooth,
    Hybrid,
    /// The vertical loads moved from `smooth`'s towards `paper`'s, halfway at the middle of
    /// the double support; the horizontal forces `smooth`'s (see [`share_double_support`]).
    /// The default from 2026-12-25 until `pivot`: `docs/VALIDATION.md` says what it gains.
    Blend,
    /// `blend`'s vertical and sideways forces; each foot's fore-aft force along the line from
    /// its COP to the virtual pivot ([`VIRTUAL_PIVOT_ABOVE_COM`]; see [`pivot_fore_aft`]). The
    /// default since 2026-12-25: `docs/VALIDATION.md` says what it gains, on which trials.
    Pivot,
}

/// The virtual pivot's height above the body's centre of mass, as a fraction of the centre's
/// height above the floor: in double support each foot's force is taken to point at it in the
/// sagittal plane. Walking's ground reactions meet above the centre of mass (Maus et al. 2010,
/// *Nat Commun*; Gruben & Boehm 2012); the height was chosen on the plates, leave-one-lab-out
/// (`accuracy::the_virtual_pivot_chosen_leave_one_lab_out`).
pub const VIRTUAL_PIVOT_ABOVE_COM: f64 = 0.5;

impl DoubleSupport {
    /// Every method, the default first.
    pub const ALL: [DoubleSupport; 5] = [
        DoubleSupport::Pivot,
        DoubleSupport::Blend,
        DoubleSupport::Smooth,
        DoubleSupport::Hybrid,
        DoubleSupport::Paper,
    ];
    /// The method's name, as `--double-support` and the JSON spell it.
    pub fn name(self) -> &'static str {
        match self {
            DoubleSupport::Paper => "paper",
            DoubleSupport::Smooth => "smooth",
            DoubleSupport::Hybrid => "hybrid",
            DoubleSupport::Blend => "blend",
            DoubleSupport::Pivot => "pivot",
        }
    }
    /// The method [`DoubleSupport::name`] spells `s`.
    pub fn parse(s: &str) -> Option<DoubleSupport> {
        DoubleSupport::ALL.into_iter().find(|m| m.name() == s)
    }
}

/// Per-frame kinematics of one segment. Its centre of mass is read from the model's centres
/// when asked (`com_m`), not stored: an hour's copy would be 120 MB.
#[derive(Clone, Debug, Default)]
pub struct SegmentMotion<'a> {
    pub name: String,
    pub mass_kg: f64,
    proximal_m: &'a [DVec3],
    distal_m: &'a [DVec3],
    com_from_proximal: f64,
    pub accel_m_s2: Vec<DVec3>,
    /// dH/dt about the COM, N·m.
    pub dh_nm: Vec<DVec3>,
}

impl SegmentMotion<'_> {
    /// The centre of mass at frame `i`, m.
    pub fn com_m(&self, i: usize) -> DVec3 {
        let (p, d) = (self.proximal_m[i], self.distal_m[i]);
        p + (d - p) * self.com_from_proximal
    }
    /// Frames with a centre of mass (0 when the segment's centres are missing).
    pub fn frames(&self) -> usize {
        self.proximal_m.len().min(self.distal_m.len())
    }
}

fn diff(x: &[DVec3], rate: f64) -> Vec<DVec3> {
    let n = x.len();
    (0..n)
        .map(|i| {
            if n < 3 {
                return DVec3::NAN;
            }
            if i == 0 {
                (x[1] - x[0]) * rate
            } else if i == n - 1 {
                (x[n - 1] - x[n - 2]) * rate
            } else {
                (x[i + 1] - x[i - 1]) * (rate / 2.0)
            }
        })
        .collect()
}

/// Segment kinematics for every segment of the model.
pub fn segment_motions(model: &Model, rate_hz: f64) -> Vec<SegmentMotion<'_>> {
    use rayon::prelude::*;
    let c = &model.centres;
    // Each segment on its own, in parallel (the order of the result is the body's).
    model
        .body
        .segments
        .par_iter()
        .map(|s| {
            let p = c.trajectory(&s.proximal).unwrap_or(&[]);
            let d = c.trajectory(&s.distal).unwrap_or(&[]);
            let com: Vec<DVec3> = p
                .iter()
                .zip(d)
                .map(|(p, d)| *p + (*d - *p) * s.com_from_proximal)
                .collect();
            let vel = diff(&com, rate_hz);
            let accel = diff(&vel, rate_hz);
            let u: Vec<DVec3> = p
                .iter()
                .zip(d)
                .map(|(p, d)| (*d - *p).normalize_or(DVec3::NAN))
                .collect();
            let du = diff(&u, rate_hz);
            let it = 0.5 * (s.inertia_kg_m2[0] + s.inertia_kg_m2[2]);
            let il = s.inertia_kg_m2[1];
            let h: Vec<DVec3> = u
                .iter()
                .zip(&du)
                .map(|(u, du)| {
                    let w = u.cross(*du);
                    w * it + *u * (u.dot(w) * (il - it))
                })
                .collect();
            SegmentMotion {
                name: s.name.clone(),
                mass_kg: s.mass_kg,
                proximal_m: p,
                distal_m: d,
                com_from_proximal: s.com_from_proximal,
                accel_m_s2: accel,
                dh_nm: diff(&h, rate_hz),
            }
        })
        .collect()
}

/// Total ground reaction and its moment about the lab origin, from the body's motion.
pub fn whole_body(motions: &[SegmentMotion], up: DVec3, frames: usize) -> (Vec<DVec3>, Vec<DVec3>) {
    use rayon::prelude::*;
    let g = -up * GRAVITY_M_S2;
    // Frames in parallel; within a frame the segments in order (the same sums to the bit).
    (0..frames)
        .into_par_iter()
        .map(|i| {
            let (mut f, mut m) = (DVec3::ZERO, DVec3::ZERO);
            for s in motions {
                let fi = (s.accel_m_s2[i] - g) * s.mass_kg;
                f += fi;
                m += s.com_m(i).cross(fi) + s.dh_nm[i];
            }
            (f, m)
        })
        .unzip()
}

/// The whole body's centre of mass per frame, m (NaN where a segment's is unknown).
pub fn whole_body_com(motions: &[SegmentMotion], frames: usize) -> Vec<DVec3> {
    let mass: f64 = motions.iter().map(|s| s.mass_kg).sum();
    (0..frames)
        .map(|i| {
            motions
                .iter()
                .map(|s| s.com_m(i) * s.mass_kg)
                .sum::<DVec3>()
                / mass
        })
        .collect()
}

/// Which feet are on the ground at each frame, and each foot's stance fraction (0 at heel
/// strike, 1 at toe off).
#[derive(Clone, Debug, Default)]
pub struct Contacts {
    pub left: Vec<Option<f64>>,
    pub right: Vec<Option<f64>>,
}

/// Contact intervals from events. Before a foot's first event and after its last, the state
/// is inferred from the event that bounds it (a toe off first means the foot was down).
pub fn contacts(events: &Events, times: &[f64]) -> Contacts {
    let foot = |f: &crate::events::FootEvents| -> Vec<Option<f64>> {
        let mut all: Vec<(f64, bool)> = f
            .heel_strike
            .iter()
            .map(|&t| (t, true))
            .chain(f.toe_off.iter().map(|&t| (t, false)))
            .collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        // One sweep: `k` is the number of events at or before the current time.
        let mut k = 0;
        times
            .iter()
            .map(|&t| {
                while k < all.len() && all[k].0 <= t {
                    k += 1;
                }
                let prev = k.checked_sub(1).map(|i| all[i]);
                let next = all.get(k).copied();
                let down = match (prev, next) {
                    (Some(p), _) => p.1,
                    (None, Some(n)) => !n.1,
                    (None, None) => false,
                };
                if !down {
                    return None;
                }
                // Stance fraction, extrapolating a typical 0.65 s stance where a bound is missing.
                let start = prev.map_or(next.map_or(t, |n| n.0 - 0.65), |p| p.0);
                let end = next.map_or(start + 0.65, |n| n.0);
                Some(((t - start) / (end - start).max(1e-6)).clamp(0.0, 1.0))
            })
            .collect()
    };
    Contacts {
        left: foot(&events.left),
        right: foot(&events.right),
    }
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Estimated ground reactions per foot.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Estimate {
    pub left_n: Vec<DVec3>,
    pub right_n: Vec<DVec3>,
    pub left_cop_m: Vec<DVec3>,
    pub right_cop_m: Vec<DVec3>,
    /// Double support: the moment about the line between the supports that point contacts at
    /// the assumed COPs cannot balance (eq. 6 as stated, before the COPs are moved to balance
    /// it: `cops_making_moment`), N·m; 0 elsewhere.
    pub unbalanced_moment_nm: Vec<f64>,
    pub double_support: Vec<bool>,
}

/// The point of the floor (height `floor_m` along `up`) through which the force `f` and moment
/// `m` (about the origin) act with a vertical free moment only; NaN where `f` has no vertical
/// part to speak of.
pub fn cop_on_floor(f: DVec3, m: DVec3, floor_m: f64, up: DVec3) -> DVec3 {
    cop_on_floor_in(f, m, floor_m, up, horizontal_basis(up))
}

/// [`cop_on_floor`] with the floor's horizontal basis given (computed once for many frames).
pub fn cop_on_floor_in(
    f: DVec3,
    m: DVec3,
    floor_m: f64,
    up: DVec3,
    (e1, e2): (DVec3, DVec3),
) -> DVec3 {
    let base = up * floor_m;
    let rhs = m - base.cross(f);
    // (a e1 + b e2) × F = rhs − T up; take the e1 and e2 components.
    let (c1, c2) = (e1.cross(f), e2.cross(f));
    let (a11, a12, b1) = (c1.dot(e1), c2.dot(e1), rhs.dot(e1));
    let (a21, a22, b2) = (c1.dot(e2), c2.dot(e2), rhs.dot(e2));
    let det = a11 * a22 - a12 * a21;
    if det.abs() > 1e-9 {
        base + e1 * ((b1 * a22 - a12 * b2) / det) + e2 * ((a11 * b2 - a21 * b1) / det)
    } else {
        DVec3::NAN
    }
}

/// Two horizontal unit vectors, `e1 × e2 = up`.
pub fn horizontal_basis(up: DVec3) -> (DVec3, DVec3) {
    let e1 = if up.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let e1 = (e1 - up * e1.dot(up)).normalize();
    (e1, up.cross(e1))
}

/// Where a foot's COP is assumed in stance: from the heel to the toe with the stance fraction.
fn assumed_cop(heel: DVec3, toe: DVec3, s: f64, floor: f64, up: DVec3) -> DVec3 {
    let p = heel + (toe - heel) * s;
    p - up * (p.dot(up) - floor)
}

/// The floor height: the lowest heel or toe centre height seen (a low percentile).
pub fn floor_height(model: &Model, up: DVec3) -> f64 {
    let mut h: Vec<f64> = ["l_heel", "r_heel", "l_toe", "r_toe"]
        .iter()
        .filter_map(|n| model.centres.trajectory(n))
        .flat_map(|t| t.iter())
        .map(|p| p.dot(up))
        .filter(|v| v.is_finite())
        .collect();
    if h.is_empty() {
        return 0.0;
    }
    // The 1st percentile: selected, not sorted (an hour has 1.4 million heights).
    let k = h.len() / 100;
    *h.select_nth_unstable_by(k, f64::total_cmp).1
}

/// The transition phase through each double-support run (0 at its start, 1 at its end) and the
/// total force at the run's start (the trailing foot's load as single support ends), per frame.
fn double_support_phases(total_f: &[DVec3], contacts: &Contacts) -> (Vec<f64>, Vec<DVec3>) {
    let n = total_f.len();
    let mut phase = vec![0.0; n];
    let mut start_force = vec![DVec3::ZERO; n];
    let mut i = 0;
    while i < n {
        if contacts.left[i].is_some() && contacts.right[i].is_some() {
            let a = i;
            while i < n && contacts.left[i].is_some() && contacts.right[i].is_some() {
                i += 1;
            }
            let f0 = total_f[a.saturating_sub(1)];
            for k in a..i {
                phase[k] = (k + 1 - a) as f64 / ((i - a + 1) as f64);
                start_force[k] = f0;
            }
        } else {
            i += 1;
        }
    }
    (phase, start_force)
}

/// One frame of double support: the total force `f` and moment `m` shared between the feet,
/// whose assumed COPs are `o_l` and `o_r` (`left_trailing`: the left foot is the further into
/// its stance; `phase`, `start_force`: see [`double_support_phases`]). The feet's forces and the
/// moment about the line between the COPs that no split of the force balances.
///
/// `blend` moves the vertical load from one estimate towards another that fails differently:
/// from the smooth transition's (a timing model, blind to where the body's centre of pressure
/// lies) towards the paper's lever rule (the body's centre of pressure between the feet's, which
/// errs with the whole-body moment), by 2φ(1 − φ) of the way at phase φ: halfway at the middle,
/// none at the ends, where single support's load runs on without a step (a constant half made
/// walking2's estimated knee moment step by 58 N·m in a frame). The horizontal forces are the
/// smooth transition's: with the lever rule's halves the corpus' fore-aft and lateral errors
/// rose (`docs/VALIDATION.md`).
#[allow(clippy::too_many_arguments)]
fn share_double_support(
    f: DVec3,
    m: DVec3,
    (o_l, o_r): (DVec3, DVec3),
    left_trailing: bool,
    phase: f64,
    start_force: DVec3,
    method: DoubleSupport,
    (pivot, forward): (DVec3, DVec3),
    up: DVec3,
) -> (DVec3, DVec3, f64) {
    let s_trail = 1.0 - smoothstep(phase);
    let share_left = if left_trailing {
        s_trail
    } else {
        1.0 - s_trail
    };
    let d = o_l - o_r;
    let b = m - (o_l + o_r).cross(f) * 0.5;
    let dd = d.length_squared();
    if dd < 1e-8 || !d.is_finite() {
        return (f * share_left, f * (1.0 - share_left), 0.0);
    }
    let dhat = d / dd.sqrt();
    let unbalanced = b.dot(dhat);
    let d_perp = b.cross(d) / dd;
    let paper = || (f * 0.5 + d_perp, f * 0.5 - d_perp);
    let smooth = || {
        // Ren et al.'s form: the trailing foot keeps the load it had when
        // single support ended, decaying smoothly to zero; the leading foot
        // takes the rest of the total.
        let trail = start_force * s_trail;
        if left_trailing {
            (trail, f - trail)
        } else {
            (f - trail, trail)
        }
    };
    let (fl, fr) = match method {
        DoubleSupport::Paper => paper(),
        DoubleSupport::Smooth => smooth(),
        DoubleSupport::Hybrid => {
            // Along the line, follow the smooth share: (F/2 + D)·d̂ = share·F·d̂.
            let lambda_len = (share_left - 0.5) * f.dot(dhat);
            let dvec = d_perp + dhat * lambda_len;
            (f * 0.5 + dvec, f * 0.5 - dvec)
        }
        DoubleSupport::Blend | DoubleSupport::Pivot => {
            let ((sl, sr), (pl, _)) = (smooth(), paper());
            // Halfway at the middle of the run, none at its ends, where single support's
            // whole load on one foot must run on without a step (the lever rule's share
            // does not).
            let moved = 2.0 * phase * (1.0 - phase) * (pl - sl).dot(up);
            let blend = (sl + up * moved, sr - up * moved);
            if method == DoubleSupport::Pivot {
                pivot_fore_aft(blend, f, (o_l, o_r), pivot, forward, up)
            } else {
                blend
            }
        }
    };
    (fl, fr, unbalanced)
}

/// The feet's forces `(fl, fr)` of a double-support frame with their fore-aft parts (along the
/// horizontal unit `forward`) set by the virtual pivot `pivot`: each foot's force points from its
/// assumed COP `o` towards the pivot, so its fore-aft part is its vertical load times the line's
/// slope; what the two leave of the whole body's fore-aft force `f` (the body's momentum, which
/// no split may change) is shared by their vertical loads. The leading foot, ahead of the body,
/// brakes while the trailing one pushes, which a share of the body's one force cannot give
/// (`smooth` and `blend` hand the trailing foot its load at the end of single support, fading).
/// The vertical and sideways parts are kept; so are the forces where the pivot, the direction
/// or a load is unknown (no hips, no centre of mass) or the loads are not both upward.
pub fn pivot_fore_aft(
    (fl, fr): (DVec3, DVec3),
    f: DVec3,
    (o_l, o_r): (DVec3, DVec3),
    pivot: DVec3,
    forward: DVec3,
    up: DVec3,
) -> (DVec3, DVec3) {
    let (zl, zr) = (fl.dot(up), fr.dot(up));
    let toward = |z: f64, o: DVec3| {
        let r = pivot - o;
        let h = r.dot(up);
        if h > 1e-3 {
            z * r.dot(forward) / h
        } else {
            f64::NAN
        }
    };
    let (al, ar) = (toward(zl, o_l), toward(zr, o_r));
    let z = zl + zr;
    if !(al.is_finite() && ar.is_finite() && zl >= 0.0 && zr >= 0.0 && z > 1e-6) {
        return (fl, fr);
    }
    let total = f.dot(forward);
    let left = al + (total - al - ar) * zl / z;
    let right = total - left;
    (
        fl + forward * (left - fl.dot(forward)),
        fr + forward * (right - fr.dot(forward)),
    )
}

/// The assumed COPs `o` of a double-support frame moved by one horizontal offset δ so that the
/// feet's forces `f` there make the body's moment `m` (about the origin) but for a free moment
/// about `up`: Σ (oᵢ + δ) × Fᵢ = m − T·up, solved for δ as a single support's COP is
/// ([`cop_on_floor`]). The feet's loads then balance the body as single support's do, and their
/// COPs meet single support's at both ends of the run: where the trailing foot's load has
/// faded, the leading foot's COP is the body's, as it is once the trailing foot is off; the
/// assumed COPs alone (heel to toe with the stance fraction) jumped there by a foot's length
/// on walking2 (up to 13 cm), and the estimated knee moment with them: its largest one-frame
/// step 146.9 N·m, 11.7 with the offset (`accuracy_moments::estimated_knee_moment_has_no_step_at_contacts`). The assumed COPs are kept where δ is not defined (a force with no vertical part).
fn cops_making_moment(o: (DVec3, DVec3), f: (DVec3, DVec3), m: DVec3, up: DVec3) -> (DVec3, DVec3) {
    let rest = m - o.0.cross(f.0) - o.1.cross(f.1);
    let delta = cop_on_floor(f.0 + f.1, rest, 0.0, up);
    if delta.is_finite() {
        (o.0 + delta, o.1 + delta)
    } else {
        o
    }
}

/// Ground reactions from kinematics alone: the whole body's force `total_f` and moment `total_m`
/// (about the origin) on the feet in contact, by `method` in double support; `com` is the body's
/// centre of mass per frame (`pivot` reads it; empty or NaN: `pivot` falls back to `blend`).
pub fn estimate_grf(
    model: &Model,
    (total_f, total_m, com): (&[DVec3], &[DVec3], &[DVec3]),
    contacts: &Contacts,
    up: DVec3,
    method: DoubleSupport,
) -> Estimate {
    estimate_grf_with_pivot(
        model,
        (total_f, total_m, com),
        contacts,
        up,
        method,
        VIRTUAL_PIVOT_ABOVE_COM,
    )
}

/// [`estimate_grf`] with the virtual pivot `pivot_above_com` (a fraction of the centre of mass's
/// height above the floor) above the centre of mass: how the default was chosen.
pub fn estimate_grf_with_pivot(
    model: &Model,
    (total_f, total_m, com): (&[DVec3], &[DVec3], &[DVec3]),
    contacts: &Contacts,
    up: DVec3,
    method: DoubleSupport,
    pivot_above_com: f64,
) -> Estimate {
    let n = total_f.len();
    let right = if method == DoubleSupport::Pivot {
        right_axis(model, up)
    } else {
        Vec::new()
    };
    let c = &model.centres;
    let nan = vec![DVec3::NAN; n];
    let traj = |s: &str| c.trajectory(s).unwrap_or(&nan);
    let (lh, lt, rh, rt) = (traj("l_heel"), traj("l_toe"), traj("r_heel"), traj("r_toe"));
    let floor = floor_height(model, up);
    let mut e = Estimate {
        left_n: vec![DVec3::ZERO; n],
        right_n: vec![DVec3::ZERO; n],
        left_cop_m: vec![DVec3::NAN; n],
        right_cop_m: vec![DVec3::NAN; n],
        unbalanced_moment_nm: vec![0.0; n],
        double_support: vec![false; n],
    };
    let (phase, start_force) = double_support_phases(total_f, contacts);
    for i in 0..n {
        let (f, m) = (total_f[i], total_m[i]);
        if !f.is_finite() {
            // The body (or a part of it) is not observed: the support is unknown, not a flight.
            e.left_n[i] = DVec3::NAN;
            e.right_n[i] = DVec3::NAN;
            continue;
        }
        match (contacts.left[i], contacts.right[i]) {
            (Some(_), None) | (None, Some(_)) => {
                let cop = cop_on_floor(f, m, floor, up);
                if contacts.left[i].is_some() {
                    e.left_n[i] = f;
                    e.left_cop_m[i] = cop;
                } else {
                    e.right_n[i] = f;
                    e.right_cop_m[i] = cop;
                }
            }
            (Some(sl), Some(sr)) => {
                e.double_support[i] = true;
                // The trailing foot is the one further into its stance.
                let cops = (
                    assumed_cop(lh[i], lt[i], sl, floor, up),
                    assumed_cop(rh[i], rt[i], sr, floor, up),
                );
                // The pivot above the centre of mass, and the fore-aft direction: the pelvis's
                // forward (a turn's, a treadmill's), square to its right axis; read by `pivot`
                // only (`right` is empty for the other methods).
                let (pivot, forward) = match (com.get(i), right.get(i)) {
                    (Some(&c), Some(r)) => (
                        c + up * (pivot_above_com * (c.dot(up) - floor)),
                        up.cross(*r).normalize_or(DVec3::NAN),
                    ),
                    _ => (DVec3::NAN, DVec3::NAN),
                };
                let (fl, fr, unbalanced) = share_double_support(
                    f,
                    m,
                    cops,
                    sl > sr,
                    phase[i],
                    start_force[i],
                    method,
                    (pivot, forward),
                    up,
                );
                e.unbalanced_moment_nm[i] = unbalanced;
                let cops = cops_making_moment(cops, (fl, fr), m, up);
                e.left_n[i] = fl;
                e.right_n[i] = fr;
                e.left_cop_m[i] = cops.0;
                e.right_cop_m[i] = cops.1;
            }
            (None, None) => {}
        }
    }
    e
}

/// Forces and moments at a leg's joints (on the distal segment, from the proximal one).
#[derive(Clone, Debug, Default, Serialize)]
pub struct LegJoints {
    pub ankle_force_n: Vec<DVec3>,
    pub ankle_moment_nm: Vec<DVec3>,
    pub knee_force_n: Vec<DVec3>,
    pub knee_moment_nm: Vec<DVec3>,
    pub hip_force_n: Vec<DVec3>,
    pub hip_moment_nm: Vec<DVec3>,
}

/// Sagittal net internal moments (hip extension +, knee extension +, ankle plantar-flexion +).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Sagittal {
    pub hip: Vec<f64>,
    pub knee: Vec<f64>,
    pub ankle: Vec<f64>,
}

/// Bottom-up recursion of one leg from its ground reaction (force, COP, free moment about up):
/// the leg's part of [`joints::all_joints`].
pub fn leg_joints(
    model: &Model,
    motions: &[SegmentMotion],
    side: Side,
    grf: &[DVec3],
    cop: &[DVec3],
    free_nm: &[f64],
    up: DVec3,
) -> LegJoints {
    let end = joints::EndLoad {
        force_n: grf,
        point_m: cop,
        free_nm,
    };
    let (l, r) = if side == Side::Left {
        (Some(end), None)
    } else {
        (None, Some(end))
    };
    LegJoints::from_joints(&joints::all_joints(model, motions, l, r, up), side)
}

impl LegJoints {
    /// The ankle, knee and hip loads of one side from a list of joint loads (empty when the
    /// leg is missing).
    pub fn from_joints(all: &[joints::JointLoad], side: Side) -> LegJoints {
        let s = if side == Side::Left { "l" } else { "r" };
        let get = |j: &str| all.iter().find(|x| x.name == format!("{s}_{j}"));
        match (get("ankle"), get("knee"), get("hip")) {
            (Some(a), Some(k), Some(h)) => LegJoints {
                ankle_force_n: a.force_n.clone(),
                ankle_moment_nm: a.moment_nm.clone(),
                knee_force_n: k.force_n.clone(),
                knee_moment_nm: k.moment_nm.clone(),
                hip_force_n: h.force_n.clone(),
                hip_moment_nm: h.moment_nm.clone(),
            },
            _ => LegJoints::default(),
        }
    }
}

/// The pelvis's right axis per frame (from the hip centres, horizontal).
pub fn right_axis(model: &Model, up: DVec3) -> Vec<DVec3> {
    let c = &model.centres;
    match (c.trajectory("r_hip"), c.trajectory("l_hip")) {
        (Some(r), Some(l)) => r
            .iter()
            .zip(l)
            .map(|(r, l)| {
                let z = *r - *l;
                (z - up * z.dot(up)).normalize_or(DVec3::NAN)
            })
            .collect(),
        _ => Vec::new(),
    }
}

/// The sagittal moments of one side straight from a list of joint loads.
pub fn sagittal_of(all: &[joints::JointLoad], side: Side, right: &[DVec3]) -> Sagittal {
    let s = if side == Side::Left { "l" } else { "r" };
    let p = |j: &str, sign: f64| -> Vec<f64> {
        all.iter()
            .find(|x| x.name == format!("{s}_{j}"))
            .map(|x| {
                x.moment_nm
                    .iter()
                    .zip(right)
                    .map(|(m, z)| sign * m.dot(*z))
                    .collect()
            })
            .unwrap_or_default()
    };
    Sagittal {
        hip: p("hip", -1.0),
        knee: p("knee", 1.0),
        ankle: p("ankle", -1.0),
    }
}
