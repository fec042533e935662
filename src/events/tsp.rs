//! Temporal-spatial parameters per side, from a trial's heel strikes and toe offs and its feet's
//! positions (the heel, else the ankle), as a clinical gait report gives them.
//!
//! For a side X, each gait cycle runs from a heel strike of X to its next (a stride):
//! - stride time: the cycle's duration, s;
//! - stride length: the heel's displacement over the cycle along the local direction of travel
//!   (the pelvis's horizontal displacement over the cycle, else the heel's own), m;
//! - speed: stride length / stride time, m/s (the mean of the cycles');
//! - cadence: two steps per stride, 120 / stride time, steps/min;
//! - step length at X's heel strike: X's heel ahead of the other foot's heel at that instant, along
//!   the local direction of travel, m; step time: from the other foot's heel strike before it, s;
//! - stance: X's toe off inside the cycle, % of the cycle;
//! - double support: both feet down, from X's heel strike to the other's toe off plus from the
//!   other's heel strike to X's toe off, % of the cycle (only cycles whose four events are all
//!   there, in the order of a walk).
//!
//! On a treadmill the feet's positions are taken relative to the belt (less the belt's velocity
//! × time), so that lengths and speed are those walked on the belt. Each figure is a mean over
//! the cycles (or steps) that have it, with their count; NaN (null in JSON) when none has.

use glam::DVec3;
use serde::Serialize;

use super::{Events, FootEvents, Input};
use crate::trial::Side;

/// One side's temporal-spatial parameters: means over the cycles and steps that have them.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct SideTsp {
    /// Complete gait cycles (heel strike to heel strike of this foot).
    pub cycles: usize,
    /// Steps ending at a heel strike of this foot (with the other foot's heel known).
    pub steps: usize,
    pub speed_m_s: f64,
    pub cadence_steps_per_min: f64,
    pub stride_length_m: f64,
    pub stride_time_s: f64,
    pub step_length_m: f64,
    pub step_time_s: f64,
    /// Cycles with a toe off of this foot inside them.
    pub stance_cycles: usize,
    pub stance_pct: f64,
    /// Cycles with both feet's events in a walk's order.
    pub double_support_cycles: usize,
    pub double_support_pct: f64,
}

/// Both sides' temporal-spatial parameters and the point their lengths are measured at.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct TemporalSpatial {
    /// "heel" or "ankle" (when a foot has no heel).
    pub point: &'static str,
    pub left: SideTsp,
    pub right: SideTsp,
}

impl TemporalSpatial {
    pub fn side(&self, side: Side) -> &SideTsp {
        if side == Side::Left {
            &self.left
        } else {
            &self.right
        }
    }
}

fn sorted(v: &[f64]) -> Vec<f64> {
    let mut v: Vec<f64> = v.iter().copied().filter(|t| t.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// The first of sorted `times` strictly inside (a, b).
fn first_in(times: &[f64], a: f64, b: f64) -> Option<f64> {
    times.iter().copied().find(|&t| t > a && t < b)
}

/// The last of sorted `times` strictly inside (a, b).
fn last_in(times: &[f64], a: f64, b: f64) -> Option<f64> {
    times.iter().rev().copied().find(|&t| t > a && t < b)
}

struct Ctx<'a> {
    input: &'a Input,
    belt_m_s: DVec3,
}

impl Ctx<'_> {
    fn horizontal(&self, v: DVec3) -> DVec3 {
        v - self.input.up * v.dot(self.input.up)
    }

    /// A trajectory at time `t` (linear between frames; None outside the frames or at a gap),
    /// relative to the belt.
    fn at(&self, p: &[DVec3], t: f64) -> Option<DVec3> {
        let f = self.input.frame_at(t);
        if !f.is_finite() || f < 0.0 || p.is_empty() || f > (p.len() - 1) as f64 {
            return None;
        }
        let i = (f.floor() as usize).min(p.len() - 1);
        let j = (i + 1).min(p.len() - 1);
        let w = f - i as f64;
        let q = p[i] * (1.0 - w) + p[j] * w;
        q.is_finite().then_some(q - self.belt_m_s * t)
    }

    /// The local direction of travel over [t0, t1]: the pelvis's horizontal displacement, else
    /// `fallback`'s.
    fn direction(&self, t0: f64, t1: f64, fallback: &[DVec3]) -> Option<DVec3> {
        [&self.input.pelvis[..], fallback]
            .into_iter()
            .find_map(|p| {
                let d = self.horizontal(self.at(p, t1)? - self.at(p, t0)?);
                d.try_normalize()
            })
    }
}

fn foot_point(input: &Input, side: Side) -> (&[DVec3], bool) {
    let f = if side == Side::Left {
        &input.left
    } else {
        &input.right
    };
    if f.heel.iter().any(|p| p.is_finite()) {
        (&f.heel, true)
    } else {
        (&f.ankle, false)
    }
}

