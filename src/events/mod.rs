//! Support-phase recognition (Pronost & Dumont §5.2, Tables 1–2): heel strikes and toe offs per
//! foot, by several detectors, for four support-point sets, and their scoring against a reference.
//!
//! Methods (all on low-passed articular centres, times interpolated between frames):
//! - `speed`: a point's speed below 0.73 m/s starts a contact (heel strike), the toe-off point's
//!   speed rising above 0.39 m/s ends it (Table 2). On a treadmill, speeds are relative to the belt.
//! - `height`: the point's height, as a fraction of its range over the trial, falling below
//!   13.0 % (heel strike) or rising above 13.37 % (toe off) (Table 2).
//! - `config`: no threshold: heel strike at the local maximum of knee extension at the end of
//!   swing, toe off at the local maximum of ankle plantar-flexion (our reading of the paper's
//!   "local maxima of extension"; documented as such).
//! - `zeni`: Zeni et al. 2008, coordinate-based: heel strike at the maxima of the heel's forward
//!   position relative to the pelvis, toe off at the minima of the toe's.
//! - `oconnor`: O'Connor et al. 2007, foot velocity algorithm: heel strike at the minimum of the
//!   foot centre's vertical velocity (end of descent), toe off at its maximum (start of rise).
//! - `learned`: a classifier of foot contact on the foot's kinematics (`events::learned`, after
//!   Ikemoto et al. 2006), trained on visible plate contacts and lab events (`events::train`,
//!   `assets/events/`); its transitions are the heel strikes and toe offs.
//! - `forceplate`: vertical GRF above 20 N on a plate or a .mot foot series; plates are assigned
//!   to the foot whose centre is nearest the plate's COP.
//! - `visual`: hand labels (session file) or the file's own events.
//!
//! The support-point sets: heel and toe (heel strike by the heel, toe off by the toe), ankle and
//! toe, heel alone, ankle alone. The paper's choice for heel-and-toe skeletons is `speed`.

pub mod cycles;
pub mod learned;
pub mod score;
pub mod sources;
pub mod swings;
pub mod train;
pub mod tsp;

use glam::DVec3;
use serde::Serialize;

use crate::trial::{Event, GroundReaction, Side};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SupportSet {
    HeelToe,
    AnkleToe,
    Heel,
    Ankle,
}

impl SupportSet {
    pub fn parse(s: &str) -> Option<SupportSet> {
        match s {
            "heel-toe" => Some(SupportSet::HeelToe),
            "ankle-toe" => Some(SupportSet::AnkleToe),
            "heel" => Some(SupportSet::Heel),
            "ankle" => Some(SupportSet::Ankle),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            SupportSet::HeelToe => "heel-toe",
            SupportSet::AnkleToe => "ankle-toe",
            SupportSet::Heel => "heel",
            SupportSet::Ankle => "ankle",
        }
    }
    pub const ALL: [SupportSet; 4] = [
        SupportSet::HeelToe,
        SupportSet::AnkleToe,
        SupportSet::Heel,
        SupportSet::Ankle,
    ];
}

pub const METHODS: [&str; 8] = [
    "speed", "height", "config", "zeni", "oconnor", "running", "best", "learned",
];

/// Thresholds (Table 2 defaults).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Thresholds {
    pub height_heel_strike: f64,
    pub height_toe_off: f64,
    pub speed_heel_strike_m_s: f64,
    pub speed_toe_off_m_s: f64,
    pub force_n: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            height_heel_strike: 0.130,
            height_toe_off: 0.1337,
            speed_heel_strike_m_s: 0.73,
            speed_toe_off_m_s: 0.39,
            force_n: crate::io::forceplate::COP_THRESHOLD_N,
        }
    }
}

/// Heel strikes and toe offs of one foot, seconds on the file's clock.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct FootEvents {
    pub heel_strike: Vec<f64>,
    pub toe_off: Vec<f64>,
}

impl FootEvents {
    /// The frames (of `times`, sorted) from this foot's first event to its last, the last
    /// included: where its state is detected, not inferred. `None` without an event.
    pub fn detected_frames(&self, times: &[f64]) -> Option<std::ops::Range<usize>> {
        let all = || self.heel_strike.iter().chain(&self.toe_off).copied();
        let lo = all().fold(f64::INFINITY, f64::min);
        let hi = all().fold(f64::NEG_INFINITY, f64::max);
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        let frame = |t: f64| times.partition_point(|&x| x < t);
        Some(frame(lo)..frame(hi) + 1)
    }
}

#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Events {
    pub left: FootEvents,
    pub right: FootEvents,
}

impl Events {
    pub fn foot(&self, side: Side) -> &FootEvents {
        if side == Side::Left {
            &self.left
        } else {
            &self.right
        }
    }
    /// Heel strikes and toe offs of both feet.
    pub fn count(&self) -> usize {
        [&self.left, &self.right]
            .iter()
            .map(|f| f.heel_strike.len() + f.toe_off.len())
            .sum()
    }
    pub fn is_empty(&self) -> bool {
        self.count() == 0
    }
    fn foot_mut(&mut self, side: Side) -> &mut FootEvents {
        if side == Side::Left {
            &mut self.left
        } else {
            &mut self.right
        }
    }
}

/// One foot's trajectories (filtered centres) and angles.
#[derive(Clone, Debug, Default)]
pub struct Foot {
    pub heel: Vec<DVec3>,
    pub toe: Vec<DVec3>,
    pub ankle: Vec<DVec3>,
    pub knee_flexion_deg: Vec<f64>,
    pub ankle_dorsiflexion_deg: Vec<f64>,
}

