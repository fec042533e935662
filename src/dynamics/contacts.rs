//! Contacts, not plates: which foot each force-plate contact belongs to, and which of a foot's
//! stances the plates measure completely.
//!
//! How it works:
//! - A *plate contact* is a run of a ground-reaction series (a force plate, or one foot's
//!   columns of an OpenSim `.mot`) whose vertical force stays above the contact threshold
//!   ([`crate::io::forceplate::COP_THRESHOLD_N`]) for at least 50 ms.
//! - Each plate contact goes to one foot: the foot the series names (a `.mot` record), else the
//!   foot whose centre (mean of heel and toe) is nearest, horizontally, to the contact's mean
//!   centre of pressure. A plate trodden by one foot and then the other (without leaving it
//!   unloaded between) is split where its centre of pressure passes from nearer one foot to
//!   nearer the other, among the feet the events put down ([`MIN_PART_S`] per part at least).
//! - A foot's *stance* is a run of frames where the kinematic events (heel strike → toe off)
//!   put it on the ground. A stance is *measured* when, away from its first and last 0.1 s (the
//!   detectors' timing error), the plate contacts assigned to that foot carry it at every frame,
//!   and no plate it stands on also carries the other foot at the same time. A foot that
//!   straddles two plates is measured by their sum. A stance partly on the floor beside the
//!   plates, over a plate that reads nothing all trial (refused by the reader, or never loaded:
//!   dead), or on a `.mot` record that shows nothing while the foot is down, is not measured
//!   and is not scored. Each stance names the series that carry it and the share of its middle
//!   frames they carry.
//! - The frames a figure counts are the frames of measured stances (and of the plate contacts
//!   that make them, which the events may have missed by a few frames); swing frames are never
//!   counted.

use glam::DVec3;
use serde::Serialize;

use crate::dynamics::Contacts;
use crate::io::forceplate::COP_THRESHOLD_N;
use crate::model::pipeline::Motion;
use crate::session::{self, PlateAssignment, PlateChoice};
use crate::trial::{ForcePlate, GroundReaction, Side};

/// How long a plate must carry more than the threshold to be a contact, s.
pub const MIN_CONTACT_S: f64 = 0.05;
pub use crate::events::{FAR_FROM_EVERY_FOOT_M, ON_PLATE_MARGIN_M};
/// A stance's ends not required to be on the plates (the events' timing error), s.
pub const STANCE_EDGE_S: f64 = 0.1;

/// One contact of one series.
#[derive(Clone, Debug, Serialize)]
pub struct PlateContact {
    /// The series' name (`fp1`, `ground_force` …).
    pub series: String,
    pub start_s: f64,
    pub end_s: f64,
    /// The foot the contact is given (`None`: no foot could be found, or the user declared it
    /// invalid).
    pub side: Option<Side>,
    /// Why this foot: "the record's foot" or the distances of both feet to the COP (and the
    /// user's choice, when there is one).
    pub why: String,
    pub peak_vertical_n: f64,
    /// The foot found automatically, whatever the user chose.
    pub auto_side: Option<Side>,
    /// The user's choice for this contact (the session's `plates`), when there is one.
    pub choice: Option<PlateChoice>,
}

/// One stance of one foot, and whether the plates measure it.
#[derive(Clone, Debug, Serialize)]
pub struct Stance {
    pub side: Side,
    /// First and last frame (inclusive).
    pub frames: [usize; 2],
    pub measured: bool,
    /// Why not, when not.
    pub why: Option<String>,
    /// The series (plates, `.mot` records) that carry this foot during the stance's middle
    /// frames (a stance over two plates names both).
    pub plates: Vec<String>,
    /// The share of the stance's middle frames that its plates carry, 0–1 (NaN when the
    /// stance has no middle frames inside the trial's trimmed ends).
    pub carried_share: f64,
}

/// Measured ground reactions per foot at the frames, with what they cover.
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
    /// Frames where this foot's ground reaction is measured completely (the frames of its
    /// measured stances and of the plate contacts that make them): the frames GRF figures
    /// count.
    #[serde(skip)]
    pub left_covered: Vec<bool>,
    #[serde(skip)]
    pub right_covered: Vec<bool>,
    pub contacts: Vec<PlateContact>,
    pub stances: Vec<Stance>,
}

