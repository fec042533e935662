//! Contacts, not plates: which foot each force-plate contact belongs to, and which of a foot's
//! stances the plates measure completely.
//!
//! How it works:
//! - A *plate contact* is a run of a ground-reaction series (a force plate, or one foot's
//!   columns of an OpenSim `.mot`) whose vertical force stays above the contact threshold
//!   ([`crate::io::forceplate::COP_THRESHOLD_N`]) for at least 50 ms.
//! - Each plate contact goes to one foot *as a whole*: the foot the series names (a `.mot`
//!   record), else the foot whose centre (mean of heel and toe) is nearest, horizontally, to the
//!   contact's mean centre of pressure over the contact. A contact is never split between feet.
//! - A foot's *stance* is a run of frames where the kinematic events (heel strike → toe off)
//!   put it on the ground. A stance is *measured* when, away from its first and last 0.1 s (the
//!   detectors' timing error), the plate contacts assigned to that foot carry it at every frame,
//!   and no plate it stands on also carries the other foot at the same time. A contact that
//!   straddles two plates is their sum. A stance partly on the floor beside the plates, or on a
//!   `.mot` record that shows nothing while the foot is down, is not measured and is not scored.
//! - The frames a figure counts are the frames of measured stances (and of the plate contacts
//!   that make them, which the events may have missed by a few frames); swing frames are never
//!   counted.

use glam::DVec3;
use serde::Serialize;

use crate::dynamics::Contacts;
use crate::io::forceplate::COP_THRESHOLD_N;
use crate::model::pipeline::Model;
use crate::trial::{ForcePlate, GroundReaction, Side};

/// How long a plate must carry more than the threshold to be a contact, s.
pub const MIN_CONTACT_S: f64 = 0.05;
/// A stance's ends not required to be on the plates (the events' timing error), s.
pub const STANCE_EDGE_S: f64 = 0.1;

/// One contact of one series.
#[derive(Clone, Debug, Serialize)]
pub struct PlateContact {
    /// The series' name (`fp1`, `ground_force` …).
    pub series: String,
    pub start_s: f64,
    pub end_s: f64,
    pub side: Option<Side>,
    /// Why this foot: "the record's foot" or the distances of both feet to the mean COP.
    pub why: String,
    pub peak_vertical_n: f64,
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
    let mut out = Vec::new();
    let mut i = 0;
    while i < v.len() {
        if v[i] > thr {
            let a = i;
            while i < v.len() && v[i] > thr {
                i += 1;
            }
            if i - a >= min_len {
                out.push([a, i]);
            }
        } else {
            i += 1;
        }
    }
    out
}