/// What the detectors look at.
#[derive(Clone, Debug)]
pub struct Input {
    pub rate_hz: f64,
    pub first_time_s: f64,
    pub up: DVec3,
    pub pelvis: Vec<DVec3>,
    pub left: Foot,
    pub right: Foot,
}

/// Derived facts about the walk: progression direction, belt velocity, treadmill or not.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Walk {
    pub treadmill: bool,
    pub progression: [f64; 3],
    pub belt_velocity_m_s: [f64; 3],
    pub pelvis_speed_m_s: f64,
}

fn velocity(p: &[DVec3], rate: f64) -> Vec<DVec3> {
    let n = p.len();
    (0..n)
        .map(|i| {
            if n < 2 {
                return DVec3::NAN;
            }
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            (p[b] - p[a]) * rate / (b - a) as f64
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    let k = v.len() / 2;
    *v.select_nth_unstable_by(k, f64::total_cmp).1
}

impl Input {
    fn horizontal(&self, v: DVec3) -> DVec3 {
        v - self.up * v.dot(self.up)
    }
    pub fn time(&self, frame: f64) -> f64 {
        self.first_time_s + frame / self.rate_hz
    }
    /// The (fractional) frame of a time: [`Input::time`]'s inverse.
    pub fn frame_at(&self, t_s: f64) -> f64 {
        (t_s - self.first_time_s) * self.rate_hz
    }
    fn point(&self, side: Side, which: &str) -> &[DVec3] {
        let f = if side == Side::Left {
            &self.left
        } else {
            &self.right
        };
        match which {
            "heel" => &f.heel,
            "toe" => &f.toe,
            _ => &f.ankle,
        }
    }

    /// Progression and belt: the belt moves with the stance foot, i.e. the median horizontal
    /// velocity of the feet's bearing points (the lower of heel and toe) while they are on the
    /// ground (within 1 cm of the foot's own floor level; ≈ 0 overground). In running, where at many frames no
    /// foot is down, the lower heel would often be a swinging one.
    pub fn walk(&self) -> Walk {
        let n = self.left.heel.len();
        let mut stance = Vec::with_capacity(n);
        for f in [&self.left, &self.right] {
            let low: Vec<f64> = f
                .heel
                .iter()
                .zip(&f.toe)
                .map(|(h, t)| h.dot(self.up).min(t.dot(self.up)))
                .collect();
            let mut sorted: Vec<f64> = low.iter().copied().filter(|x| x.is_finite()).collect();
            if sorted.is_empty() {
                continue;
            }
            let k = sorted.len() / 20;
            let floor = *sorted.select_nth_unstable_by(k, f64::total_cmp).1;
            // The point that bears: the lower of heel and toe (the heel lifts and turns first).
            let (vh, vt) = (
                velocity(&f.heel, self.rate_hz),
                velocity(&f.toe, self.rate_hz),
            );
            for i in 0..n.min(low.len()) {
                let v = if f.heel[i].dot(self.up) <= f.toe[i].dot(self.up) {
                    vh[i]
                } else {
                    vt[i]
                };
                if low[i] < floor + 0.01 && v.is_finite() {
                    stance.push(self.horizontal(v));
                }
            }
        }
        if stance.is_empty() {
            let vl = velocity(&self.left.heel, self.rate_hz);
            let vr = velocity(&self.right.heel, self.rate_hz);
            for i in 0..n {
                let (hl, hr) = (
                    self.left.heel[i].dot(self.up),
                    self.right.heel[i].dot(self.up),
                );
                let v = if hl < hr { vl[i] } else { vr[i] };
                stance.push(self.horizontal(v));
            }
        }
        let belt = DVec3::new(
            median(stance.iter().map(|v| v.x).collect()),
            median(stance.iter().map(|v| v.y).collect()),
            median(stance.iter().map(|v| v.z).collect()),
        );
        // Over the time between the first and last frame that has a pelvis.
        let first = self.pelvis.iter().position(|p| p.is_finite());
        let last = self.pelvis.iter().rposition(|p| p.is_finite());
        let (pelvis_disp, duration) = match (first, last) {
            (Some(i), Some(j)) if j > i => (
                self.horizontal(self.pelvis[j] - self.pelvis[i]),
                (j - i) as f64 / self.rate_hz,
            ),
            _ => (DVec3::ZERO, 1.0),
        };
        let pelvis_speed = pelvis_disp.length() / duration.max(1e-9);
        let treadmill = pelvis_speed < 0.25 && belt.length() > 0.3;
        let progression = if treadmill { -belt } else { pelvis_disp }.normalize_or_zero();
        Walk {
            treadmill,
            progression: progression.to_array(),
            belt_velocity_m_s: if treadmill { belt.to_array() } else { [0.0; 3] },
            pelvis_speed_m_s: pelvis_speed,
        }
    }
}

/// The half-width of the window over which the pelvis's displacement gives the local direction
/// of travel, s: a stride.
pub const HEADING_HALF_WINDOW_S: f64 = 0.5;

/// How far the local direction of travel must turn from the trial's before it is used: cos 25°
/// (a straight walk's pelvis sways by less than 10°).
pub const HEADING_TURNED_COS: f64 = 0.906;

/// The direction of travel at each frame: where it has turned more than 25° from the trial's
/// `progression`, the pelvis's horizontal displacement over ±[`HEADING_HALF_WINDOW_S`] (a
/// curved path, a U-turn, walking back), else (standing, a
/// treadmill, the trial's ends unobserved) the trial's `progression`.
pub fn local_heading(input: &Input, progression: DVec3, treadmill: bool) -> Vec<DVec3> {
    let n = input.pelvis.len();
    let h = ((HEADING_HALF_WINDOW_S * input.rate_hz).round() as usize).max(1);
    if treadmill {
        return vec![progression; n];
    }
    (0..n)
        .map(|i| {
            // The window's observed frames, when they span half of it at least (beside an
            // unobserved stretch: the subject out of view, a gap between two walks).
            let (lo, hi) = (i.saturating_sub(h), (i + h).min(n.saturating_sub(1)));
            let seen = |k: &usize| input.pelvis[*k].is_finite();
            let (a, b) = match ((lo..=i).find(seen), (i..=hi).rev().find(seen)) {
                (Some(a), Some(b)) if b >= a + h => (a, b),
                _ => (lo, hi),
            };
            let d = input.horizontal(input.pelvis[b] - input.pelvis[a]);
            // At least a slow walk's worth of travel (0.2 m/s) over the window.
            if d.is_finite() && d.length() > 0.2 * (b - a) as f64 / input.rate_hz {
                let d = d.normalize();
                // A straight walk keeps the trial's direction: only where the path turns away
                // from it does the local one take over.
                if d.dot(progression) < HEADING_TURNED_COS {
                    d
                } else {
                    progression
                }
            } else {
                progression
            }
        })
        .collect()
}

/// Frames (fractional) where `x` crosses `thr` downward (`down`) or upward, the new state
/// lasting at least `hold` samples.
fn crossings(x: &[f64], thr: f64, down: bool, hold: usize) -> Vec<f64> {
    let mut out = Vec::new();
    let below = |v: f64| if down { v < thr } else { v > thr };
    for i in 1..x.len() {
        let (a, b) = (x[i - 1], x[i]);
        if !(a.is_finite() && b.is_finite()) || below(a) || !below(b) {
            continue;
        }
        let end = (i + hold).min(x.len());
        if !(i..end).all(|j| x[j].is_finite() && below(x[j])) {
            continue;
        }
        let start = i.saturating_sub(hold);
        if !(start..i).all(|j| x[j].is_finite() && !below(x[j])) {
            continue;
        }
        out.push((i - 1) as f64 + (thr - a) / (b - a));
    }
    out
}

/// Local extrema (maxima when `max`) with a minimum separation and prominence, refined to
/// sub-frame by a parabola through the three samples.
fn extrema(x: &[f64], max: bool, min_sep: usize, prominence: f64) -> Vec<f64> {
    let s = if max { 1.0 } else { -1.0 };
    let n = x.len();
    let mut peaks: Vec<(usize, f64)> = Vec::new();
    for i in 1..n.saturating_sub(1) {
        let (a, b, c) = (s * x[i - 1], s * x[i], s * x[i + 1]);
        if !(a.is_finite() && b.is_finite() && c.is_finite()) || b < a || b <= c {
            continue;
        }
        // Prominence against the lowest value within min_sep on each side; a side cut short by
        // the end of the signal (or a gap) only counts if it already shows the drop.
        let lo = i.saturating_sub(min_sep);
        let hi = (i + min_sep).min(n - 1);
        let side_min = |r: &mut dyn Iterator<Item = usize>| {
            r.map(|j| s * x[j])
                .filter(|v| v.is_finite())
                .fold(f64::INFINITY, f64::min)
        };
        let left = side_min(&mut (lo..i));
        let right = side_min(&mut (i + 1..=hi));
        let left_full = i >= min_sep && (lo..i).all(|j| x[j].is_finite());
        let right_full = i + min_sep < n && (i + 1..=hi).all(|j| x[j].is_finite());
        let drop_left = b - left >= prominence;
        let drop_right = b - right >= prominence;
        let ok = match (left_full, right_full) {
            (true, true) => drop_left && drop_right,
            (true, false) => drop_left && (drop_right || b - right >= 0.25 * prominence),
            (false, true) => drop_right && (drop_left || b - left >= 0.25 * prominence),
            (false, false) => drop_left || drop_right,
        };
        if !ok {
            continue;
        }
        if let Some(last) = peaks.last_mut() {
            if i - last.0 < min_sep {
                if b > last.1 {
                    *last = (i, b);
                }
                continue;
            }
        }
        peaks.push((i, b));
    }
    peaks
        .into_iter()
        .map(|(i, _)| {
            let (a, b, c) = (x[i - 1], x[i], x[i + 1]);
            let d = a - 2.0 * b + c;
            let off = if d.abs() > 1e-12 {
                0.5 * (a - c) / d
            } else {
                0.0
            };
            i as f64 + off.clamp(-0.5, 0.5)
        })
        .collect()
}

fn range(x: &[f64]) -> (f64, f64) {
    x.iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        })
}