impl FeetGrf {
    pub fn covered(&self, side: Side) -> &[bool] {
        if side == Side::Left {
            &self.left_covered
        } else {
            &self.right_covered
        }
    }
    /// Whether the plates measure completely the stance of `side` in its gait cycle `t0_s` to
    /// `t1_s` (a heel strike of that foot to its next), at frame times `time_s`: the cycle holds
    /// a stance of that foot (one reaching more than [`STANCE_EDGE_S`], the events' timing
    /// error, inside it), and every such stance is [`Stance::measured`] (its plates carry it
    /// and no other foot). Its swing needs no plate: the foot carries no force there. What
    /// the bottom-up moments of that leg need over the whole cycle.
    pub fn cycle_stance_measured(&self, side: Side, time_s: &[f64], t0_s: f64, t1_s: f64) -> bool {
        let at = |k: usize| time_s.get(k).copied().unwrap_or(f64::NAN);
        let mut inside = self
            .stances
            .iter()
            .filter(|s| s.side == side)
            .filter(|s| {
                at(s.frames[0]) < t1_s - STANCE_EDGE_S && at(s.frames[1]) > t0_s + STANCE_EDGE_S
            })
            .peekable();
        inside.peek().is_some() && inside.all(|s| s.measured)
    }

    /// Whether every foot that the events put on the ground at frame `i` is measured there
    /// (frames with no foot down count as measured: the plates read zero and so does the body's
    /// support).
    pub fn all_measured(&self, contacts: &Contacts, i: usize) -> bool {
        (contacts.left[i].is_none() || self.left_covered[i])
            && (contacts.right[i].is_none() || self.right_covered[i])
    }
}

/// Runs of samples above `thr` lasting at least `min_len` samples: `[start, end)`.
fn runs_above(v: &[f64], thr: f64, min_len: usize) -> Vec<[usize; 2]> {
    crate::kinematics::signal::runs(v.len(), |i| v[i] > thr)
        .into_iter()
        .filter(|r| r.len() >= min_len)
        .map(|r| [r.start, r.end])
        .collect()
}

/// A foot's centre (mean of heel and toe) at frame `i`.
fn foot_centre(model: &Motion, side: Side, i: usize) -> DVec3 {
    let s = if side == Side::Left { "l" } else { "r" };
    match (
        model.centres.get(i, &format!("{s}_heel")),
        model.centres.get(i, &format!("{s}_toe")),
    ) {
        (Some(h), Some(t)) => (h + t) / 2.0,
        _ => DVec3::NAN,
    }
}

fn horizontal(v: DVec3, up: DVec3) -> DVec3 {
    v - up * v.dot(up)
}

/// The frame-rate force, COP and free moment of a series at frame time `t` (the mean over the
/// samples in the frame's window, counting only samples `lo..hi` of the series: a contact split
/// between the feet gives each part its own samples, and the parts add up to the whole); `None`
/// outside the series.
fn at_frame_within(
    g: &GroundReaction,
    t: f64,
    rate_hz: f64,
    lo: usize,
    hi: usize,
) -> Option<(DVec3, DVec3, f64)> {
    let a = ((t - 0.5 / rate_hz - g.first_time_s) * g.rate_hz)
        .ceil()
        .max(0.0) as usize;
    let b = ((((t + 0.5 / rate_hz - g.first_time_s) * g.rate_hz)
        .floor()
        .max(-1.0))
        + 1.0) as usize;
    let b = b.min(g.len());
    if a >= b {
        return None;
    }
    let k = (b - a) as f64;
    let (a, b) = (a.max(lo), b.min(hi));
    if a >= b {
        return Some((DVec3::ZERO, DVec3::NAN, 0.0));
    }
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
    let free = g.free_moment_nm[a..b]
        .iter()
        .filter(|v| v.is_finite())
        .sum::<f64>()
        / k;
    Some((f, cop, free))
}

