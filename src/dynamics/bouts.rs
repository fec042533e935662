//! Bouts: a trial split into what the body does, from the kinematics and the events — standing,
//! walking, running, turning, or unobserved — each with its first and last frame.
//!
//! How, per frame:
//! - *unobserved* where the hips are not tracked;
//! - *standing* where the pelvis moves over the ground (a treadmill's belt added) slower than
//!   [`STANDING_M_S`] over ±[`WINDOW_S`];
//! - *turning* where its direction of travel turns faster than [`TURN_RAD_S`] (a U-turn of a
//!   walk: 180° within 1–2 s; a straight walk's pelvis sways by a few degrees per second);
//! - else *walking* or *running* by the events over ±[`WINDOW_S`]: both feet down at more frames
//!   than both up is walking, the other way running (the trial's gait where the events say
//!   neither, before a foot's first event or after its last, or where a foot has no contact in
//!   the whole trial).
//!
//! Runs shorter than [`MIN_BOUT_S`] join the bout before them (a transition). The literature's
//! shapes of a straight, steady gait judge only the stances inside that gait's bouts.

use glam::DVec3;
use serde::Serialize;

use super::gait::GaitKind;
use super::Contacts;
use crate::model::pipeline::Motion;

/// Half the window over which speed, direction and the events' state are read, s.
pub const WINDOW_S: f64 = 0.5;
/// The pelvis's speed below which the body stands, m/s (the gait recogniser's standing speed).
pub const STANDING_M_S: f64 = 0.15;
/// The direction of travel's rate of turn above which the body turns, rad/s (45°/s).
pub const TURN_RAD_S: f64 = std::f64::consts::FRAC_PI_4;
/// The shortest bout, s.
pub const MIN_BOUT_S: f64 = 0.3;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BoutKind {
    Standing,
    Walking,
    Running,
    Turning,
    Unobserved,
}

impl BoutKind {
    pub fn name(self) -> &'static str {
        match self {
            BoutKind::Standing => "standing",
            BoutKind::Walking => "walking",
            BoutKind::Running => "running",
            BoutKind::Turning => "turning",
            BoutKind::Unobserved => "unobserved",
        }
    }
}

/// One bout: frames `[first, last]` (inclusive) and their times.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bout {
    pub kind: BoutKind,
    pub frames: [usize; 2],
    pub start_s: f64,
    pub end_s: f64,
}

/// The bouts of a motion (see the module documentation). `belt_m_s`: a treadmill's belt
/// velocity (zero overground); `gait`: the trial's gait, for the frames the events do not tell;
/// `detected`: the frames between each foot's first and last events (outside, the feet's state
/// is inferred, not detected).
#[allow(clippy::too_many_arguments)]
pub fn bouts(
    model: &Motion,
    contacts: &Contacts,
    times: &[f64],
    rate_hz: f64,
    up: DVec3,
    belt_m_s: DVec3,
    gait: GaitKind,
    detected: std::ops::Range<usize>,
) -> Vec<Bout> {
    let n = times.len();
    let c = &model.centres;
    let pelvis: Vec<DVec3> = match (c.trajectory("l_hip"), c.trajectory("r_hip")) {
        (Some(l), Some(r)) => l.iter().zip(r).map(|(a, b)| (*a + *b) / 2.0).collect(),
        _ => vec![DVec3::NAN; n],
    };
    let h = ((WINDOW_S * rate_hz).round() as usize).max(1);
    let flat = |v: DVec3| v - up * v.dot(up);
    // Velocity over the ground (the belt's added on a treadmill) over ±h frames, or over the
    // tracked frames of that window when they span half of it at least.
    let velocity = |i: usize| -> DVec3 {
        let (lo, hi) = (i.saturating_sub(h), (i + h).min(n.saturating_sub(1)));
        let a = (lo..=i).find(|&k| pelvis[k].is_finite());
        let b = (i..=hi).rev().find(|&k| pelvis[k].is_finite());
        let (Some(a), Some(b)) = (a, b) else {
            return DVec3::NAN;
        };
        if b <= a || b - a < h {
            return DVec3::NAN;
        }
        let dt = (b - a) as f64 / rate_hz;
        flat(pelvis[b] - pelvis[a]) / dt - flat(belt_m_s)
    };
    // A foot with no contact in the whole trial (a one-sided set, a foot never found): the
    // events do not tell walking from running.
    let both_feet =
        contacts.left.iter().any(Option::is_some) && contacts.right.iter().any(Option::is_some);
    let kind_at: Vec<BoutKind> = (0..n)
        .map(|i| {
            if !pelvis[i].is_finite() {
                return BoutKind::Unobserved;
            }
            let v = velocity(i);
            if !v.is_finite() {
                return BoutKind::Unobserved;
            }
            if v.length() < STANDING_M_S {
                return BoutKind::Standing;
            }
            // The turn of the direction of travel from half a window before to half after.
            let (a, b) = (i.saturating_sub(h / 2), (i + h / 2).min(n - 1));
            let (va, vb) = (velocity(a), velocity(b));
            if b > a && va.length() >= STANDING_M_S && vb.length() >= STANDING_M_S {
                let angle = va.normalize().dot(vb.normalize()).clamp(-1.0, 1.0).acos();
                if angle / ((b - a) as f64 / rate_hz) > TURN_RAD_S {
                    return BoutKind::Turning;
                }
            }
            if !both_feet || !detected.contains(&i) {
                return if gait == GaitKind::Running {
                    BoutKind::Running
                } else {
                    BoutKind::Walking
                };
            }
            let (lo, hi) = (i.saturating_sub(h), (i + h + 1).min(n));
            let (mut down, mut off) = (0usize, 0usize);
            for k in lo..hi {
                match (contacts.left.get(k), contacts.right.get(k)) {
                    (Some(Some(_)), Some(Some(_))) => down += 1,
                    (Some(None), Some(None)) => off += 1,
                    _ => {}
                }
            }
            match (down > off, off > down, gait) {
                (true, _, _) => BoutKind::Walking,
                (_, true, _) => BoutKind::Running,
                (_, _, GaitKind::Running) => BoutKind::Running,
                _ => BoutKind::Walking,
            }
        })
        .collect();
    let mut runs: Vec<(BoutKind, usize, usize)> = Vec::new();
    for (i, &k) in kind_at.iter().enumerate() {
        match runs.last_mut() {
            Some(r) if r.0 == k => r.2 = i,
            _ => runs.push((k, i, i)),
        }
    }
    // Short runs join the bout before them (the first joins the next).
    let min = ((MIN_BOUT_S * rate_hz).round() as usize).max(1);
    let mut merged: Vec<(BoutKind, usize, usize)> = Vec::new();
    for r in runs {
        match merged.last_mut() {
            Some(m) if m.0 == r.0 || r.2 + 1 - r.1 < min => m.2 = r.2,
            Some(m) if m.2 + 1 - m.1 < min => *m = (r.0, m.1, r.2),
            _ => merged.push(r),
        }
    }
    merged
        .into_iter()
        .map(|(kind, a, b)| Bout {
            kind,
            frames: [a, b],
            start_s: times[a],
            end_s: times[b],
        })
        .collect()
}

/// The bouts as one line: "walking 0.00–3.20 s, turning 3.20–4.10 s, …".
pub fn describe(bouts: &[Bout]) -> String {
    bouts
        .iter()
        .map(|b| format!("{} {:.2}–{:.2} s", b.kind.name(), b.start_s, b.end_s))
        .collect::<Vec<_>>()
        .join(", ")
}