/// Keeps events alternating heel strike / toe off (a repeated kind keeps its first).
fn alternate(e: &mut FootEvents) {
    let mut all: Vec<(f64, bool)> = e
        .heel_strike
        .iter()
        .map(|&t| (t, true))
        .chain(e.toe_off.iter().map(|&t| (t, false)))
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut kept: Vec<(f64, bool)> = Vec::new();
    for ev in all {
        if kept.last().is_some_and(|k| k.1 == ev.1) {
            continue;
        }
        kept.push(ev);
    }
    e.heel_strike = kept.iter().filter(|k| k.1).map(|k| k.0).collect();
    e.toe_off = kept.iter().filter(|k| !k.1).map(|k| k.0).collect();
}

fn points(support: SupportSet) -> (&'static str, &'static str) {
    match support {
        SupportSet::HeelToe => ("heel", "toe"),
        SupportSet::AnkleToe => ("ankle", "toe"),
        SupportSet::Heel => ("heel", "heel"),
        SupportSet::Ankle => ("ankle", "ankle"),
    }
}

/// Runs one kinematic method. `best` is today's best combination on the real trials we score
/// (see the closing figures in tests/events.rs): heel strikes by `speed`, toe offs by `zeni`.
pub fn detect(
    input: &Input,
    method: &str,
    support: SupportSet,
    thr: &Thresholds,
) -> Option<Events> {
    detect_with(input, &input.walk(), method, support, thr)
}