/// How long each foot's part of a contact split between the feet must last, s: longer than the
/// events' timing error, so that a heel strike detected a few frames late does not split a
/// contact.
pub const MIN_PART_S: f64 = 0.1;

/// The parts of one plate contact (samples `[a, b)` of the series), each trodden by one foot:
/// where the plate changes foot (the left foot, then the right, on one plate), the contact is
/// split where its centre of pressure passes from nearer one foot to nearer the other. At each
/// frame the feet compared are those the events put down (both when neither is); parts shorter
/// than [`MIN_PART_S`] join their neighbour. One part (`None` for the split's note) when the
/// plate carries one foot, when the series names its foot, or when the feet are not tracked.
#[allow(clippy::too_many_arguments)]
fn split_by_foot(
    g: &GroundReaction,
    [a, b]: [usize; 2],
    times: &[f64],
    rate_hz: f64,
    model: &Motion,
    up: DVec3,
    contacts: &Contacts,
    frame_of: &dyn Fn(f64) -> usize,
) -> Vec<(usize, usize, Option<String>)> {
    let whole = vec![(a, b, None)];
    if g.side.is_some() {
        return whole;
    }
    let (f0, f1) = (frame_of(g.time_s(a)), frame_of(g.time_s(b - 1)));
    // The nearer foot per frame (None: unknown).
    let mut near: Vec<(usize, Option<Side>)> = Vec::new();
    for (i, &t) in times.iter().enumerate().take(f1 + 1).skip(f0) {
        let cop = at_frame_within(g, t, rate_hz, a, b).map_or(DVec3::NAN, |x| x.1);
        let down = [contacts.left[i].is_some(), contacts.right[i].is_some()];
        let cands: Vec<Side> = [Side::Left, Side::Right]
            .into_iter()
            .filter(|&s| down[side_index(s)] || down == [false, false])
            .collect();
        let best = cands
            .into_iter()
            .map(|s| (s, horizontal(foot_centre(model, s, i) - cop, up).length()))
            .filter(|(_, d)| d.is_finite())
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .map(|x| x.0);
        near.push((i, best));
    }
    // Runs of one foot; unknown frames join the run before them (or after, at the start).
    let mut parts: Vec<(usize, usize, Side)> = Vec::new();
    for &(i, s) in &near {
        match (parts.last_mut(), s) {
            (Some(p), Some(s)) if p.2 == s => p.1 = i,
            (Some(p), None) => p.1 = i,
            (_, Some(s)) => parts.push((i, i, s)),
            (None, None) => {}
        }
    }
    let min_frames = (MIN_PART_S * rate_hz).round() as usize;
    // Short parts join the previous one (a short first part takes the next one's foot).
    let mut merged: Vec<(usize, usize, Side)> = Vec::new();
    for p in parts {
        match merged.last_mut() {
            Some(m) if p.1 - p.0 + 1 < min_frames || m.2 == p.2 => m.1 = p.1,
            Some(m) if m.1 - m.0 + 1 < min_frames => *m = (m.0, p.1, p.2),
            _ => merged.push(p),
        }
    }
    if merged.len() < 2 {
        return whole;
    }
    // The samples where each part starts: the first sample of its first frame's window.
    let sample_at = |i: usize| {
        let t = times[i] - 0.5 / rate_hz;
        (((t - g.first_time_s) * g.rate_hz).ceil().max(0.0) as usize).clamp(a, b)
    };
    let mut out = Vec::new();
    for (j, p) in merged.iter().enumerate() {
        let sa = if j == 0 { a } else { sample_at(p.0) };
        let sb = merged.get(j + 1).map_or(b, |q| sample_at(q.0));
        if sb > sa {
            let side = if p.2 == Side::Left { "left" } else { "right" };
            out.push((
                sa,
                sb,
                Some(format!(
                    "part {} of {} of one contact: the plate changes foot, the COP nearest the {side} foot from {:.3} s to {:.3} s",
                    j + 1,
                    merged.len(),
                    g.time_s(sa),
                    g.time_s(sb - 1)
                )),
            ));
        }
    }
    if out.len() < 2 {
        return whole;
    }
    out
}

