//! Plausibility without plates and without a gait label: the laws every motion obeys, read off
//! the feet's contact points and the whole-body force the motion needs (after Safonova & Hodgins
//! 2005, and the foot-skate, penetration and floating measures of motion synthesis).
//!
//! A foot is *planted* at a frame when the slower of its two markers (heel and toe, or the
//! skeleton's foot joints; relative to a treadmill's belt) moves slower than
//! [`PLANT_DETECT_M_S`] for at least [`PLANT_MIN_S`], within [`PLANT_HEIGHT_LEG`] of its floor
//! level: no gait detector is needed. Over each planted run, away from its first and last
//! [`PLANT_EDGE_S`] and from the frames where the foot rolls onto its heel or over its toes
//! (its heel–toe line turns faster than [`FOOT_TURN_RAD_S`]), the velocity of the slowest point
//! of the heel–toe line (where the foot stands) averaged over every [`PLANT_WINDOW_S`] window is
//! its glide: horizontally it is foot skate, vertically a foot rising off or sinking into the
//! floor while it bears weight. A flight is a stretch where no foot is slow, no detector sees
//! a contact and (where no detector follows the feet) both feet are above their floor: there
//! the body falls freely. The centres do not jump: the median over them of the second
//! difference of position from one frame to the next is what an acceleration gives, not a
//! teleport. The ground's reaction stays inside a friction cone.
//!
//! All speeds scale with the square root of the leg's length (dynamically similar gaits,
//! Froude; the figures are for a 0.9 m leg).

use glam::DVec3;

use super::{Builder, Check, CheckId, Input, Status};

/// The slower contact point's speed below which a foot is planted, m/s (0.9 m leg).
pub const PLANT_DETECT_M_S: f64 = 0.5;
/// How far along the heel–toe line (0 the heel, 1 the toe) the foot's contact point is
/// sought: a little behind the heel marker, and past the toe marker to the toes' tips.
pub const LINE_FROM: f64 = -0.25;
pub const LINE_TO: f64 = 1.5;
/// The rate of turn of the heel–toe line above which a planted foot rolls (heel strike, heel
/// off): its glide is not read there. Mid-stance feet turn at a fraction of it.
pub const FOOT_TURN_RAD_S: f64 = 1.5;
/// The shortest swing of a foot around a flight, s: a sprinter's swing lasts 0.3 s and more
/// (Mann & Hagy 1980), a detector's spurious toe off and heel strike are closer.
pub const MIN_SWING_S: f64 = 0.15;
/// What the free-fall check leaves off each end of a flight, s (one frame at least).
pub const FLIGHT_EDGE_S: f64 = 0.02;
/// The shortest flight judged, s (a shorter one is the contacts' timing error).
pub const FLIGHT_MIN_S: f64 = 0.05;
/// How far above its floor level (its lowest heights over the trial) a planted foot's lowest
/// point may be, as a share of the leg: 5.4 cm for a 0.9 m leg (a slow foot higher is in swing).
pub const PLANT_HEIGHT_LEG: f64 = 0.06;
/// The shortest planted run, s.
pub const PLANT_MIN_S: f64 = 0.06;
/// What is left out at each end of a planted run, s.
pub const PLANT_EDGE_S: f64 = 0.05;
/// The window over which a planted point's glide is averaged, s.
pub const PLANT_WINDOW_S: f64 = 0.1;
/// The horizontal glide of a planted foot that is still standing, m/s (0.9 m leg), or
/// [`SKATE_SPEED_SHARE`] of the gait's speed when that is more (a treadmill's belt is not
/// perfectly steady): twice the worst of the development trials (subject01 0.054, walking2
/// 0.031, Hamner's run 0.114 m/s), rounded up.
pub const SKATE_M_S: f64 = 0.25;
pub const SKATE_SPEED_SHARE: f64 = 0.06;
/// The vertical glide of a planted foot that is still standing, m/s (0.9 m leg): six times the
/// worst of the development trials (0.006–0.016 m/s); sub_labels, seen before it was set,
/// reaches 0.068.
pub const LIFT_M_S: f64 = 0.1;
/// The centres' median second difference that is still a motion, m (a teleport is a step).
pub const JUMP_M: f64 = 0.015;
/// The acceleration whose second difference at the trial's rate is also allowed, m/s² (a trunk
/// in a sprint; at 30 Hz it allows 56 mm).
pub const JUMP_ACCEL_M_S2: f64 = 50.0;
/// The friction coefficient of the cone: above the 0.17–0.26 that walking requires (Redfern et
/// al. 2001) and the 0.7 of running, about what a shoe finds on a dry floor.
pub const FRICTION_MU: f64 = 1.0;
/// The vertical force above which the friction ratio is read, BW (below it the ratio of two
/// small numbers is noise).
pub const FRICTION_MIN_BW: f64 = 0.5;

