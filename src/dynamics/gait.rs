//! What kind of motion a trial is, from the motion alone (so that adapted motions, which have no
//! plates, are recognised the same way): walking, running, standing, or something else.
//!
//! How: a foot is *up* when both its heel and its toe centres are above their own floor levels
//! (a low percentile of each point's height over the trial: markers sit at different heights on
//! the shoe) by more than [`UP_LEG`] of the leg's length (hip to ankle; 2.2 cm for a 0.9 m leg, so
//! that a scaled motion is recognised as its original). Walking has double support and never
//! both feet up; running has flight phases (both feet up) and no double support. A trial whose
//! pelvis and feet hardly move is standing.
//!
//! A point's floor is at most the other foot's same point's plus that height (a short clip where
//! a foot never lands: its low percentile is a swing height).
//!
//! The two thresholds (2.5 % of the leg, 5 % of the frames) were read off subject01's treadmill
//! walk and Hamner's treadmill run (in-sample for those two); the corpus walks from other labs
//! are out-of-sample for it (the survey reports the gait of each).

use glam::DVec3;
use serde::Serialize;

use crate::model::pipeline::Motion;

/// Height above its floor level at which a foot is up, as a share of the leg's length.
pub const UP_LEG: f64 = 0.025;
/// The share of frames with both feet up (or both down) that tells running from walking.
pub const PHASE_SHARE: f64 = 0.05;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum GaitKind {
    Walking,
    Running,
    Standing,
    /// Not a gait the checks know (a jump, a trial too short, feet not tracked).
    Other,
}

impl GaitKind {
    pub fn name(self) -> &'static str {
        match self {
            GaitKind::Walking => "walking",
            GaitKind::Running => "running",
            GaitKind::Standing => "standing",
            GaitKind::Other => "other",
        }
    }
}

/// The recognised gait and the evidence.
#[derive(Clone, Debug, Serialize)]
pub struct Gait {
    pub kind: GaitKind,
    /// Share of frames with both feet up (flight).
    pub flight_share: f64,
    /// Share of frames with both feet down (double support).
    pub double_support_share: f64,
    /// Horizontal speed of the pelvis over the ground (relative to a treadmill's belt), m/s.
    pub speed_m_s: f64,
    /// [`energy_phase`]'s correlation (negative: walking's exchange; positive: running's).
    pub energy_phase_r: Option<f64>,
    pub why: String,
}

/// The mean leg length (hip to knee to ankle, both sides), m; 0.9 m when the legs are unknown.
pub fn leg_length_m(model: &Motion) -> f64 {
    let c = &model.centres;
    let legs: Vec<f64> = ["r", "l"]
        .iter()
        .filter_map(|s| {
            let h = c.trajectory(&format!("{s}_hip"))?;
            let k = c.trajectory(&format!("{s}_knee"))?;
            let a = c.trajectory(&format!("{s}_ankle"))?;
            Some(
                crate::model::body::mean_distance(h, k)? + crate::model::body::mean_distance(k, a)?,
            )
        })
        .collect();
    if legs.is_empty() {
        0.9
    } else {
        legs.iter().sum::<f64>() / legs.len() as f64
    }
}

pub use crate::kinematics::signal::percentile;