/// Per foot (`[left, right]`) and frame, what the plate contacts assigned to it give: carried by
/// an assigned contact, on a plate also under the other foot, the vertical force's weights and
/// weighted COPs, and the series that carry it.
struct PerFoot {
    carried: [Vec<bool>; 2],
    shared: [Vec<bool>; 2],
    wsum: [Vec<f64>; 2],
    cop_acc: [Vec<DVec3>; 2],
    carriers: [Vec<Vec<usize>>; 2],
}

impl PerFoot {
    fn new(n: usize) -> PerFoot {
        PerFoot {
            carried: [vec![false; n], vec![false; n]],
            shared: [vec![false; n], vec![false; n]],
            wsum: [vec![0.0; n], vec![0.0; n]],
            cop_acc: [vec![DVec3::ZERO; n], vec![DVec3::ZERO; n]],
            carriers: [vec![Vec::new(); n], vec![Vec::new(); n]],
        }
    }
}

/// The foot a plate contact belongs to: the record's own, else the foot whose centre is nearest
/// its COP over samples `a..b` ([`crate::events::cop_distance_to_foot`], each sample against
/// the frame `frame_of` its time falls in), with why.
fn contact_side(
    g: &GroundReaction,
    (a, b): (usize, usize),
    frame_of: &dyn Fn(f64) -> usize,
    model: &Motion,
    up: DVec3,
) -> (Option<Side>, String) {
    if let Some(s) = g.side {
        return (Some(s), "the record's foot".to_string());
    }
    let vertical: Vec<f64> = g.force_n[a..b].iter().map(|f| f.dot(up)).collect();
    // Each foot's centre once per frame the contact spans, read per sample by its frame.
    let (f0, f1) = (frame_of(g.time_s(a)), frame_of(g.time_s(b - 1)));
    let dist = |s: Side| {
        let centres: Vec<DVec3> = (f0..=f1).map(|i| foot_centre(model, s, i)).collect();
        crate::events::cop_distance_to_foot(
            &g.cop_m[a..b],
            &vertical,
            |i| centres[frame_of(g.time_s(a + i)).clamp(f0, f1) - f0],
            up,
        )
    };
    let (dl, dr) = (dist(Side::Left), dist(Side::Right));
    let side = crate::events::nearer_foot(dl, dr);
    let mut why = format!(
        "COP {} m from the left foot, {} m from the right",
        fmt_m(dl),
        fmt_m(dr)
    );
    // No sole reaches that far from its foot's centre: the load is no foot's (the other foot's
    // toe brushing the plate's edge, a foot whose markers are lost): given to none.
    let nearest = dl.min(dr);
    if side.is_some() && nearest > FAR_FROM_EVERY_FOOT_M {
        why += &format!(
            "; no foot within {FAR_FROM_EVERY_FOOT_M} m of it (a foot's length): given to no foot"
        );
        return (None, why);
    }
    (side, why)
}

/// Whether the whole foot is on the plates at mid-contact (heel and toe over plate `k`'s top or
/// over another plate that measures, 30 mm of margin for markers on the shoe): what is off when
/// it is half on the floor beside it, or over a plate that reads nothing (`dead`).
#[allow(clippy::too_many_arguments)]
fn partly_off(
    p: &ForcePlate,
    k: usize,
    plates: &[ForcePlate],
    series: &[GroundReaction],
    dead: &[bool],
    side: Side,
    (f0, f1): (usize, usize),
    model: &Motion,
    up: DVec3,
) -> Option<String> {
    let (m0, m1) = (f0 + (f1 - f0) / 3, f0 + 2 * (f1 - f0) / 3);
    let sl = if side == Side::Left { "l" } else { "r" };
    let mean = |c: &str| {
        let t = model.centres.trajectory(&format!("{sl}_{c}"))?;
        let v: Vec<DVec3> = t[m0..=m1]
            .iter()
            .copied()
            .filter(|p| p.is_finite())
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<DVec3>() / v.len() as f64)
    };
    let off: Vec<String> = ["heel", "toe"]
        .into_iter()
        .filter_map(|c| {
            let q = mean(c)?;
            if p.covers(q, up, ON_PLATE_MARGIN_M) {
                return None;
            }
            let other = plates
                .iter()
                .enumerate()
                .find(|&(j, o)| j != k && j < series.len() && o.covers(q, up, ON_PLATE_MARGIN_M));
            match other {
                Some((j, _)) if !dead[j] => None,
                Some((j, _)) => Some(format!(
                    "the {c} over {}, which reads nothing (refused, or never loaded)",
                    series[j].name
                )),
                None => Some(format!("the {c} beside the plates, partly on the floor")),
            }
        })
        .collect();
    (!off.is_empty()).then(|| off.join(" and "))
}

