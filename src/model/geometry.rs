//! Roles from the trajectories, where the labels say nothing usable (issue 25, item 1): the toe
//! and the heel, markers rigid with the foot, below the ankle and forward of it or behind it;
//! the epicondyles, the pair of markers spanning the knee across the leg. Only markers that no
//! label names are looked at, and only for the roles a side lacks; each role found says how
//! ([`Guess::how`], "geometry: …").
//!
//! The body's axes come from the landmarks the labels did name, frame by frame: up from the
//! ankles to the ASIS' mid-point (the trial's vertical is not needed), right from the left
//! ASIS to the right one, forward = up × right. A candidate's figures are medians over the
//! frames where it, the side's ankle and both ASIS are seen (the static pose, for a static
//! trial; 2,000 frames at most, evenly spread); rigidity is the spread of its distance to the
//! ankle marker.
//!
//! Bounds (set from anatomy, before any trial was looked at): a foot marker within 0.30 m of
//! the ankle marker, its distance to it spread by at most 15 mm (IQR/1.35), at least 5 mm
//! below it; a toe at least 60 mm forward of it, a heel at least 20 mm behind; the foremost
//! is the toe, the hindmost the heel. Epicondyles: two markers 70–160 mm apart (a knee's width
//! and a marker), their distance spread by at most 10 mm, the line between them within 45° of
//! the pelvis's left–right axis, their mid-point 30–70 % of the way up from the ankle to the
//! ASIS; the widest such pair, the lateral one the farther from the mid-line.

use glam::DVec3;

use crate::trial::{Markers, Side};

/// A role read from the trajectories.
#[derive(Clone, Debug, PartialEq)]
pub struct Guess {
    pub marker: usize,
    pub role: &'static str,
    pub side: Side,
    pub how: String,
}

/// What [`guess`] is given: markers by index.
pub struct Known {
    pub rasi: usize,
    pub lasi: usize,
    /// The side's ankle marker (lateral malleolus, else the medial one, else an ankle centre).
    pub ankle: [Option<usize>; 2],
    /// Whether the side lacks a toe (and every metatarsal head).
    pub lacks_toe: [bool; 2],
    pub lacks_heel: [bool; 2],
    /// Whether the side lacks both epicondyles and a knee centre.
    pub lacks_epicondyles: [bool; 2],
}

/// The sides in the order of [`Known`]'s arrays.
pub const SIDES: [Side; 2] = [Side::Right, Side::Left];

const FOOT_REACH_M: f64 = 0.30;
const FOOT_RIGID_M: f64 = 0.015;
const BELOW_ANKLE_M: f64 = 0.005;
const TOE_FORWARD_M: f64 = 0.060;
const HEEL_BEHIND_M: f64 = 0.020;
const KNEE_SPAN_M: (f64, f64) = (0.070, 0.160);
const KNEE_RIGID_M: f64 = 0.010;
/// cos 45°: the epicondyles' line against the pelvis's left–right axis.
const KNEE_ACROSS_COS: f64 = std::f64::consts::FRAC_1_SQRT_2;
const KNEE_HEIGHT_FRACTION: (f64, f64) = (0.30, 0.70);
/// Fewest frames a candidate's figures are taken over.
const MIN_FRAMES: usize = 10;
/// Most frames they are taken over (evenly spread over the trial).
const MAX_FRAMES: usize = 2000;