/// [`detect`] with the walk's facts already computed.
pub fn detect_with(
    input: &Input,
    walk: &Walk,
    method: &str,
    support: SupportSet,
    thr: &Thresholds,
) -> Option<Events> {
    detect_parts(input, walk, method, support, thr, (true, true))
}

/// The detector itself; `want` says which of (heel strikes, toe offs) to compute.
fn detect_parts(
    input: &Input,
    walk: &Walk,
    method: &str,
    support: SupportSet,
    thr: &Thresholds,
    want: (bool, bool),
) -> Option<Events> {
    if method == "learned" {
        // Its own points (heel or ankle, and toe): the support set does not apply.
        return learned::detect_shipped(input, walk);
    }
    if method == "best" {
        let speed = detect_parts(input, walk, "speed", support, thr, (true, false))?;
        let zeni = detect_parts(input, walk, "zeni", support, thr, (false, true))?;
        let mut out = Events {
            left: FootEvents {
                heel_strike: speed.left.heel_strike,
                toe_off: zeni.left.toe_off,
            },
            right: FootEvents {
                heel_strike: speed.right.heel_strike,
                toe_off: zeni.right.toe_off,
            },
        };
        alternate(&mut out.left);
        alternate(&mut out.right);
        return Some(out);
    }
    let (hs_point, to_point) = points(support);
    let mut out = Events::default();
    for side in [Side::Left, Side::Right] {
        let hs_p = input.point(side, hs_point);
        let to_p = input.point(side, to_point);
        let foot = if side == Side::Left {
            &input.left
        } else {
            &input.right
        };
        let (hs, to) = method_frames(input, walk, method, thr, want, (hs_p, to_p), foot)?;
        let f = out.foot_mut(side);
        f.heel_strike = hs.into_iter().map(|x| input.time(x)).collect();
        f.toe_off = to.into_iter().map(|x| input.time(x)).collect();
        if want == (true, true) {
            alternate(f);
        }
    }
    Some(out)
}

/// One foot's heel strikes and toe offs (fractional frames) by one kinematic method, from its
/// heel-strike and toe-off points (`hs_p`, `to_p`); `None` for an unknown method, or `config`
/// without joint angles.
fn method_frames(
    input: &Input,
    walk: &Walk,
    method: &str,
    thr: &Thresholds,
    want: (bool, bool),
    (hs_p, to_p): (&[DVec3], &[DVec3]),
    foot: &Foot,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let belt = DVec3::from_array(walk.belt_velocity_m_s);
    let rate = input.rate_hz;
    let hold = ((0.05 * rate).round() as usize).max(1);
    let sep = ((0.4 * rate).round() as usize).max(2);
    Some(match method {
        "speed" => {
            let sp = |p: &[DVec3]| -> Vec<f64> {
                velocity(p, rate)
                    .iter()
                    .map(|v| (*v - belt).length())
                    .collect()
            };
            (
                if want.0 {
                    crossings(&sp(hs_p), thr.speed_heel_strike_m_s, true, hold)
                } else {
                    Vec::new()
                },
                if want.1 {
                    crossings(&sp(to_p), thr.speed_toe_off_m_s, false, hold)
                } else {
                    Vec::new()
                },
            )
        }
        "height" => {
            let norm = |p: &[DVec3]| -> Vec<f64> {
                let h: Vec<f64> = p.iter().map(|q| q.dot(input.up)).collect();
                let (lo, hi) = range(&h);
                h.iter().map(|v| (v - lo) / (hi - lo).max(1e-9)).collect()
            };
            (
                crossings(&norm(hs_p), thr.height_heel_strike, true, hold),
                crossings(&norm(to_p), thr.height_toe_off, false, hold),
            )
        }
        "config" => {
            if foot.knee_flexion_deg.is_empty() {
                return None;
            }
            let (klo, khi) = range(&foot.knee_flexion_deg);
            let (alo, ahi) = range(&foot.ankle_dorsiflexion_deg);
            (
                extrema(&foot.knee_flexion_deg, false, sep, 0.3 * (khi - klo)),
                extrema(&foot.ankle_dorsiflexion_deg, false, sep, 0.3 * (ahi - alo)),
            )
        }
        "zeni" => zeni_frames(input, walk, want, (hs_p, to_p), sep),
        "oconnor" => {
            let centre: Vec<DVec3> = hs_p
                .iter()
                .zip(to_p)
                .map(|(a, b)| (*a + *b) / 2.0)
                .collect();
            let vz: Vec<f64> = velocity(&centre, rate)
                .iter()
                .map(|v| v.dot(input.up))
                .collect();
            let (lo, hi) = range(&vz);
            (
                extrema(&vz, false, sep, 0.3 * (hi - lo)),
                extrema(&vz, true, sep, 0.3 * (hi - lo)),
            )
        }
        "running" => running_frames(input, thr, want, (hs_p, to_p), (hold, sep)),
        _ => return None,
    })
}