/// One assigned contact of series `k` (samples `a..b`, frames `f0..=f1`) added to its foot's
/// force, free moment and COP weights, and to what carries the foot.
struct Assigned<'a> {
    g: &'a GroundReaction,
    k: usize,
    samples: (usize, usize),
    frames: (usize, usize),
    split: bool,
    side: Side,
    plate: Option<&'a ForcePlate>,
    measured: bool,
}

#[allow(clippy::too_many_arguments)]
fn add_contact(
    c: &Assigned<'_>,
    out: &mut FeetGrf,
    acc: &mut PerFoot,
    times: &[f64],
    rate_hz: f64,
    model: &Motion,
    up: DVec3,
    contacts: &Contacts,
) {
    let (g, k, s) = (c.g, c.k, side_index(c.side));
    let (lo, hi) = if c.split { c.samples } else { (0, g.len()) };
    let frames = times
        .iter()
        .enumerate()
        .take(c.frames.1 + 1)
        .skip(c.frames.0);
    for (i, &t) in frames {
        let Some((f, cop, free)) = at_frame_within(g, t, rate_hz, lo, hi) else {
            continue;
        };
        let feet = if s == 0 {
            (&mut out.left, &mut out.left_free)
        } else {
            (&mut out.right, &mut out.right_free)
        };
        feet.0[i] += f;
        feet.1[i] += free;
        let wv = f.dot(up).max(0.0);
        if cop.is_finite() && wv > 0.0 {
            acc.cop_acc[s][i] += cop * wv;
            acc.wsum[s][i] += wv;
        }
        if wv > COP_THRESHOLD_N && c.measured {
            acc.carried[s][i] = true;
            if !acc.carriers[s][i].contains(&k) {
                acc.carriers[s][i].push(k);
            }
        }
        // The other foot on this same plate while it is down: the plate carries both.
        let other = 1 - s;
        let other_side = if other == 0 { Side::Left } else { Side::Right };
        let down = if other == 0 {
            contacts.left[i].is_some()
        } else {
            contacts.right[i].is_some()
        };
        if let Some(p) = c.plate {
            if down && p.covers(foot_centre(model, other_side, i), up, 0.0) {
                acc.shared[s][i] = true;
            }
        }
    }
}