fn side_tsp(c: &Ctx<'_>, me: &FootEvents, other: &FootEvents, p: &[DVec3], q: &[DVec3]) -> SideTsp {
    let hs = sorted(&me.heel_strike);
    let to = sorted(&me.toe_off);
    let (hs_o, to_o) = (sorted(&other.heel_strike), sorted(&other.toe_off));
    let (mut stride_t, mut stride_l, mut speed) = (Vec::new(), Vec::new(), Vec::new());
    let (mut stance, mut double) = (Vec::new(), Vec::new());
    let (mut step_l, mut step_t) = (Vec::new(), Vec::new());
    for w in hs.windows(2) {
        let (h0, h1) = (w[0], w[1]);
        if h1 <= h0 {
            continue;
        }
        let dt = h1 - h0;
        stride_t.push(dt);
        let dir = c.direction(h0, h1, p);
        if let (Some(a), Some(b), Some(d)) = (c.at(p, h0), c.at(p, h1), dir) {
            let l = (b - a).dot(d);
            stride_l.push(l);
            speed.push(l / dt);
        }
        let toe_off = first_in(&to, h0, h1);
        if let Some(t) = toe_off {
            stance.push(100.0 * (t - h0) / dt);
        }
        // HS(X) < TO(other) < HS(other) < TO(X) < next HS(X).
        if let Some(t) = toe_off {
            if let Some(o_off) = first_in(&to_o, h0, t) {
                if let Some(o_on) = first_in(&hs_o, o_off, t) {
                    double.push(100.0 * ((o_off - h0) + (t - o_on)) / dt);
                }
            }
        }
    }
    for (k, &h) in hs.iter().enumerate() {
        // The cycle ending at this heel strike gives the direction, else the one starting there.
        let (a, b) = match (k.checked_sub(1).map(|j| hs[j]), hs.get(k + 1)) {
            (Some(prev), _) => (prev, h),
            (None, Some(&next)) => (h, next),
            (None, None) => continue,
        };
        let Some(d) = c.direction(a, b, p) else {
            continue;
        };
        let since = h - (b - a);
        let Some(o_on) = last_in(&hs_o, since, h) else {
            continue;
        };
        if let (Some(x), Some(y)) = (c.at(p, h), c.at(q, h)) {
            step_l.push((x - y).dot(d));
            step_t.push(h - o_on);
        }
    }
    let stride_time_s = mean(&stride_t);
    SideTsp {
        cycles: stride_t.len(),
        steps: step_l.len(),
        speed_m_s: mean(&speed),
        cadence_steps_per_min: 120.0 / stride_time_s,
        stride_length_m: mean(&stride_l),
        stride_time_s,
        step_length_m: mean(&step_l),
        step_time_s: mean(&step_t),
        stance_cycles: stance.len(),
        stance_pct: mean(&stance),
        double_support_cycles: double.len(),
        double_support_pct: mean(&double),
    }
}

/// The temporal-spatial parameters of `events` on the feet of `input`; `belt_m_s` is the
/// treadmill belt's velocity (zero overground).
pub fn compute(input: &Input, events: &Events, belt_m_s: DVec3) -> TemporalSpatial {
    let c = Ctx {
        input,
        belt_m_s: if belt_m_s.is_finite() {
            belt_m_s
        } else {
            DVec3::ZERO
        },
    };
    let (l, l_heel) = foot_point(input, Side::Left);
    let (r, r_heel) = foot_point(input, Side::Right);
    TemporalSpatial {
        point: if l_heel && r_heel { "heel" } else { "ankle" },
        left: side_tsp(&c, &events.left, &events.right, l, r),
        right: side_tsp(&c, &events.right, &events.left, r, l),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scripted walk (cycle 1.0 s, stance 0.6 s, 1.2 m/s, the feet half a cycle apart) with
    /// its true events: stride 1.2 m, step 0.6 m, 120 steps/min, stance 60 %, double support
    /// 2 × 10 % (each foot's stance overlaps the other's by 0.1 s at each end). The script
    /// places each foot by its own phase alone (both stand at the same multiples of the
    /// stride), so the right foot is moved half a stride back to make the steps a walk's.
    #[test]
    fn the_scripted_walk_gives_its_own_figures() {
        let (mut input, truth) = super::super::scripted_walk(6.0, 100.0);
        let f = &mut input.right;
        for p in f.heel.iter_mut().chain(&mut f.toe).chain(&mut f.ankle) {
            p.x -= 0.6;
        }
        let t = compute(&input, &truth, DVec3::ZERO);
        assert_eq!(t.point, "heel");
        for s in [&t.left, &t.right] {
            assert!(s.cycles >= 4, "{s:?}");
            assert!((s.stride_time_s - 1.0).abs() < 0.02, "{s:?}");
            assert!((s.stride_length_m - 1.2).abs() < 0.03, "{s:?}");
            assert!((s.speed_m_s - 1.2).abs() < 0.03, "{s:?}");
            assert!((s.cadence_steps_per_min - 120.0).abs() < 2.5, "{s:?}");
            assert!((s.step_length_m - 0.6).abs() < 0.03, "{s:?}");
            assert!((s.step_time_s - 0.5).abs() < 0.02, "{s:?}");
            assert!((s.stance_pct - 60.0).abs() < 2.0, "{s:?}");
            assert!((s.double_support_pct - 20.0).abs() < 2.0, "{s:?}");
        }
    }

    /// No events: no cycles, every figure NaN, no panic.
    #[test]
    fn no_events_give_nan() {
        let (input, _) = super::super::scripted_walk(2.0, 100.0);
        let t = compute(&input, &Events::default(), DVec3::ZERO);
        assert_eq!(t.left.cycles, 0);
        assert!(t.left.speed_m_s.is_nan() && t.right.step_length_m.is_nan());
    }
}