/// The body's axes in one frame: the ASIS' mid-point, up, right, forward.
#[derive(Clone, Copy)]
struct Axes {
    mid: DVec3,
    up: DVec3,
    right: DVec3,
    forward: DVec3,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// A robust spread: the inter-quartile range over 1.35 (the SD of a normal sample).
fn spread(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    (v[(3 * n) / 4] - v[n / 4]) / 1.35
}

fn axes(markers: &Markers, k: &Known, ankles: &[usize], f: usize) -> Option<Axes> {
    let (r, l) = (markers.at(f, k.rasi), markers.at(f, k.lasi));
    let feet: Vec<DVec3> = ankles
        .iter()
        .map(|&a| markers.at(f, a))
        .filter(|p| p.is_finite())
        .collect();
    if !r.is_finite() || !l.is_finite() || feet.is_empty() {
        return None;
    }
    let mid = (r + l) / 2.0;
    let low = feet.iter().copied().sum::<DVec3>() / feet.len() as f64;
    let up = (mid - low).try_normalize()?;
    let right = (r - l).reject_from(up).try_normalize()?;
    Some(Axes {
        mid,
        up,
        right,
        forward: up.cross(right),
    })
}

/// A marker picked and how far forward of the ankle marker it is, m (negative: behind).
type Pick = (usize, f64);

/// Toe and heel of one side among `candidates`.
fn foot(
    markers: &Markers,
    frames: &[(usize, Axes)],
    ankle: usize,
    other_ankle: Option<usize>,
    candidates: &[usize],
) -> (Option<Pick>, Option<Pick>) {
    let mut toe: Option<Pick> = None;
    let mut heel: Option<Pick> = None;
    for &c in candidates {
        let (mut dist, mut below, mut fwd, mut nearer) = (vec![], vec![], vec![], 0usize);
        for (f, ax) in frames {
            let (p, a) = (markers.at(*f, c), markers.at(*f, ankle));
            if !p.is_finite() || !a.is_finite() {
                continue;
            }
            let d = p - a;
            dist.push(d.length());
            below.push(-d.dot(ax.up));
            fwd.push(d.dot(ax.forward));
            let o = other_ankle.map_or(DVec3::NAN, |o| markers.at(*f, o));
            if !o.is_finite() || p.distance(a) < p.distance(o) {
                nearer += 1;
            }
        }
        if dist.len() < MIN_FRAMES || 2 * nearer < dist.len() {
            continue;
        }
        let (reach, rigid) = (median(dist.clone()), spread(dist));
        let (below, fwd) = (median(below), median(fwd));
        if reach > FOOT_REACH_M || rigid > FOOT_RIGID_M || below < BELOW_ANKLE_M {
            continue;
        }
        if fwd >= TOE_FORWARD_M && toe.is_none_or(|(_, f)| fwd > f) {
            toe = Some((c, fwd));
        }
        if fwd <= -HEEL_BEHIND_M && heel.is_none_or(|(_, f)| fwd < f) {
            heel = Some((c, fwd));
        }
    }
    (toe, heel)
}

/// The epicondyles of one side among `candidates`: (lateral, medial, span m).
fn epicondyles(
    markers: &Markers,
    frames: &[(usize, Axes)],
    ankle: usize,
    side: Side,
    candidates: &[usize],
) -> Option<(usize, usize, f64)> {
    let outward = if side == Side::Right { 1.0 } else { -1.0 };
    let mut best: Option<(usize, usize, f64)> = None;
    for (i, &a) in candidates.iter().enumerate() {
        for &b in &candidates[i + 1..] {
            let (mut span, mut across, mut height, mut out_a) = (vec![], vec![], vec![], 0usize);
            for (f, ax) in frames {
                let (pa, pb, an) = (markers.at(*f, a), markers.at(*f, b), markers.at(*f, ankle));
                if !pa.is_finite() || !pb.is_finite() || !an.is_finite() {
                    continue;
                }
                let d = pa - pb;
                span.push(d.length());
                across.push(d.normalize().dot(ax.right).abs());
                let leg = (ax.mid - an).dot(ax.up);
                height.push(((pa + pb) / 2.0 - an).dot(ax.up) / leg);
                if (pa - ax.mid).dot(ax.right) * outward > (pb - ax.mid).dot(ax.right) * outward {
                    out_a += 1;
                }
            }
            if span.len() < MIN_FRAMES {
                continue;
            }
            let n = span.len();
            let (s, rigid) = (median(span.clone()), spread(span));
            let (across, height) = (median(across), median(height));
            let fits = (KNEE_SPAN_M.0..=KNEE_SPAN_M.1).contains(&s)
                && rigid <= KNEE_RIGID_M
                && across >= KNEE_ACROSS_COS
                && (KNEE_HEIGHT_FRACTION.0..=KNEE_HEIGHT_FRACTION.1).contains(&height);
            if fits && best.is_none_or(|(_, _, w)| s > w) {
                let (lat, med) = if 2 * out_a >= n { (a, b) } else { (b, a) };
                best = Some((lat, med, s));
            }
        }
    }
    best
}

/// The roles the sides lack that the unnamed markers `candidates` play, by their trajectories.
pub fn guess(markers: &Markers, known: &Known, candidates: &[usize]) -> Vec<Guess> {
    let ankles: Vec<usize> = known.ankle.iter().flatten().copied().collect();
    if ankles.is_empty() || candidates.is_empty() {
        return Vec::new();
    }
    // At most MAX_FRAMES frames, evenly spread: the medians need no more, and the pairs of
    // candidates for the epicondyles are each read over every frame kept (an hour's capture
    // with many unnamed markers would otherwise take minutes).
    let stride = markers.frames.div_ceil(MAX_FRAMES).max(1);
    let frames: Vec<(usize, Axes)> = (0..markers.frames)
        .step_by(stride)
        .filter_map(|f| axes(markers, known, &ankles, f).map(|a| (f, a)))
        .collect();
    let mut out = Vec::new();
    for (k, side) in SIDES.into_iter().enumerate() {
        let Some(ankle) = known.ankle[k] else {
            continue;
        };
        let free: Vec<usize> = candidates
            .iter()
            .copied()
            .filter(|c| !out.iter().any(|g: &Guess| g.marker == *c))
            .collect();
        if known.lacks_toe[k] || known.lacks_heel[k] {
            let (toe, heel) = foot(markers, &frames, ankle, known.ankle[1 - k], &free);
            let say = |what: &str, f: f64| {
                format!(
                    "geometry: rigid with the foot, below the ankle marker and {:.0} mm {what} it",
                    f.abs() * 1000.0
                )
            };
            if let Some((c, f)) = toe.filter(|_| known.lacks_toe[k]) {
                out.push(Guess {
                    marker: c,
                    role: "toe",
                    side,
                    how: say("forward of", f),
                });
            }
            if let Some((c, f)) = heel.filter(|_| known.lacks_heel[k]) {
                out.push(Guess {
                    marker: c,
                    role: "heel",
                    side,
                    how: say("behind", f),
                });
            }
        }
        if known.lacks_epicondyles[k] {
            let free: Vec<usize> = free
                .iter()
                .copied()
                .filter(|c| !out.iter().any(|g: &Guess| g.marker == *c))
                .collect();
            if let Some((lat, med, span)) = epicondyles(markers, &frames, ankle, side, &free) {
                let how = |which: &str| {
                    format!(
                        "geometry: the {which} of the pair spanning the knee across the leg ({:.0} mm apart)",
                        span * 1000.0
                    )
                };
                out.push(Guess {
                    marker: lat,
                    role: "knee_lat",
                    side,
                    how: how("outer"),
                });
                out.push(Guess {
                    marker: med,
                    role: "knee_med",
                    side,
                    how: how("inner"),
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic standing leg: ankle, a toe forward and below, a heel behind, two
    /// epicondyles across the knee, a thigh marker; the roles land on the right markers and
    /// the thigh marker plays none.
    #[test]
    fn a_synthetic_leg() {
        let labels = ["RASI", "LASI", "RANK", "A", "B", "C", "D", "E"];
        let mut m = Markers::new(labels.iter().map(|s| s.to_string()).collect(), 20);
        for f in 0..20 {
            let x = f as f64 * 0.01;
            let at = |p: DVec3| p + DVec3::new(x, 0.0, 0.0);
            // x forward, y left, z up.
            let pts = [
                DVec3::new(0.0, -0.12, 0.95),
                DVec3::new(0.0, 0.12, 0.95),
                DVec3::new(0.0, -0.13, 0.08),
                DVec3::new(0.15, -0.11, 0.04),
                DVec3::new(-0.05, -0.10, 0.05),
                DVec3::new(0.0, -0.16, 0.50),
                DVec3::new(0.0, -0.05, 0.50),
                DVec3::new(0.05, -0.16, 0.70),
            ];
            for (k, p) in pts.into_iter().enumerate() {
                m.set(f, k, at(p));
            }
        }
        let known = Known {
            rasi: 0,
            lasi: 1,
            ankle: [Some(2), None],
            lacks_toe: [true, false],
            lacks_heel: [true, false],
            lacks_epicondyles: [true, false],
        };
        let g = guess(&m, &known, &[3, 4, 5, 6, 7]);
        let role = |r: &str| g.iter().find(|x| x.role == r).map(|x| x.marker);
        assert_eq!(role("toe"), Some(3));
        assert_eq!(role("heel"), Some(4));
        assert_eq!(role("knee_lat"), Some(5));
        assert_eq!(role("knee_med"), Some(6));
        assert_eq!(g.len(), 4, "{g:?}");
        assert!(g.iter().all(|x| x.how.starts_with("geometry")));
    }
}