/// Recognises the gait of a model's motion. `speed_m_s` is the walking speed (pelvis over the
/// ground, or the belt's on a treadmill), `belt_m_s` the treadmill belt's velocity (zero over
/// ground). The feet's heights give the gait; where they name walking or running and the
/// pelvis' [`energy_phase`] is decisive (|r| ≥ [`ENERGY_PHASE_R`]) and names the other, the
/// phase decides: feet whose markers or joints do not show their clearance (an inertial suit's
/// flat feet) mislead the heights, not the body.
pub fn recognise(model: &Motion, up: DVec3, speed_m_s: f64, belt_m_s: DVec3, rate_hz: f64) -> Gait {
    let by_heights = recognise_by_heights(model, up, speed_m_s);
    let r = energy_phase(model, up, belt_m_s, rate_hz);
    let by_energy = r.and_then(|r| {
        if r <= -ENERGY_PHASE_R {
            Some(GaitKind::Walking)
        } else if r >= ENERGY_PHASE_R {
            Some(GaitKind::Running)
        } else {
            None
        }
    });
    let gait = Gait {
        energy_phase_r: r,
        ..by_heights
    };
    // The phase tells a pendulum from a spring; whether the motion is a gait at all (steady,
    // cyclic, on level ground) is for the heights and the events to say.
    let named = matches!(gait.kind, GaitKind::Walking | GaitKind::Running);
    match by_energy {
        Some(kind) if named && gait.kind != kind => Gait {
            kind,
            why: format!(
                "{}; the pelvis' height and speed {} (r = {:+.2}, Cavagna's energy phase): {}",
                gait.why,
                if kind == GaitKind::Walking {
                    "exchange, as a pendulum's"
                } else {
                    "rise and fall together, as a spring's"
                },
                r.unwrap_or(f64::NAN),
                kind.name()
            ),
            ..gait
        },
        _ => gait,
    }
}

/// The correlation beyond which [`energy_phase`] tells the gait: the sign tells pendulum from
/// spring (Cavagna's, a priori); the size, a quarter of the height's variance explained by the
/// speed, is a round bound chosen after the corpus was measured (in-sample: straight walks
/// −0.21 to −0.96, runs +0.43 to +0.88, walks that turn or stop −0.27 to +0.31).
pub const ENERGY_PHASE_R: f64 = 0.5;

fn recognise_by_heights(model: &Motion, up: DVec3, speed_m_s: f64) -> Gait {
    let c = &model.centres;
    let up_m = UP_LEG * leg_length_m(model);
    // Each foot's clearance: the lower of its heel's and toe's heights above their own floors
    // (a low percentile of each point's height). A point's floor is at most the other foot's
    // same point's plus `up_m`: in a clip where a foot never lands (a short run: one stance of
    // the other foot), its own low percentile is a swing height, not the floor.
    let level = |s: &str, p: &str| -> Option<Vec<f64>> {
        Some(
            c.trajectory(&format!("{s}_{p}"))?
                .iter()
                .map(|x| x.dot(up))
                .collect(),
        )
    };
    let points = |s: &str| Some((level(s, "heel")?, level(s, "toe")?));
    let (Some((lh, lt)), Some((rh, rt))) = (points("l"), points("r")) else {
        return Gait {
            kind: GaitKind::Other,
            flight_share: f64::NAN,
            double_support_share: f64::NAN,
            speed_m_s,
            energy_phase_r: None,
            why: "the feet are not tracked".into(),
        };
    };
    let floor = |own: &[f64], other: &[f64]| {
        let (a, b) = (
            percentile(own.to_vec(), 0.05),
            percentile(other.to_vec(), 0.05),
        );
        if b.is_finite() {
            a.min(b + up_m)
        } else {
            a
        }
    };
    let clearance = |h: &[f64], t: &[f64], oh: &[f64], ot: &[f64]| -> Vec<f64> {
        let (hf, tf) = (floor(h, oh), floor(t, ot));
        h.iter().zip(t).map(|(h, t)| (h - hf).min(t - tf)).collect()
    };
    let (l, r) = (clearance(&lh, &lt, &rh, &rt), clearance(&rh, &rt, &lh, &lt));
    let (mut up_both, mut down_both, mut n) = (0usize, 0usize, 0usize);
    let mut moving = 0.0f64;
    for (&a, &b) in l.iter().zip(&r) {
        if !(a.is_finite() && b.is_finite()) {
            continue;
        }
        n += 1;
        moving = moving.max(a).max(b);
        match (a > up_m, b > up_m) {
            (true, true) => up_both += 1,
            (false, false) => down_both += 1,
            _ => {}
        }
    }
    let (flight, double) = if n > 0 {
        (up_both as f64 / n as f64, down_both as f64 / n as f64)
    } else {
        (f64::NAN, f64::NAN)
    };
    let why_shares = format!(
        "both feet up {:.0} % of the frames, both down {:.0} %",
        flight * 100.0,
        double * 100.0
    );
    let kind = if n < 10 {
        GaitKind::Other
    } else if speed_m_s < 0.15 && moving < 2.5 * up_m {
        GaitKind::Standing
    } else if flight > PHASE_SHARE && double < PHASE_SHARE {
        GaitKind::Running
    } else if double > PHASE_SHARE && flight < PHASE_SHARE {
        GaitKind::Walking
    } else {
        GaitKind::Other
    };
    let why = match kind {
        GaitKind::Other if n < 10 => "fewer than 10 frames with both feet tracked".into(),
        GaitKind::Standing => format!(
            "speed {speed_m_s:.2} m/s and the feet rise at most {:.0} mm",
            moving * 1000.0
        ),
        GaitKind::Other => format!("neither walking nor running: {why_shares}"),
        _ => why_shares,
    };
    Gait {
        kind,
        flight_share: flight,
        double_support_share: double,
        speed_m_s,
        energy_phase_r: None,
        why,
    }
}