/// A foot's centre (mean of heel and toe) at frame `i`.
fn foot_centre(model: &Model, side: Side, i: usize) -> DVec3 {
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

/// Whether a horizontal point lies over a plate's top (its corners, with `margin_m`).
pub fn over_plate(plate: &ForcePlate, p: DVec3, up: DVec3, margin_m: f64) -> bool {
    let c = &plate.corners_m;
    let centre = plate.centre_m();
    let x = horizontal(c[0] - c[1], up);
    let y = horizontal(c[0] - c[3], up);
    let (hx, hy) = (x.length() / 2.0, y.length() / 2.0);
    let (Some(ux), Some(uy)) = (x.try_normalize(), y.try_normalize()) else {
        return false;
    };
    let d = horizontal(p - centre, up);
    d.dot(ux).abs() <= hx + margin_m && d.dot(uy).abs() <= hy + margin_m
}

/// The frame-rate force, COP and free moment of a series at frame time `t` (the mean of the
/// samples in the frame's window); `None` outside the series.
fn at_frame(g: &GroundReaction, t: f64, rate_hz: f64) -> Option<(DVec3, DVec3, f64)> {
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

/// The measured ground reactions of each foot at the frame times, from `series` (plates in the
/// order of `plates`, or `.mot` records), with the contacts' assignment and the stances' coverage
/// (see the module documentation). `contacts` are the kinematic events' foot states.
pub fn measured_per_foot(
    series: &[GroundReaction],
    plates: &[ForcePlate],
    times: &[f64],
    rate_hz: f64,
    model: &Model,
    up: DVec3,
    contacts: &Contacts,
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
    // Per foot and frame: carried by an assigned contact, and on a plate also under the other
    // foot.
    let mut carried = [vec![false; n], vec![false; n]];
    let mut shared = [vec![false; n], vec![false; n]];
    let mut wsum = [vec![0.0; n], vec![0.0; n]];
    let mut cop_acc = [vec![DVec3::ZERO; n], vec![DVec3::ZERO; n]];
    for (k, g) in series.iter().enumerate() {
        if g.is_empty() || n == 0 {
            continue;
        }
        let v: Vec<f64> = g.force_n.iter().map(|f| f.dot(up)).collect();
        let min_len = ((MIN_CONTACT_S * g.rate_hz).round() as usize).max(1);
        let plate = plates.get(k).filter(|_| g.side.is_none());
        for [a, b] in runs_above(&v, COP_THRESHOLD_N, min_len) {
            let (t0, t1) = (g.time_s(a), g.time_s(b - 1));
            let (f0, f1) = (frame_of(t0), frame_of(t1));
            let peak = v[a..b].iter().copied().fold(0.0, f64::max);
            // The contact's mean COP, weighted by the vertical force.
            let (mut sum, mut w) = (DVec3::ZERO, 0.0);
            for (c, f) in g.cop_m[a..b].iter().zip(&v[a..b]) {
                if c.is_finite() {
                    sum += *c * *f;
                    w += f;
                }
            }
            let cop = if w > 0.0 { sum / w } else { DVec3::NAN };
            let (side, why) = match g.side {
                Some(s) => (Some(s), "the record's foot".to_string()),
                None => {
                    let dist = |s: Side| {
                        let (mut d, mut m) = (0.0, 0);
                        for i in f0..=f1 {
                            let p = foot_centre(model, s, i);
                            let e = horizontal(p - cop, up).length();
                            if e.is_finite() {
                                d += e;
                                m += 1;
                            }
                        }
                        if m > 0 {
                            d / m as f64
                        } else {
                            f64::NAN
                        }
                    };
                    let (dl, dr) = (dist(Side::Left), dist(Side::Right));
                    let side = match (dl.is_finite(), dr.is_finite()) {
                        (true, true) => Some(if dl < dr { Side::Left } else { Side::Right }),
                        (true, false) => Some(Side::Left),
                        (false, true) => Some(Side::Right),
                        _ => None,
                    };
                    let why = format!(
                        "mean COP {} m from the left foot, {} m from the right",
                        fmt_m(dl),
                        fmt_m(dr)
                    );
                    (side, why)
                }
            };
            out.contacts.push(PlateContact {
                series: g.name.clone(),
                start_s: t0,
                end_s: t1,
                side,
                why,
                peak_vertical_n: peak,
            });
            let Some(side) = side else { continue };
            // The whole foot on the plate at mid-contact (heel and toe over its top, 30 mm of
            // margin for markers on the shoe): a foot half on the floor beside it is not
            // measured.
            let partly_off = plate.and_then(|p| {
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
                let off: Vec<&str> = ["heel", "toe"]
                    .into_iter()
                    .filter(|c| mean(c).is_some_and(|q| !over_plate(p, q, up, 0.03)))
                    .collect();
                (!off.is_empty()).then(|| off.join(" and "))
            });
            if let Some(off) = &partly_off {
                if let Some(c) = out.contacts.last_mut() {
                    c.why += &format!("; the {off} beside the plate at mid-contact: partly on the floor, not measured");
                }
            }
            let s = side_index(side);
            for i in f0..=f1 {
                let Some((f, c, free)) = at_frame(g, times[i], rate_hz) else {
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
                if c.is_finite() && wv > 0.0 {
                    cop_acc[s][i] += c * wv;
                    wsum[s][i] += wv;
                }
                if wv > COP_THRESHOLD_N && partly_off.is_none() {
                    carried[s][i] = true;
                }
                // The other foot on this same plate while it is down: the plate carries both.
                let other = 1 - s;
                let other_side = if other == 0 { Side::Left } else { Side::Right };
                let down = if other == 0 {
                    contacts.left[i].is_some()
                } else {
                    contacts.right[i].is_some()
                };
                if let Some(p) = plate {
                    if down && over_plate(p, foot_centre(model, other_side, i), up, 0.0) {
                        shared[s][i] = true;
                    }
                }
            }
        }
    }
    for s in 0..2 {
        let cop = if s == 0 {
            &mut out.left_cop
        } else {
            &mut out.right_cop
        };
        for i in 0..n {
            if wsum[s][i] > 0.0 {
                cop[i] = cop_acc[s][i] / wsum[s][i];
            }
        }
    }
    // Stances and their coverage. Frames within TRIM_S of the trial's ends never count (the
    // low-pass's and the derivatives' edges).
    let edge = (STANCE_EDGE_S * rate_hz).round() as usize;
    let trim = (super::TRIM_S * rate_hz).round() as usize;
    let inside = |k: usize| k >= trim && k + trim < n;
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
            out.stances.push(Stance {
                side,
                frames: [a, b],
                measured: why.is_none(),
                why,
            });
        }
    }
    // The frames that count: measured stances, widened to the plate contacts that carry them.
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
    out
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