/// A foot's contact state from its contact points alone.
pub struct FootContact {
    /// Per frame: planted (slow for [`PLANT_MIN_S`] near its floor level).
    pub planted: Vec<bool>,
    /// Per frame: its slower marker is slower than [`PLANT_DETECT_M_S`] (a foot that stands on
    /// a step above the floor is slow, not planted).
    pub slow: Vec<bool>,
    /// The velocity of the foot's slowest point on its heel–toe line, relative to the belt,
    /// m/s (NaN where unknown).
    pub velocity_m_s: Vec<DVec3>,
    /// Its height above that point's own floor level, m.
    pub height_m: Vec<f64>,
    /// Per frame: the foot turns faster than [`FOOT_TURN_RAD_S`] (rolling onto its heel or over
    /// its toes): its markers, above the ground, move while the foot stands.
    pub turning: Vec<bool>,
}

/// Runs `[first, last]` of frames where `mask` holds.
pub(super) fn runs(n: usize, mask: impl Fn(usize) -> bool) -> Vec<[usize; 2]> {
    crate::kinematics::signal::runs(n, mask)
        .into_iter()
        .map(|r| [r.start, r.end - 1])
        .collect()
}

/// The size factor of the speed bounds: √(leg / 0.9 m).
fn speed_scale(inp: &Input) -> f64 {
    (inp.leg_m / 0.9).sqrt()
}