/// The largest share of the frames a foot's stances may fill for its events to tell the gait.
pub const MAX_WALKING_STANCE_SHARE: f64 = 0.75;

/// The gait agreed with the events: a motion the feet's heights call neither walking nor running
/// (a floor that is not level, a foot's markers high on the shoe) is walking when its events put
/// both feet down at more than [`PHASE_SHARE`] of the frames between their first and last events
/// and both up at fewer, running the other way round, unless a foot's stances fill more than
/// [`MAX_WALKING_STANCE_SHARE`] of those frames (events no walk has). A gait the heights named
/// and the events name the other way, which the energy phase did not decide, is `Other`. `left` and `right` are the events' foot
/// states per frame (`Some` down), `span` the frames where both feet's states are detected.
pub fn agreed_with_events(
    gait: Gait,
    left: &[Option<f64>],
    right: &[Option<f64>],
    span: std::ops::Range<usize>,
) -> Gait {
    if !gait.flight_share.is_finite() || matches!(gait.kind, GaitKind::Standing) {
        return gait;
    }
    let frames = span.len();
    if frames < 10 || left.len() < span.end || right.len() < span.end {
        return gait;
    }
    let (mut both_down, mut both_up) = (0usize, 0usize);
    for (l, r) in left[span.clone()].iter().zip(&right[span.clone()]) {
        match (l, r) {
            (Some(_), Some(_)) => both_down += 1,
            (None, None) => both_up += 1,
            _ => {}
        }
    }
    let (down, up) = (
        both_down as f64 / frames as f64,
        both_up as f64 / frames as f64,
    );
    // Events whose stances fill more of the cycle than any walk's (Perry's 60 % with the events'
    // timing error: the walking checks' own 75 %) do not tell the gait.
    let stance = |c: &[Option<f64>]| {
        c[span.clone()].iter().filter(|x| x.is_some()).count() as f64 / frames as f64
    };
    if stance(left).max(stance(right)) > MAX_WALKING_STANCE_SHARE {
        return gait;
    }
    let kind = if down > PHASE_SHARE && up < PHASE_SHARE {
        GaitKind::Walking
    } else if up > PHASE_SHARE && down < PHASE_SHARE {
        GaitKind::Running
    } else {
        return gait;
    };
    if gait.kind != GaitKind::Other {
        // The heights named a gait: kept where the events agree or the body's energy phase
        // decided it; where the events name the other one, the gait is not known.
        let decided = gait
            .energy_phase_r
            .is_some_and(|r| r.abs() >= ENERGY_PHASE_R);
        if kind == gait.kind || decided {
            return gait;
        }
        return Gait {
            kind: GaitKind::Other,
            why: format!(
                "{}; but the events put both feet down at {:.0} % of the frames between them and both up at {:.0} %: {}, and the pelvis' energy phase does not tell",
                gait.why,
                down * 100.0,
                up * 100.0,
                kind.name()
            ),
            ..gait
        };
    }
    Gait {
        kind,
        why: format!(
            "{}; the events put both feet down at {:.0} % of the frames between them and both up at {:.0} %: {}",
            gait.why,
            down * 100.0,
            up * 100.0,
            kind.name()
        ),
        ..gait
    }
}