/// Zeni et al.: heel strikes at the heel's most forward point from the pelvis along the local
/// heading, toe offs at the toe's most backward.
fn zeni_frames(
    input: &Input,
    walk: &Walk,
    want: (bool, bool),
    (hs_p, to_p): (&[DVec3], &[DVec3]),
    sep: usize,
) -> (Vec<f64>, Vec<f64>) {
    let prog = DVec3::from_array(walk.progression);
    let heading = local_heading(input, prog, walk.treadmill);
    let rel = |p: &[DVec3]| -> Vec<f64> {
        p.iter()
            .zip(&input.pelvis)
            .zip(&heading)
            .map(|((a, b), h)| (*a - *b).dot(*h))
            .collect()
    };
    let hs = if want.0 {
        let h = rel(hs_p);
        let (hl, hh) = range(&h);
        extrema(&h, true, sep, 0.3 * (hh - hl))
    } else {
        Vec::new()
    };
    let to = if want.1 {
        let t = rel(to_p);
        let (tl, th) = range(&t);
        extrema(&t, false, sep, 0.3 * (th - tl))
    } else {
        Vec::new()
    };
    (hs, to)
}

/// Fellin et al. 2010 (J Sci Med Sport 13:646): in running the footstrike is the heel's lowest
/// point after the swing; De Witt 2010 (J Biomech 43:3067): the toe off from the toe's vertical
/// position (here the height method's crossing of its Table-2 fraction of the toe's range).
fn running_frames(
    input: &Input,
    thr: &Thresholds,
    want: (bool, bool),
    (hs_p, to_p): (&[DVec3], &[DVec3]),
    (hold, sep): (usize, usize),
) -> (Vec<f64>, Vec<f64>) {
    let heel: Vec<f64> = hs_p.iter().map(|q| q.dot(input.up)).collect();
    let (lo, hi) = range(&heel);
    let toe: Vec<f64> = {
        let h: Vec<f64> = to_p.iter().map(|q| q.dot(input.up)).collect();
        let (a, b) = range(&h);
        h.iter().map(|v| (v - a) / (b - a).max(1e-9)).collect()
    };
    let hs = if want.0 {
        extrema(&heel, false, sep, 0.3 * (hi - lo))
    } else {
        Vec::new()
    };
    let to = if want.1 {
        crossings(&toe, thr.height_toe_off, false, hold)
    } else {
        Vec::new()
    };
    (hs, to)
}

/// The methods tried, in order, for a run (see [`detect_with_fallback`]).
pub const RUNNING_ORDER: &[&str] = &["running", "height", "zeni", "oconnor"];

/// Per foot, the events of the first method in `order` that finds both heel strikes and toe
/// offs on that foot (the methods fail differently: `speed` finds no heel strike in running).
/// The name says which method gave each foot's events.
pub fn detect_with_fallback(
    input: &Input,
    walk: &Walk,
    order: &[&str],
    support: SupportSet,
    thr: &Thresholds,
) -> (String, Events) {
    let found = |e: &Events, side: Side| {
        let f = e.foot(side);
        !f.heel_strike.is_empty() && !f.toe_off.is_empty()
    };
    // Each method only when the ones before it left a foot without events.
    let mut out = Events::default();
    let mut names: [Option<&str>; 2] = [None, None];
    for &m in order {
        if names.iter().all(Option::is_some) {
            break;
        }
        let Some(e) = detect_with(input, walk, m, support, thr) else {
            continue;
        };
        for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
            if names[k].is_none() && found(&e, side) {
                *out.foot_mut(side) = e.foot(side).clone();
                names[k] = Some(m);
            }
        }
    }
    let name = match names {
        [Some(a), Some(b)] if a == b => a.to_string(),
        [a, b] => format!(
            "{} (left), {} (right)",
            a.unwrap_or("none"),
            b.unwrap_or("none")
        ),
    };
    (name, out)
}

/// Every kinematic method of [`METHODS`], in that order, each with its own thresholds
/// (`thresholds(method)`); a method that gives nothing for this input is left out. The
/// command line's `events` and the window's detector panel both list the detectors this way.
pub fn detect_all(
    input: &Input,
    walk: &Walk,
    support: SupportSet,
    thresholds: impl Fn(&str) -> Thresholds,
) -> Vec<(&'static str, Events)> {
    METHODS
        .iter()
        .filter_map(|&m| detect_with(input, walk, m, support, &thresholds(m)).map(|e| (m, e)))
        .collect()
}

/// Force-plate contacts of a capture (its ground reactions, its own or its force file's:
/// [`crate::io::open_capture`]); `None` when it has none.
pub fn from_trial_forces(
    trial: &crate::trial::Trial,
    thr_n: f64,
    feet: Option<&Input>,
) -> Option<Events> {
    let g = &trial.ground_reactions;
    (!g.is_empty()).then(|| {
        from_force(
            g,
            &trial.force_plates,
            trial.vertical_axis.unit(),
            thr_n,
            feet,
        )
    })
}