/// One foot's contact state (`k`: 0 left, 1 right).
pub fn foot_contact(inp: &Input, k: usize) -> FootContact {
    let n = inp.times.len();
    let dt = 1.0 / inp.rate_hz;
    let points = inp.foot_points_m[k];
    let floors: Vec<f64> = points
        .iter()
        .map(|p| crate::dynamics::gait::percentile(p.iter().map(|x| x.dot(inp.up)).collect(), 0.05))
        .collect();
    let mut velocity = vec![DVec3::NAN; n];
    let mut height = vec![f64::NAN; n];
    let velocity_of = |p: &[DVec3], i: usize| {
        if p.len() == n {
            (p[i + 1] - p[i - 1]) / (2.0 * dt) - inp.belt_m_s
        } else {
            DVec3::NAN
        }
    };
    let height_of = |k: usize, i: usize| {
        let p = points[k];
        if p.len() == n {
            p[i].dot(inp.up) - floors[k]
        } else {
            f64::NAN
        }
    };
    // Planted: the slower of the two markers is slow (the line's slowest point may lie beyond
    // them, and is only where the glide is read).
    let mut slowest = vec![f64::NAN; n];
    for i in 1..n.saturating_sub(1) {
        let (vh, vt) = (velocity_of(points[0], i), velocity_of(points[1], i));
        slowest[i] = match (vh.is_finite(), vt.is_finite()) {
            (true, true) => vh.length().min(vt.length()),
            (true, false) => vh.length(),
            (false, true) => vt.length(),
            (false, false) => f64::NAN,
        };
        // The slowest point of the foot's heel–toe line (a rigid body's velocity varies
        // linearly along a line): where the foot pivots when it rolls over its heel or its
        // toes, the point that stands on the ground.
        let (v, h) = match (vh.is_finite(), vt.is_finite()) {
            (true, true) => {
                let d = vt - vh;
                let s = if d.length_squared() > 0.0 {
                    (-vh.dot(d) / d.length_squared()).clamp(LINE_FROM, LINE_TO)
                } else {
                    0.0
                };
                (vh + d * s, height_of(0, i).min(height_of(1, i)))
            }
            (true, false) => (vh, height_of(0, i)),
            (false, true) => (vt, height_of(1, i)),
            (false, false) => continue,
        };
        velocity[i] = v;
        height[i] = h;
    }
    let mut turning = vec![false; n];
    if points.iter().all(|p| p.len() == n) {
        // The heel–toe line's direction, once per frame.
        let dirs: Vec<DVec3> = (0..n)
            .map(|i| (points[1][i] - points[0][i]).normalize_or_zero())
            .collect();
        let dir = |i: usize| dirs[i];
        for (i, t) in turning
            .iter_mut()
            .enumerate()
            .take(n.saturating_sub(1))
            .skip(1)
        {
            let w = ((dir(i + 1) - dir(i - 1)) / (2.0 * dt)).length();
            *t = w > FOOT_TURN_RAD_S;
        }
    }
    let detect = PLANT_DETECT_M_S * speed_scale(inp);
    let slow: Vec<bool> = slowest.iter().map(|&s| s <= detect).collect();
    let min_frames = (PLANT_MIN_S * inp.rate_hz).round().max(2.0) as usize;
    let near = PLANT_HEIGHT_LEG * inp.leg_m;
    let mut planted = vec![false; n];
    let gap = |i: usize| inp.in_gap.get(i).copied().unwrap_or(false);
    for r in runs(n, |i| slow[i] && height[i] <= near && !gap(i)) {
        if r[1] + 1 - r[0] >= min_frames {
            planted[r[0]..=r[1]].iter_mut().for_each(|x| *x = true);
        }
    }
    FootContact {
        planted,
        slow,
        velocity_m_s: velocity,
        height_m: height,
        turning,
    }
}