/// The measured ground reactions of each foot at the frame times, from `series` (plates in the
/// order of `plates`, or `.mot` records), with the contacts' assignment and the stances' coverage
/// (see the module documentation). `contacts` are the kinematic events' foot states; `choices`
/// the feet the user gave contacts (a contact declared invalid goes to no foot, so that no stance
/// over it counts as measured).
#[allow(clippy::too_many_arguments)]
pub fn measured_per_foot(
    series: &[GroundReaction],
    plates: &[ForcePlate],
    times: &[f64],
    rate_hz: f64,
    model: &Motion,
    up: DVec3,
    contacts: &Contacts,
    choices: &[PlateAssignment],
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
        contacts: Vec::new(),
        stances: Vec::new(),
    };
    let frame_of = |t: f64| -> usize {
        let f = ((t - times.first().copied().unwrap_or(0.0)) * rate_hz).round();
        (f.max(0.0) as usize).min(n.saturating_sub(1))
    };
    let mut acc = PerFoot::new(n);
    // Plates that read nothing all trial (refused by the reader, or never above the contact
    // threshold): a foot over one of them is not measured, whatever the other plates read.
    let dead: Vec<bool> = series
        .iter()
        .map(|g| !g.force_n.iter().any(|f| f.dot(up) > COP_THRESHOLD_N))
        .collect();
    for (k, g) in series.iter().enumerate() {
        if g.is_empty() || n == 0 {
            continue;
        }
        let v: Vec<f64> = g.force_n.iter().map(|f| f.dot(up)).collect();
        let min_len = ((MIN_CONTACT_S * g.rate_hz).round() as usize).max(1);
        let plate = plates.get(k).filter(|_| g.side.is_none());
        for run in runs_above(&v, COP_THRESHOLD_N, min_len) {
            for (a, b, split) in
                split_by_foot(g, run, times, rate_hz, model, up, contacts, &frame_of)
            {
                let (t0, t1) = (g.time_s(a), g.time_s(b - 1));
                let frames = (frame_of(t0), frame_of(t1));
                let peak = v[a..b].iter().copied().fold(0.0, f64::max);
                let (auto_side, mut why) = contact_side(g, (a, b), &frame_of, model, up);
                if let Some(sp) = &split {
                    why = format!("{sp}; {why}");
                }
                let choice = session::plate_choice(choices, &g.name, t0, t1);
                let side = match choice {
                    Some(c) => {
                        why = format!("set by hand: {}; found: {why}", c.name());
                        c.side()
                    }
                    None => auto_side,
                };
                out.contacts.push(PlateContact {
                    series: g.name.clone(),
                    start_s: t0,
                    end_s: t1,
                    side,
                    why,
                    peak_vertical_n: peak,
                    auto_side,
                    choice,
                });
                let Some(side) = side else { continue };
                let off = plate
                    .and_then(|p| partly_off(p, k, plates, series, &dead, side, frames, model, up));
                if let Some(off) = &off {
                    if let Some(c) = out.contacts.last_mut() {
                        c.why += &format!("; {off} at mid-contact: not measured");
                    }
                }
                let assigned = Assigned {
                    g,
                    k,
                    samples: (a, b),
                    frames,
                    split: split.is_some(),
                    side,
                    plate,
                    measured: off.is_none(),
                };
                add_contact(
                    &assigned, &mut out, &mut acc, times, rate_hz, model, up, contacts,
                );
            }
        }
    }
    for s in 0..2 {
        let cop = if s == 0 {
            &mut out.left_cop
        } else {
            &mut out.right_cop
        };
        for (i, cop) in cop.iter_mut().enumerate().take(n) {
            if acc.wsum[s][i] > 0.0 {
                *cop = acc.cop_acc[s][i] / acc.wsum[s][i];
            }
        }
    }
    out.stances = stances(&acc, series, contacts, n, rate_hz);
    cover_measured(&mut out, &acc.carried, n, rate_hz);
    out
}

/// Frames within [`super::TRIM_S`] of the trial's ends never count (the low-pass's and the
/// derivatives' edges).
fn inside_trim(n: usize, rate_hz: f64) -> impl Fn(usize) -> bool {
    let trim = (super::TRIM_S * rate_hz).round() as usize;
    move |k: usize| k >= trim && k + trim < n
}