/// The contacts of one force series: runs of samples above `thr` (finite) lasting `hold`
/// samples or more, where dips below `thr` shorter than `hold` (a noisy unloading crossing the
/// threshold several times) do not split a run. Each run's start and end, refined to sub-sample
/// by linear interpolation across the threshold; `None` where the run is on at the series'
/// start or still on at its end.
fn force_contacts(v: &[f64], thr: f64, hold: usize) -> Vec<(Option<f64>, Option<f64>)> {
    let mut runs: Vec<[usize; 2]> = Vec::new();
    for r in crate::kinematics::signal::runs(v.len(), |i| v[i].is_finite() && v[i] > thr) {
        match runs.last_mut() {
            Some(last) if r.start - last[1] < hold => last[1] = r.end,
            _ => runs.push([r.start, r.end]),
        }
    }
    let cross = |k: usize| {
        let (x, y) = (v[k - 1], v[k]);
        if x.is_finite() && y.is_finite() && x != y {
            (k - 1) as f64 + (thr - x) / (y - x)
        } else {
            k as f64
        }
    };
    runs.into_iter()
        .filter(|r| r[1] - r[0] >= hold)
        .map(|[a, b]| ((a > 0).then(|| cross(a)), (b < v.len()).then(|| cross(b))))
        .collect()
}

/// Contacts from ground reactions: vertical force above the threshold for at least 50 ms.
/// Series with a known foot keep it; others (force plates) go to the foot whose centre
/// (mean of heel and toe) is nearest the contact's COP ([`cop_distance_to_foot`]), unless it is
/// farther than [`FAR_FROM_EVERY_FOOT_M`].
///
/// Clean strikes only, where `plates` (the series' plates, in order) and the feet are known: a
/// plate's first load is the foot's heel strike only if the foot's rear point (heel, else
/// ankle) is over that plate then ([`ON_PLATE_MARGIN_M`]); else the foot came down beside it
/// (on the floor or another plate) and the plate saw it later, so that onset is left out. Its
/// last load is the foot's toe off only if the toe is over the plate then. An end whose point is
/// not seen is kept. The analysis' `--events forceplate` passes no plates: its stances are the
/// plates' contacts as they are.
pub fn from_force(
    series: &[GroundReaction],
    plates: &[crate::trial::ForcePlate],
    up: DVec3,
    thr_n: f64,
    feet: Option<&Input>,
) -> Events {
    let mut out = Events::default();
    for (k, g) in series.iter().enumerate() {
        let plate = plates.get(k).filter(|_| g.side.is_none());
        let v: Vec<f64> = g.force_n.iter().map(|f| f.dot(up)).collect();
        let hold = ((0.05 * g.rate_hz).round() as usize).max(1);
        for (on, off) in force_contacts(&v, thr_n, hold) {
            let Some(a) = on else {
                // A contact already on at the start ends with a toe off.
                if let (Some(b), Some(side)) = (off, g.side) {
                    out.foot_mut(side).toe_off.push(g.time_s(0) + b / g.rate_hz);
                }
                continue;
            };
            let side = g.side.or_else(|| {
                let feet = feet?;
                let end = off.unwrap_or(v.len() as f64 - 1.0);
                // Within the series whatever the onset's rounding (an empty range, never a panic).
                let last_sample = (end as usize).min(g.cop_m.len()).min(v.len());
                let samples = (a.ceil() as usize).min(last_sample)..last_sample;
                let last = feet.left.heel.len().saturating_sub(1);
                let dist = |f: &Foot| {
                    cop_distance_to_foot(
                        &g.cop_m[samples.clone()],
                        &v[samples.clone()],
                        |i| {
                            let t = g.time_s(samples.start + i);
                            let k = (feet.frame_at(t).round().max(0.0) as usize).min(last);
                            (f.heel[k] + f.toe[k]) / 2.0
                        },
                        up,
                    )
                };
                let (dl, dr) = (dist(&feet.left), dist(&feet.right));
                let side = nearer_foot(dl, dr)?;
                // A contact far from both feet is no foot's (a plate touched by something else).
                (dl.min(dr) <= FAR_FROM_EVERY_FOOT_M).then_some(side)
            });
            let Some(side) = side else { continue };
            let (t_on, t_off) = (
                g.time_s(0) + a / g.rate_hz,
                off.map(|b| g.time_s(0) + b / g.rate_hz),
            );
            let clean = |t: f64, end: FootEnd| match (plate, feet) {
                (Some(p), Some(feet)) => lands_on(p, feet, side, t, end, up),
                _ => true,
            };
            let f = out.foot_mut(side);
            if clean(t_on, FootEnd::Rear) {
                f.heel_strike.push(t_on);
            }
            if let Some(t) = t_off.filter(|&t| clean(t, FootEnd::Toe)) {
                f.toe_off.push(t);
            }
        }
    }
    for f in [&mut out.left, &mut out.right] {
        f.heel_strike.sort_by(f64::total_cmp);
        f.toe_off.sort_by(f64::total_cmp);
    }
    out
}

/// The end of a foot a plate's contact starts or ends on.
#[derive(Clone, Copy)]
enum FootEnd {
    /// The heel, else the ankle (a set without heels).
    Rear,
    Toe,
}

/// Whether the foot's `end` is over `plate` at time `t` (with [`ON_PLATE_MARGIN_M`]); a point
/// not seen then cannot say otherwise (true).
fn lands_on(
    plate: &crate::trial::ForcePlate,
    feet: &Input,
    side: Side,
    t: f64,
    end: FootEnd,
    up: DVec3,
) -> bool {
    let f = if side == Side::Left {
        &feet.left
    } else {
        &feet.right
    };
    let i = feet.frame_at(t).round().max(0.0) as usize;
    let at = |v: &[DVec3]| v.get(i).copied().filter(|q| q.is_finite());
    let point = match end {
        FootEnd::Rear => at(&f.heel).or_else(|| at(&f.ankle)),
        FootEnd::Toe => at(&f.toe),
    };
    point.is_none_or(|q| plate.covers(q, up, ON_PLATE_MARGIN_M))
}