/// The checks of the planted feet, the flights, the raw markers' continuity and friction.
pub(super) fn planted_checks(inp: &Input, feet: &[FootContact; 2]) -> Vec<Check> {
    let scale = speed_scale(inp);
    let skate_m_s = (SKATE_M_S * scale).max(SKATE_SPEED_SHARE * inp.gait.speed_m_s);
    let lift_m_s = LIFT_M_S * scale;
    let mut skate = Builder::new(
        CheckId::StanceFootStill,
        "a planted foot does not slide (foot skate)",
        &format!(
            "mean horizontal speed of the planted contact point over any {:.0} ms ≤ {skate_m_s:.2} m/s ({SKATE_M_S} m/s for a 0.9 m leg, × √(leg / 0.9 m), or {SKATE_SPEED_SHARE} of the gait's speed), relative to the floor or belt",
            PLANT_WINDOW_S * 1000.0
        ),
        "footskate (Kovar, Schreiner & Gleicher 2002, SCA); the bound measured on real walks and runs (subject01, walking2, Hamner: in-sample; the corpus and the BVH clips: out of sample)",
        true,
    );
    let mut lift = Builder::new(
        CheckId::PlantedFootLevel,
        "a planted foot neither rises off nor sinks into the floor while it bears weight",
        &format!(
            "mean vertical speed of the planted contact point over any {:.0} ms ≤ {lift_m_s:.2} m/s ({LIFT_M_S} m/s for a 0.9 m leg)",
            PLANT_WINDOW_S * 1000.0
        ),
        "physics: a foot on the ground stays at the ground's level (floating and ground penetration, Safonova & Hodgins 2005); the bound measured as the skate's",
        true,
    );
    let span = inp.physics_span();
    let edge = (PLANT_EDGE_S * inp.rate_hz).round() as usize;
    let window = ((PLANT_WINDOW_S * inp.rate_hz).round() as usize).max(1);
    for (k, foot) in feet.iter().enumerate() {
        let side = if k == 0 { "left" } else { "right" };
        for r in runs(inp.times.len(), |i| foot.planted[i]) {
            // A run's short stance keeps at least its middle three fifths.
            let edge = edge.min((r[1] - r[0]) / 5);
            let (a, b) = (
                (r[0] + edge).max(span.start),
                (r[1].saturating_sub(edge)).min(span.end.saturating_sub(1)),
            );
            if b < a + 2 {
                continue;
            }
            // The stretch of the run where the foot stands without rolling.
            // (A run's stance rolls from heel to toes at once: then the whole of it, where the
            // heel–toe line's slowest point stands for the contact.)
            let mut steady: Vec<[usize; 2]> = runs(b + 1, |i| i >= a && !foot.turning[i])
                .into_iter()
                .filter(|s| s[1] + 1 - s[0] >= (window / 2).max(3))
                .collect();
            if steady.is_empty() {
                steady.push([a, b]);
            }
            let w = window.min(b + 1 - a);
            // The worst window of the run, horizontally and vertically.
            let (mut worst_h, mut at_h, mut worst_v, mut at_v) = (f64::NAN, a, f64::NAN, a);
            for &[sa, sb] in &steady {
                let w = w.min(sb + 1 - sa);
                for s in sa..=(sb + 1 - w) {
                    let mean = (s..s + w).map(|i| foot.velocity_m_s[i]).sum::<DVec3>() / w as f64;
                    let vz = mean.dot(inp.up);
                    let h = (mean - inp.up * vz).length();
                    if h.is_finite() && (worst_h.is_nan() || h > worst_h) {
                        (worst_h, at_h) = (h, s);
                    }
                    if vz.is_finite() && (worst_v.is_nan() || vz.abs() > worst_v.abs()) {
                        (worst_v, at_v) = (vz, s);
                    }
                }
            }
            let t = |i: usize| inp.times[i];
            skate.item([a, b], worst_h, worst_h <= skate_m_s, || {
                format!(
                    "the {side} foot planted at {:.2}–{:.2} s glides at {worst_h:.2} m/s from {:.2} s",
                    t(r[0]),
                    t(r[1]),
                    t(at_h)
                )
            });
            if worst_h > skate_m_s {
                skate.narrow_failing(vec![[at_h, at_h + w - 1]]);
            } else if worst_h > 0.8 * skate_m_s {
                skate.borderline([at_h, at_h + w - 1]);
            }
            lift.item([a, b], worst_v.abs(), worst_v.abs() <= lift_m_s, || {
                format!(
                    "the {side} foot planted at {:.2}–{:.2} s {} at {:.2} m/s from {:.2} s",
                    t(r[0]),
                    t(r[1]),
                    if worst_v > 0.0 { "rises" } else { "sinks" },
                    worst_v.abs(),
                    t(at_v)
                )
            });
            if worst_v.abs() > lift_m_s {
                lift.narrow_failing(vec![[at_v, at_v + w - 1]]);
            } else if worst_v.abs() > 0.8 * lift_m_s {
                lift.borderline([at_v, at_v + w - 1]);
            }
        }
    }
    let none = "no foot is planted between the trial's trimmed ends (no contact point slower than the planted speed for 60 ms)";
    vec![
        skate.done(none),
        lift.done(none),
        continuity_check(inp),
        friction_check(inp, feet),
    ]
}