/// Cavagna's energy phase: the correlation over the trial between the pelvis' height and its
/// horizontal speed (relative to `belt_m_s`), each less its centred moving average over
/// [`PHASE_WINDOW_S`]. Walking exchanges the two (a pendulum: highest and slowest at
/// mid-stance), r < 0; running stores and returns both in the tendons (a spring: lowest and
/// slowest at mid-stance), r > 0 (Cavagna, Heglund & Taylor 1977). `None` under two windows
/// of frames, or one with the pelvis tracked.
pub fn energy_phase(model: &Motion, up: DVec3, belt_m_s: DVec3, rate_hz: f64) -> Option<f64> {
    let c = &model.centres;
    let (r, l) = (c.trajectory("r_hip")?, c.trajectory("l_hip")?);
    let p: Vec<DVec3> = r.iter().zip(l).map(|(a, b)| (*a + *b) * 0.5).collect();
    let n = p.len();
    let w = (PHASE_WINDOW_S * rate_hz).round() as usize;
    if w < 4 || n < 2 * w {
        return None;
    }
    let h: Vec<f64> = p.iter().map(|x| x.dot(up)).collect();
    let s: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let v = (p[b] - p[a]) * rate_hz / (b - a).max(1) as f64 - belt_m_s;
            (v - up * v.dot(up)).length()
        })
        .collect();
    phase_of(&h, &s, w)
}

/// The correlation of `h` and `s`, each less its centred moving average over `w` frames (frames
/// without a full window or not finite left out); `None` under `w` frames left.
fn phase_of(h: &[f64], s: &[f64], w: usize) -> Option<f64> {
    let n = h.len().min(s.len());
    let detrend = |x: &[f64]| -> Vec<f64> {
        // Prefix sums of the finite values and of their count: each window's mean in O(1).
        let (mut sum, mut count) = (vec![0.0; n + 1], vec![0usize; n + 1]);
        for i in 0..n {
            let ok = x[i].is_finite();
            sum[i + 1] = sum[i] + if ok { x[i] } else { 0.0 };
            count[i + 1] = count[i] + usize::from(ok);
        }
        (0..n)
            .map(|i| {
                if i < w / 2 || i + w / 2 >= n {
                    return f64::NAN;
                }
                let (a, b) = (i - w / 2, i + w / 2 + 1);
                let k = count[b] - count[a];
                if k < w / 2 {
                    return f64::NAN;
                }
                x[i] - (sum[b] - sum[a]) / k as f64
            })
            .collect()
    };
    let (hd, sd) = (detrend(h), detrend(s));
    let pairs: Vec<(f64, f64)> = hd
        .iter()
        .zip(&sd)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (*a, *b))
        .collect();
    if pairs.len() < w {
        return None;
    }
    let (sxy, sxx, syy) = pairs.iter().fold((0.0, 0.0, 0.0), |(xy, xx, yy), (x, y)| {
        (xy + x * y, xx + x * x, yy + y * y)
    });
    let r = sxy / (sxx * syy).sqrt();
    r.is_finite().then_some(r)
}

/// The window of [`energy_phase`]'s moving averages: a stride of a slow walk.
pub const PHASE_WINDOW_S: f64 = 0.8;

#[cfg(test)]
mod tests {
    use super::*;

    fn unlabelled() -> Gait {
        Gait {
            kind: GaitKind::Other,
            flight_share: 0.5,
            double_support_share: 0.2,
            speed_m_s: 1.2,
            energy_phase_r: None,
            why: "neither walking nor running".into(),
        }
    }