/// Each foot's stances (runs of frames down) and their coverage by the plates.
fn stances(
    acc: &PerFoot,
    series: &[GroundReaction],
    contacts: &Contacts,
    n: usize,
    rate_hz: f64,
) -> Vec<Stance> {
    let edge = (STANCE_EDGE_S * rate_hz).round() as usize;
    let inside = inside_trim(n, rate_hz);
    let (carried, shared, carriers) = (&acc.carried, &acc.shared, &acc.carriers);
    let mut out = Vec::new();
    for side in [Side::Left, Side::Right] {
        let s = side_index(side);
        let down: Vec<bool> = if s == 0 {
            contacts.left.iter().map(Option::is_some).collect()
        } else {
            contacts.right.iter().map(Option::is_some).collect()
        };
        let mut i = 0;
        while i < n {
            if !down[i] {
                i += 1;
                continue;
            }
            let a = i;
            while i < n && down[i] {
                i += 1;
            }
            let b = i - 1;
            // A stance cut by the trial's end is judged on what the trial holds of it.
            let ia = if a == 0 { 0 } else { a + edge };
            let ib = if b == n - 1 {
                b
            } else {
                b.saturating_sub(edge)
            };
            let interior: Vec<usize> = (ia..=ib.max(ia)).filter(|&k| inside(k)).collect();
            let why = if interior.is_empty() {
                Some("it lies within the trial's trimmed ends".to_string())
            } else if interior.iter().any(|&k| !carried[s][k]) {
                let missing = interior.iter().filter(|&&k| !carried[s][k]).count();
                Some(format!(
                    "{missing} of its {} middle frames are on no plate",
                    interior.len()
                ))
            } else if (a..=b).any(|k| shared[s][k]) {
                Some("its plate also carries the other foot".to_string())
            } else {
                None
            };
            let mut names: Vec<usize> = interior
                .iter()
                .flat_map(|&k| carriers[s][k].iter().copied())
                .collect();
            names.sort_unstable();
            names.dedup();
            let carried_share = if interior.is_empty() {
                f64::NAN
            } else {
                interior.iter().filter(|&&k| carried[s][k]).count() as f64 / interior.len() as f64
            };
            out.push(Stance {
                side,
                frames: [a, b],
                measured: why.is_none(),
                why,
                plates: names.into_iter().map(|k| series[k].name.clone()).collect(),
                carried_share,
            });
        }
    }
    out
}

/// The frames that count: measured stances, widened to the plate contacts that carry them.
fn cover_measured(out: &mut FeetGrf, carried: &[Vec<bool>; 2], n: usize, rate_hz: f64) {
    let inside = inside_trim(n, rate_hz);
    for st in out.stances.iter().filter(|s| s.measured) {
        let s = side_index(st.side);
        let mut a = st.frames[0];
        let mut b = st.frames[1];
        while a > 0 && carried[s][a - 1] {
            a -= 1;
        }
        while b + 1 < n && carried[s][b + 1] {
            b += 1;
        }
        let cov = if s == 0 {
            &mut out.left_covered
        } else {
            &mut out.right_covered
        };
        for (k, c) in cov.iter_mut().enumerate().take(b + 1).skip(a) {
            *c = inside(k);
        }
    }
}

fn side_index(side: Side) -> usize {
    if side == Side::Left {
        0
    } else {
        1
    }
}

fn fmt_m(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        "unknown".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stance(side: Side, frames: [usize; 2], measured: bool) -> Stance {
        Stance {
            side,
            frames,
            measured,
            why: None,
            plates: Vec::new(),
            carried_share: 1.0,
        }
    }

    /// At 100 Hz: a cycle 1.0–2.0 s of the left foot is measured when its stance (1.0–1.6 s)
    /// is, not when it is not or when no stance of that foot reaches inside it; a stance that
    /// only touches its ends (within the events' timing error) is not its, and the right
    /// foot's stances are not the left's.
    #[test]
    fn a_cycle_is_measured_when_its_stances_are() {
        let time: Vec<f64> = (0..400).map(|i| i as f64 / 100.0).collect();
        let mut feet = FeetGrf {
            stances: vec![
                stance(Side::Left, [100, 160], true),
                // The next stance, from the cycle's last heel strike: not the cycle's.
                stance(Side::Left, [195, 260], false),
                stance(Side::Right, [150, 210], false),
            ],
            ..Default::default()
        };
        assert!(feet.cycle_stance_measured(Side::Left, &time, 1.0, 2.0));
        assert!(!feet.cycle_stance_measured(Side::Left, &time, 2.0, 3.0));
        assert!(
            !feet.cycle_stance_measured(Side::Right, &time, 2.2, 3.2),
            "no stance"
        );
        feet.stances[0].measured = false;
        assert!(!feet.cycle_stance_measured(Side::Left, &time, 1.0, 2.0));
    }
}