/// The motion does not jump: the median over the centres, before the low-pass, of
/// |x(i+1) − 2 x(i) + x(i−1)|.
fn continuity_check(inp: &Input) -> Check {
    let dt = 1.0 / inp.rate_hz;
    let bound = JUMP_M.max(JUMP_ACCEL_M_S2 * dt * dt);
    let mut b = Builder::new(
        CheckId::MotionIsContinuous,
        "the captured motion is continuous: no frame teleports the body",
        &format!(
            "median over the centres (before the low-pass) of the second difference of position ≤ {:.0} mm ({:.0} mm, or {JUMP_ACCEL_M_S2} m/s² × dt² at this rate)",
            bound * 1000.0,
            JUMP_M * 1000.0
        ),
        "physics: a body moves by accelerations (a sprinter's trunk stays under 50 m/s²); a teleport is a step of position",
        true,
    );
    let span = inp.physics_span();
    let jumps = inp.marker_jump_m;
    let mut worst = (f64::NAN, span.start);
    let mut bad = Vec::new();
    for i in span.clone() {
        let Some(&j) = jumps.get(i) else { break };
        if !j.is_finite() || inp.in_gap.get(i).copied().unwrap_or(false) {
            continue;
        }
        if worst.0.is_nan() || j > worst.0 {
            worst = (j, i);
        }
        if j > bound {
            bad.push(i);
        }
    }
    if worst.0.is_finite() {
        let (j, at) = worst;
        b.item([span.start, span.end - 1], j * 1000.0, j <= bound, || {
            format!(
                "the centres jump by {:.0} mm at {:.3} s (frame {at}){}",
                j * 1000.0,
                inp.times[at],
                if bad.len() > 1 {
                    format!(", {} frames over the bound", bad.len())
                } else {
                    String::new()
                }
            )
        });
        b.narrow_failing(runs(span.end, |i| bad.binary_search(&i).is_ok()));
    }
    b.done("no frame with tracked markers between the trial's trimmed ends")
}

/// The ground's reaction stays in the friction cone: |horizontal| ≤ μ × vertical, where a foot
/// is planted and the vertical force is at least [`FRICTION_MIN_BW`].
fn friction_check(inp: &Input, feet: &[FootContact; 2]) -> Check {
    let bw = inp.body_weight_n;
    let mut b = Builder::new(
        CheckId::FrictionCone,
        "the ground's reaction stays inside the friction cone",
        &format!(
            "horizontal / vertical force ≤ μ = {FRICTION_MU} where a foot is planted and the vertical force is ≥ {FRICTION_MIN_BW} BW"
        ),
        "Coulomb friction; the required coefficient of walking is 0.17–0.26 (Redfern et al. 2001, Ergonomics 44:1138), below what a shoe finds on a dry floor",
        true,
    );
    let span = inp.physics_span();
    let on = |i: usize| {
        let f = inp.total_force_n[i];
        let v = f.dot(inp.up);
        (feet[0].planted[i] || feet[1].planted[i])
            && !inp.in_gap.get(i).copied().unwrap_or(false)
            && v.is_finite()
            && v >= FRICTION_MIN_BW * bw
    };
    let ratio = |i: usize| {
        let f = inp.total_force_n[i];
        let v = f.dot(inp.up);
        (f - inp.up * v).length() / v
    };
    let runs = runs(span.end, |i| i >= span.start && on(i));
    for r in runs {
        let (worst, at) = (r[0]..=r[1])
            .map(|i| (ratio(i), i))
            .fold((f64::NAN, r[0]), |a, x| {
                if a.0.is_nan() || x.0 > a.0 {
                    x
                } else {
                    a
                }
            });
        b.item(r, worst, worst <= FRICTION_MU, || {
            format!(
                "{:.2} at {:.2} s ({:.2}–{:.2} s)",
                worst, inp.times[at], inp.times[r[0]], inp.times[r[1]]
            )
        });
    }
    b.done("no frame with a planted foot bearing half the body weight")
}

/// The longest stretch of frames `[a, b)` where `foot` swings, if it lasts [`MIN_SWING_S`] or
/// more: neither slow nor within the gait's "up" height of its floor (a stance by the events that
/// holds a swing: a toe off and a heel strike the detectors missed, as on a slow walk whose toes
/// barely clear the floor).
pub(super) fn swing_inside(
    inp: &Input,
    foot: &FootContact,
    a: usize,
    b: usize,
) -> Option<[usize; 2]> {
    let up_m = crate::dynamics::gait::UP_LEG * inp.leg_m;
    let b = b.min(foot.slow.len()).min(foot.height_m.len());
    let min_frames = (MIN_SWING_S * inp.rate_hz).round().max(2.0) as usize;
    runs(b, |i| i >= a && !foot.slow[i] && foot.height_m[i] > up_m)
        .into_iter()
        .filter(|r| r[1] + 1 - r[0] >= min_frames)
        .max_by_key(|r| r[1] - r[0])
}