    /// Foot states of a cycle of `period` frames, down over `[from, from + stance)`.
    fn foot(n: usize, period: usize, from: usize, stance: usize) -> Vec<Option<f64>> {
        (0..n)
            .map(|i| ((i + period - from) % period < stance).then_some(0.5))
            .collect()
    }

    /// A pendulum (highest when slowest) is negative, a spring (lowest when slowest) positive,
    /// whatever the trend of the speed; too short a series, or one not a number, has none.
    #[test]
    fn the_energy_phase_tells_a_pendulum_from_a_spring() {
        let (rate, f) = (100.0, 1.8);
        let t: Vec<f64> = (0..400).map(|i| i as f64 / rate).collect();
        let wave: Vec<f64> = t
            .iter()
            .map(|t| (std::f64::consts::TAU * f * t).cos())
            .collect();
        let h: Vec<f64> = wave.iter().map(|c| 0.95 + 0.02 * c).collect();
        let speeding = |sign: f64| -> Vec<f64> {
            t.iter()
                .zip(&wave)
                .map(|(t, c)| 1.0 + 0.2 * t + sign * 0.1 * c)
                .collect()
        };
        let w = (PHASE_WINDOW_S * rate) as usize;
        let pendulum = phase_of(&h, &speeding(-1.0), w).unwrap();
        let spring = phase_of(&h, &speeding(1.0), w).unwrap();
        assert!(pendulum < -0.99, "{pendulum}");
        assert!(spring > 0.99, "{spring}");
        assert_eq!(phase_of(&h[..w / 2], &speeding(1.0)[..w / 2], w), None);
        assert_eq!(phase_of(&[f64::NAN; 400], &speeding(1.0), w), None);
    }

    #[test]
    fn the_events_label_what_the_heights_cannot() {
        let n = 400;
        // A walk: stance 60 % of a 100-frame cycle, the feet half a cycle apart.
        let (l, r) = (foot(n, 100, 0, 60), foot(n, 100, 50, 60));
        assert_eq!(
            agreed_with_events(unlabelled(), &l, &r, 0..n).kind,
            GaitKind::Walking
        );
        // A run: stance 35 %.
        let (l, r) = (foot(n, 100, 0, 35), foot(n, 100, 50, 35));
        assert_eq!(
            agreed_with_events(unlabelled(), &l, &r, 0..n).kind,
            GaitKind::Running
        );
        // Stances of 85 % of the cycle: no walk has them; the label stays.
        let (l, r) = (foot(n, 100, 0, 85), foot(n, 100, 50, 85));
        assert_eq!(
            agreed_with_events(unlabelled(), &l, &r, 0..n).kind,
            GaitKind::Other
        );
        // A label the heights gave is kept where the events agree, or where the energy phase
        // decided it; against the events, undecided, it is not known.
        let walk = Gait {
            kind: GaitKind::Walking,
            ..unlabelled()
        };
        let (wl, wr) = (foot(n, 100, 0, 60), foot(n, 100, 50, 60));
        assert_eq!(
            agreed_with_events(walk.clone(), &wl, &wr, 0..n).kind,
            GaitKind::Walking
        );
        let (l, r) = (foot(n, 100, 0, 35), foot(n, 100, 50, 35));
        let against = agreed_with_events(walk.clone(), &l, &r, 0..n);
        assert_eq!(against.kind, GaitKind::Other, "{}", against.why);
        let decided = Gait {
            energy_phase_r: Some(-0.8),
            ..walk
        };
        assert_eq!(
            agreed_with_events(decided, &l, &r, 0..n).kind,
            GaitKind::Walking
        );
        // Too few frames, or spans past the states: unchanged, no panic.
        assert_eq!(
            agreed_with_events(unlabelled(), &l, &r, 0..5).kind,
            GaitKind::Other
        );
        assert_eq!(
            agreed_with_events(unlabelled(), &l, &r, 0..n + 50).kind,
            GaitKind::Other
        );
    }
}