/// A contact whose mean centre of pressure is farther than this from both feet's centres (heel
/// to toe) is no foot's, m: about a foot's length, twice the farthest a sole's point is from its
/// centre (set a priori, issue 26: gait-pig-nz's fp3, 0.43 m from the nearer foot, was given to
/// it and added to its stance). The plates' events and the analysis' plate contacts both use it.
pub const FAR_FROM_EVERY_FOOT_M: f64 = 0.25;

/// How far beyond a plate's edge a foot's point may be and still count as over it, m: the heel
/// and toe centres are markers on the shoe, a few centimetres from the sole's edge (set a
/// priori). The plates' clean strikes ([`from_force`]) and the analysis' feet partly off a plate
/// (`dynamics::contacts`) both use it.
pub const ON_PLATE_MARGIN_M: f64 = 0.03;

/// The foot whose centre is nearest (horizontally) to a centre of pressure; a foot whose
/// centre is unknown (NaN) cannot be it.
pub fn nearer_foot(left_m: f64, right_m: f64) -> Option<Side> {
    match (left_m.is_finite(), right_m.is_finite()) {
        (true, true) => Some(if left_m < right_m {
            Side::Left
        } else {
            Side::Right
        }),
        (true, false) => Some(Side::Left),
        (false, true) => Some(Side::Right),
        _ => None,
    }
}

/// How far a contact's centre of pressure is from a foot, m: the mean over the contact's samples,
/// weighted by the vertical force (`vertical_n`), of the horizontal distance from each sample's
/// COP (`cops`) to the foot's centre at the same time (`centre(i)` for sample `i`); NaN when no
/// sample has both. What [`FAR_FROM_EVERY_FOOT_M`] bounds and the nearer foot has least of.
/// Sample by sample, not from the contact's mean COP: on a treadmill the foot travels with the
/// belt (0.7 m in a running stance of Hamner's), and the mean COP was then 0.22–0.25 m from the
/// foot on average though under it at every instant (one right stance of that run went to no
/// foot).
pub fn cop_distance_to_foot(
    cops: &[DVec3],
    vertical_n: &[f64],
    centre: impl Fn(usize) -> DVec3,
    up: DVec3,
) -> f64 {
    let (mut sum, mut w) = (0.0, 0.0);
    for (i, (c, f)) in cops.iter().zip(vertical_n).enumerate() {
        let d = centre(i) - *c;
        let h = (d - up * d.dot(up)).length();
        if h.is_finite() && *f > 0.0 {
            sum += h * f;
            w += f;
        }
    }
    if w > 0.0 {
        sum / w
    } else {
        f64::NAN
    }
}

/// Hand labels (a session file's) as events, sorted.
pub fn from_session_labels(labels: &[crate::session::Label]) -> Events {
    use crate::session::{Foot as F, GaitEvent};
    let mut out = Events::default();
    for l in labels {
        let f = if l.side == F::Left {
            &mut out.left
        } else {
            &mut out.right
        };
        match l.event {
            GaitEvent::HeelStrike => f.heel_strike.push(l.time_s),
            GaitEvent::ToeOff => f.toe_off.push(l.time_s),
        }
    }
    for f in [&mut out.left, &mut out.right] {
        f.heel_strike.sort_by(f64::total_cmp);
        f.toe_off.sort_by(f64::total_cmp);
    }
    out
}

/// The file's own events (C3D "Foot Strike"/"Foot Off" with Left/Right contexts, or
/// LHS/RHS/LTO/RTO-style labels), classified as the session import does.
pub fn from_labels(events: &[Event]) -> Events {
    from_session_labels(&crate::session::labels_from_events(events).0)
}

/// The visual reference of a trial: its hand labels when it has any, else the file's own
/// heel-strike and toe-off events; `None` when there is neither.
pub fn visual_reference(hand: &[crate::session::Label], file_events: &[Event]) -> Option<Events> {
    let e = if hand.is_empty() {
        from_labels(file_events)
    } else {
        from_session_labels(hand)
    };
    (!e.is_empty()).then_some(e)
}

/// The detectors' input from a built model (its filtered centres and angles).
pub fn input_from_model(
    model: &crate::model::pipeline::Motion,
    trial: &crate::trial::Trial,
) -> Input {
    let c = &model.centres;
    let traj = |n: &str| {
        c.trajectory(n)
            .map_or_else(|| vec![DVec3::NAN; c.frames], <[DVec3]>::to_vec)
    };
    let foot = |s: &str, a: &crate::model::angles::SideAngles| Foot {
        heel: traj(&format!("{s}_heel")),
        toe: traj(&format!("{s}_toe")),
        ankle: traj(&format!("{s}_ankle")),
        knee_flexion_deg: a.knee_flexion_deg.clone(),
        ankle_dorsiflexion_deg: a.ankle_dorsiflexion_deg.clone(),
    };
    Input {
        rate_hz: trial.point_rate_hz,
        first_time_s: trial.first_frame_time_s,
        up: trial.vertical_axis.unit(),
        pelvis: traj("mid_hip"),
        left: foot("l", &model.angles.left),
        right: foot("r", &model.angles.right),
    }
}