/// The flights: no foot slow (planted, or standing on a step), no detector's contact (each
/// foot's swing at least [`MIN_SWING_S`]) and, where no detector follows the feet, both feet
/// above their floor by the gait's "up" height.
pub(super) fn flights(inp: &Input, feet: &[FootContact; 2]) -> Vec<[usize; 2]> {
    let up_m = crate::dynamics::gait::UP_LEG * inp.leg_m;
    let span = inp.physics_span();
    // Where a detector follows a foot, its contacts bound the flights; elsewhere the feet's
    // height does.
    let detected = !inp.span(true).is_empty();
    let off = |i: usize| {
        i >= span.start
            && !inp.in_gap.get(i).copied().unwrap_or(false)
            && !feet[0].slow[i]
            && !feet[1].slow[i]
            && inp.contacts.left[i].is_none()
            && inp.contacts.right[i].is_none()
            && (detected || feet.iter().all(|f| f.height_m[i] > up_m))
    };
    // Each foot's swing around a flight lasts as long as a swing can: a detector's toe off and
    // heel strike of one foot 60 ms apart are its error, not a flight.
    let min_swing = (MIN_SWING_S * inp.rate_hz).round() as usize;
    let swing_of = |c: &[Option<f64>], i: usize| {
        let a = (0..=i).rev().take_while(|&k| c[k].is_none()).count();
        let b = (i..c.len()).take_while(|&k| c[k].is_none()).count();
        a + b - 1
    };
    runs(span.end, off)
        .into_iter()
        .filter(|r| {
            !detected
                || (swing_of(&inp.contacts.left, r[0]) >= min_swing
                    && swing_of(&inp.contacts.right, r[0]) >= min_swing)
        })
        .collect()
}

/// The flights the flight checks judge (at least [`FLIGHT_MIN_S`] long), each with its inner
/// frames: [`FLIGHT_EDGE_S`] off each end, where the low-pass spreads a contact's force (~20 ms: a
/// frame at 50–60 Hz, several at 240 Hz).
pub(super) fn judged_flights(
    inp: &Input,
    feet: &[FootContact; 2],
) -> Vec<([usize; 2], std::ops::Range<usize>)> {
    let edge = ((FLIGHT_EDGE_S * inp.rate_hz).round() as usize).max(1);
    flights(inp, feet)
        .into_iter()
        .filter(|r| r[1] >= r[0] + 2 * edge && inp.times[r[1]] - inp.times[r[0]] >= FLIGHT_MIN_S)
        .map(|r| (r, r[0] + edge..r[1] + 1 - edge))
        .collect()
}

/// A flight check's end: with no flight, a gait that needs none passes.
fn flight_done(b: Builder, needed: bool) -> Check {
    let mut c = b.done("no flight phase was detected");
    if c.status == Status::CannotJudge && !needed {
        c.status = Status::Pass;
        c.detail = "no flight: a foot is on the ground at every frame".into();
    }
    c
}

/// The free fall of the flights: inside each ([`FLIGHT_EDGE_S`] off each end), the mean
/// whole-body force vector stays near zero: the flight's change of momentum is gravity's impulse
/// (the ballistic law). Its length, not the mean of the force's length: the low-pass' ringing
/// and a runner's trunk markers' sway (±0.3 BW at about 10 Hz across the flights of OpenSim's
/// cluster-only run) are zero-mean and no force; a body held up in flight needs its weight
/// throughout.
pub(super) fn flight_check(
    inp: &Input,
    flights: &[([usize; 2], std::ops::Range<usize>)],
    needed: bool,
) -> Check {
    let mut b = Builder::new(
        CheckId::FlightIsFreeFall,
        "in flight the body falls freely",
        "mean whole-body force vector (the flight's change of momentum over its duration, less gravity's) ≤ 0.25 BW inside each flight (no foot planted, both feet up)",
        "physics: with no foot on the ground the centre of mass accelerates at −g (real runs: −9.9 to −10.7 m/s²)",
        true,
    );
    for (r, inner) in flights {
        let m = (inner.clone().map(|k| inp.total_force_n[k]).sum::<DVec3>() / inner.len() as f64)
            .length()
            / inp.body_weight_n;
        b.item(*r, m, m <= 0.25, || {
            format!(
                "flight at {:.2}–{:.2} s: mean force {m:.2} BW",
                inp.times[r[0]], inp.times[r[1]]
            )
        });
    }
    flight_done(b, needed)
}

/// The moment about the centre of mass a flight may need (RMS over the flight, in body weight
/// × leg length): 0.2 BW·leg, 124 N·m for 70 kg and a 0.9 m leg. Twice the worst flight of
/// Hamner's run (the development run, in-sample: 0.091, about 50 N·m, where a real flight
/// needs none: the low-pass spreads the contacts' impulses into the flights, as it does for
/// the free fall's 0.20 BW). A body that pitches by 10° and back within one flight needs
/// thousands of N·m.
pub const FLIGHT_SPIN_BW_LEG: f64 = 0.2;

/// In flight no external moment acts about the centre of mass (gravity acts through it): the
/// moment the motion needs about it, Σ (c_i − c) × m_i (a_i − g) + dH_i/dt, stays near zero.
pub(super) fn flight_spin_check(
    inp: &Input,
    flights: &[([usize; 2], std::ops::Range<usize>)],
    needed: bool,
) -> Check {
    let mut b = Builder::new(
        CheckId::FlightSpinIsConstant,
        "in flight the body's angular momentum about its centre of mass is constant",
        &format!(
            "RMS moment about the centre of mass inside each flight ≤ {FLIGHT_SPIN_BW_LEG} BW × leg (no foot planted, both feet up)"
        ),
        "physics: with no foot on the ground only gravity acts, through the centre of mass (Safonova & Hodgins 2005); the bound measured on Hamner's run (in-sample)",
        true,
    );
    let scale = inp.body_weight_n * inp.leg_m;
    for (r, inner) in flights {
        let about_com = |k: usize| {
            let (Some(&m), Some(&c)) = (inp.total_moment_nm.get(k), inp.com_m.get(k)) else {
                return DVec3::NAN;
            };
            m - c.cross(inp.total_force_n[k])
        };
        let rms = (inner
            .clone()
            .map(|k| about_com(k).length_squared())
            .sum::<f64>()
            / inner.len() as f64)
            .sqrt();
        let v = rms / scale;
        b.item(*r, v, v <= FLIGHT_SPIN_BW_LEG, || {
            format!(
                "flight at {:.2}–{:.2} s: {rms:.0} N·m (RMS) about the centre of mass",
                inp.times[r[0]], inp.times[r[1]]
            )
        });
    }
    flight_done(b, needed)
}

/// The planted feet's mean vertical speed over their planted frames (away from each run's
/// ends), m/s; `None` without a planted frame.
pub(super) fn mean_rise_m_s(inp: &Input, feet: &[FootContact; 2]) -> Option<f64> {
    let edge = (PLANT_EDGE_S * inp.rate_hz).round() as usize;
    let span = inp.physics_span();
    let (mut sum, mut count) = (0.0, 0usize);
    for foot in feet {
        for r in runs(inp.times.len(), |i| foot.planted[i]) {
            for i in (r[0] + edge).max(span.start)..(r[1].saturating_sub(edge) + 1).min(span.end) {
                let v = foot.velocity_m_s[i].dot(inp.up);
                if v.is_finite() {
                    sum += v;
                    count += 1;
                }
            }
        }
    }
    (count > 0).then(|| sum / count as f64)
}