/// The automatic choice for the skeleton's configuration (§5.2). The paper picks `speed` for
/// heel-and-toe skeletons; on our scored real trials `best` (speed heel strikes, Zeni toe offs)
/// is better, so it is chosen, with the heel–toe set when the skeleton has heels and toes, else
/// ankle and toe.
pub fn choose(input: &Input) -> (&'static str, SupportSet) {
    let has = |p: &[DVec3]| p.iter().any(|q| q.is_finite());
    if has(&input.left.heel)
        && has(&input.right.heel)
        && has(&input.left.toe)
        && has(&input.right.toe)
    {
        ("best", SupportSet::HeelToe)
    } else {
        ("best", SupportSet::AnkleToe)
    }
}

/// A scripted walk with known contacts, for tests and benchmarks: the pelvis moves forward at
/// 1.2 m/s (along x, z up); each foot stands still on the floor in stance and, in swing, moves
/// forward at a constant speed with a sine-shaped heel lift of 12 cm, stopping dead at heel strike.
/// Cycle 1.0 s, stance 0.6 s, the right foot half a cycle after the left. Returns the detector
/// input and the true events.
pub fn scripted_walk(duration_s: f64, rate_hz: f64) -> (Input, Events) {
    let n = (duration_s * rate_hz).round() as usize;
    let (cycle, stance, v) = (1.0, 0.6, 1.2);
    let swing = cycle - stance;
    let stride = v * cycle;
    let up = DVec3::Z;
    let mut truth = Events::default();
    let make = |phase0: f64, y: f64, foot_truth: &mut FootEvents| {
        let mut f = Foot::default();
        for i in 0..n {
            let t = i as f64 / rate_hz + phase0;
            let k = (t / cycle).floor();
            let s = t - k * cycle; // time since this cycle's heel strike
            let x0 = k * stride; // where the foot stands this cycle
            let (x, h) = if s < stance {
                (x0, 0.0)
            } else {
                let u = (s - stance) / swing;
                (x0 + stride * u, 0.12 * (std::f64::consts::PI * u).sin())
            };
            f.heel.push(DVec3::new(x, y, h + 0.02));
            f.toe.push(DVec3::new(x + 0.2, y, 0.02 + 0.5 * h));
            f.ankle.push(DVec3::new(x + 0.05, y, 0.08 + h));
        }
        let mut k = (phase0 / cycle).floor();
        loop {
            let hs = k * cycle - phase0;
            let to = hs + stance;
            if hs >= duration_s {
                break;
            }
            if hs > 0.0 {
                foot_truth.heel_strike.push(hs);
            }
            if to > 0.0 && to < duration_s {
                foot_truth.toe_off.push(to);
            }
            k += 1.0;
        }
        f
    };
    let left = make(0.3, 0.1, &mut truth.left);
    let right = make(0.8, -0.1, &mut truth.right);
    let pelvis = (0..n)
        .map(|i| DVec3::new(v * (i as f64 / rate_hz + 0.3) - 0.2, 0.0, 0.95))
        .collect();
    let input = Input {
        rate_hz,
        first_time_s: 0.0,
        up,
        pelvis,
        left,
        right,
    };
    (input, truth)
}

#[cfg(test)]
mod tests {
    use super::force_contacts;

    /// A contact whose unloading crosses the threshold several times (noise on a slow descent)
    /// is one contact with its end found: the old crossing rule, which wanted the hold on both
    /// sides of one crossing, found no end (gait-pig-nz's fp2), and the contact's foot was then
    /// judged at the middle of the contact and the end of the trial.
    #[test]
    fn a_noisy_unloading_ends_one_contact() {
        let thr = 20.0;
        let mut v = vec![0.0; 50];
        v.extend((0..200).map(|_| 600.0));
        // The descent: 24, 18, 22, 17, 21, 15, … about the threshold, then the floor's noise.
        v.extend([24.0, 18.0, 22.0, 17.0, 21.0, 15.0, 19.5, 12.0]);
        v.extend((0..100).map(|k| if k % 2 == 0 { 4.0 } else { -1.0 }));
        let c = force_contacts(&v, thr, 20);
        assert_eq!(c.len(), 1, "{c:?}");
        let (on, off) = c[0];
        assert!((on.unwrap() - 49.0).abs() < 1.0, "{on:?}");
        let off = off.unwrap();
        assert!((254.0..255.0).contains(&off), "{off}");
        // A dip shorter than the hold joins the runs; a run shorter than the hold is none.
        let mut w = vec![0.0; 10];
        w.extend((0..30).map(|_| 100.0));
        w.extend((0..5).map(|_| 0.0));
        w.extend((0..30).map(|_| 100.0));
        w.extend((0..40).map(|_| 0.0));
        w.extend((0..5).map(|_| 100.0));
        w.extend((0..10).map(|_| 0.0));
        assert_eq!(force_contacts(&w, thr, 20).len(), 1);
        // A contact on at the start, or still on at the end, has no heel strike, or no toe off.
        let x: Vec<f64> = (0..100).map(|k| if k < 40 { 500.0 } else { 0.0 }).collect();
        assert_eq!(force_contacts(&x, thr, 20)[0].0, None);
        let y: Vec<f64> = (0..100)
            .map(|k| if k >= 60 { 500.0 } else { 0.0 })
            .collect();
        assert_eq!(force_contacts(&y, thr, 20)[0].1, None);
    }
}
