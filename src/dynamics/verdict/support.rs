//! The centre of pressure the motion needs lies under the feet that stand on the ground.
//!
//! The whole-body force and moment the motion needs (Σ m (a − g) and the moments of the
//! segments about the lab's origin) act, on level ground, through one point of the floor with
//! only a vertical free moment: the centre of pressure (COP). The ground can push only where a
//! foot stands, so that point lies in the support polygon, the convex hull of the soles of the
//! feet in contact. A body that leans out of its support without falling (a retargeted trunk,
//! a blended pose) needs a COP outside it.
//!
//! The soles are taken as the feet's contact points (heel and toe markers, or a skeleton's foot
//! joints) on the floor: the distance of the needed COP outside their hull, averaged over any
//! [`SUPPORT_WINDOW_S`], is the check's value; the bound holds the half width of a foot, the
//! toes beyond the toe marker and the estimate's COP error.
//!
//! The check informs, it does not decide: out of sample the COP estimated from the markers
//! lies 175–1027 mm outside the feet (worst 0.2 s) on 10 of the 34 real captures and clips that
//! get a value (the corpus, the BVH clips and tests/data; walking2's estimate is already
//! 64 mm from its plates' COP at the median single-support frame, 132 mm at the 90th
//! percentile), so it would call real captures not valid. It shows a body that leans out of its support (a
//! whole-body lean of 15° over a single support, `tests/plausibility.rs`) as over its bound,
//! on the timeline and in the report, until the estimate's moment is accurate enough to judge.

use glam::{DVec2, DVec3};

use crate::dynamics::{cop_on_floor_in, horizontal_basis};

use super::planted::{runs, FootContact, FRICTION_MIN_BW};
use super::{Builder, Check, CheckId, Input, Role};

/// How far outside the hull of the feet's contact points the needed COP may lie, as a share of
/// the leg: 0.16 × a 0.9 m leg = 14.4 cm. Twice the worst 0.2 s of the development trials
/// (subject01 36 mm, walking2 71 mm, Hamner's run 56 mm), rounded up. On walking2 the plates'
/// own COP lies at most 39 mm outside the heel–toe hull (the foot's width and toes), while the
/// estimated COP is 64 mm from the plates' at the median single-support frame, 132 mm at the
/// 90th percentile: the bound is mostly the estimate's error.
pub const SUPPORT_MARGIN_LEG: f64 = 0.16;
/// The window over which the COP's distance outside the support is averaged, s (the estimate's
/// moment swings at the ends of single support, where the low-pass spreads the next heel
/// strike's impact).
pub const SUPPORT_WINDOW_S: f64 = 0.2;

/// How far `p` lies outside the convex hull of `pts` (0 inside; the distance to the nearest
/// point of a segment or a point when the hull is one).
pub fn distance_outside(p: DVec2, pts: &[DVec2]) -> f64 {
    // A foot's or two feet's few points (per frame, every frame): without building the hull.
    let mut few = [DVec2::ZERO; FEW];
    let mut count = 0;
    for q in pts.iter().filter(|q| q.is_finite()) {
        if count == FEW {
            return distance_outside_hull(p, pts);
        }
        few[count] = *q;
        count += 1;
    }
    distance_outside_few(p, &few[..count])
}

/// Up to this many points, [`distance_outside`] needs no hull.
const FEW: usize = 6;

/// [`distance_outside`] for a few finite points: inside when inside a triangle of three of them
/// (Carathéodory: a point of a plane hull lies in a triangle of its points); else the distance
/// to the nearest segment between two of them (the hull's nearest edge is one, and every other
/// segment lies inside the hull, so no nearer).
fn distance_outside_few(p: DVec2, q: &[DVec2]) -> f64 {
    let n = q.len();
    if n == 0 {
        return f64::NAN;
    }
    let in_triangle = |a: DVec2, b: DVec2, c: DVec2| {
        let (d1, d2, d3) = (
            (b - a).perp_dot(p - a),
            (c - b).perp_dot(p - b),
            (a - c).perp_dot(p - c),
        );
        let area = (b - a).perp_dot(c - a);
        area.abs() > 1e-18
            && ((d1 >= 0.0 && d2 >= 0.0 && d3 >= 0.0) || (d1 <= 0.0 && d2 <= 0.0 && d3 <= 0.0))
    };
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                if in_triangle(q[i], q[j], q[k]) {
                    return 0.0;
                }
            }
        }
    }
    let mut nearest_sq = p.distance_squared(q[0]);
    for i in 0..n {
        for j in i + 1..n {
            nearest_sq = nearest_sq.min(segment_distance_squared(p, q[i], q[j]));
        }
    }
    nearest_sq.sqrt()
}

/// [`distance_outside`] by the convex hull (any number of points).
fn distance_outside_hull(p: DVec2, pts: &[DVec2]) -> f64 {
    let hull = convex_hull(pts);
    match hull.len() {
        0 => f64::NAN,
        1 => p.distance(hull[0]),
        2 => segment_distance(p, hull[0], hull[1]),
        n => {
            // Counter-clockwise hull: inside when left of every edge.
            let inside = (0..n).all(|k| {
                let (a, b) = (hull[k], hull[(k + 1) % n]);
                (b - a).perp_dot(p - a) >= 0.0
            });
            if inside {
                0.0
            } else {
                (0..n)
                    .map(|k| segment_distance(p, hull[k], hull[(k + 1) % n]))
                    .fold(f64::INFINITY, f64::min)
            }
        }
    }
}

fn segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    segment_distance_squared(p, a, b).sqrt()
}

fn segment_distance_squared(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let d = b - a;
    let l2 = d.length_squared();
    let s = if l2 > 0.0 {
        ((p - a).dot(d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance_squared(a + d * s)
}

/// The convex hull, counter-clockwise (Andrew's monotone chain); collinear points dropped.
fn convex_hull(pts: &[DVec2]) -> Vec<DVec2> {
    let mut p: Vec<DVec2> = pts.iter().copied().filter(|q| q.is_finite()).collect();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup_by(|a, b| a.distance(*b) < 1e-9);
    if p.len() < 3 {
        return p;
    }
    let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
    // The lower chain left to right, then the upper chain right to left; each drops its last
    // point (the next chain's first).
    let mut hull: Vec<DVec2> = Vec::with_capacity(2 * p.len());
    for backwards in [false, true] {
        let start = hull.len();
        for k in 0..p.len() {
            let q = if backwards { p[p.len() - 1 - k] } else { p[k] };
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// Per frame, the needed COP's distance outside the support polygon of the feet in contact
/// (planted, or down by the events), m; NaN where it is not read (outside the frames the laws
/// of physics judge, no foot down, less than [`FRICTION_MIN_BW`] of vertical force, a gap).
pub fn outside_support_m(inp: &Input, feet: &[FootContact; 2]) -> Vec<f64> {
    let n = inp.times.len();
    let span = inp.physics_span();
    let basis = horizontal_basis(inp.up);
    let (e1, e2) = basis;
    let flat = |p: DVec3| DVec2::new(p.dot(e1), p.dot(e2));
    let bw = inp.body_weight_n;
    let mut out = vec![f64::NAN; n];
    // The contact points of the frame (one buffer for every frame).
    let mut pts: Vec<DVec2> = Vec::with_capacity(4);
    for (i, o) in out.iter_mut().enumerate() {
        if !span.contains(&i) {
            continue;
        }
        let (f, m) = (inp.total_force_n[i], inp.total_moment_nm.get(i).copied());
        let Some(m) = m else { break };
        let v = f.dot(inp.up);
        if !v.is_finite() || v < FRICTION_MIN_BW * bw || inp.in_gap.get(i).copied().unwrap_or(false)
        {
            continue;
        }
        let down = [
            feet[0].planted[i] || inp.contacts.left[i].is_some(),
            feet[1].planted[i] || inp.contacts.right[i].is_some(),
        ];
        pts.clear();
        pts.extend(
            (0..2)
                .filter(|&k| down[k])
                .flat_map(|k| inp.foot_points_m[k].iter().filter_map(move |p| p.get(i)))
                .map(|&p| flat(p)),
        );
        if pts.iter().all(|p| !p.is_finite()) {
            continue;
        }
        let cop = cop_on_floor_in(f, m, inp.floor_m, inp.up, basis);
        if cop.is_finite() {
            *o = distance_outside(flat(cop), &pts);
        }
    }
    out
}

/// The centre of pressure the motion needs lies in the support polygon of the feet in contact.
pub(super) fn support_check(inp: &Input, feet: &[FootContact; 2]) -> Check {
    let bound_m = SUPPORT_MARGIN_LEG * inp.leg_m;
    let mut b = Builder::new(
        CheckId::CopInSupport,
        "the centre of pressure the motion needs lies under the feet on the ground",
        &format!(
            "mean distance outside the hull of the contact feet's heel and toe over any {:.0} ms ≤ {:.0} mm ({SUPPORT_MARGIN_LEG} of the leg: a foot's half width, its toes and the estimate's COP error), where the vertical force is ≥ {FRICTION_MIN_BW} BW",
            SUPPORT_WINDOW_S * 1000.0,
            bound_m * 1000.0
        ),
        "physics: the ground pushes only where a foot stands (the support polygon; Vukobratović's ZMP, Safonova & Hodgins 2005); the bound twice the worst of the development trials (subject01, walking2, Hamner: in-sample), the corpus and the BVH clips out of sample",
        true,
    );
    let d = outside_support_m(inp, feet);
    let span = inp.physics_span();
    let window = ((SUPPORT_WINDOW_S * inp.rate_hz).round() as usize).max(1);
    for r in runs(span.end, |i| i >= span.start && d[i].is_finite()) {
        let w = window.min(r[1] + 1 - r[0]);
        let (mut worst, mut at) = (f64::NAN, r[0]);
        for s in r[0]..=(r[1] + 1 - w) {
            let mean = d[s..s + w].iter().sum::<f64>() / w as f64;
            if worst.is_nan() || mean > worst {
                (worst, at) = (mean, s);
            }
        }
        let t = |i: usize| inp.times[i];
        b.item(r, worst * 1000.0, worst <= bound_m, || {
            format!(
                "{:.0} mm outside the feet from {:.2} s ({:.2}–{:.2} s)",
                worst * 1000.0,
                t(at),
                t(r[0]),
                t(r[1])
            )
        });
        if worst > bound_m {
            b.narrow_failing(vec![[at, at + w - 1]]);
        } else if worst > 0.8 * bound_m {
            b.borderline([at, at + w - 1]);
        }
    }
    let mut c = b.done("no frame with a foot on the ground bearing half the body weight");
    c.role = Role::Informs;
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_inside_the_hull_is_zero_outside_it_its_distance() {
        let sq = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
            DVec2::new(0.5, 0.5),
        ];
        assert_eq!(distance_outside(DVec2::new(0.3, 0.6), &sq), 0.0);
        assert!((distance_outside(DVec2::new(1.5, 0.5), &sq) - 0.5).abs() < 1e-12);
        assert!((distance_outside(DVec2::new(2.0, 2.0), &sq) - 2f64.sqrt()).abs() < 1e-12);
        // One foot: its heel–toe segment.
        let line = [DVec2::new(0.0, 0.0), DVec2::new(0.2, 0.0)];
        assert!((distance_outside(DVec2::new(0.1, 0.05), &line) - 0.05).abs() < 1e-12);
        assert!((distance_outside(DVec2::new(0.3, 0.0), &line) - 0.1).abs() < 1e-12);
        assert!(distance_outside(DVec2::ZERO, &[]).is_nan());
    }

    /// The few points' shortcut (no hull) gives the hull's distance: 20,000 random sets of 1 to
    /// 6 points (some on a line, some repeated) and query points inside and out.
    #[test]
    fn a_few_points_give_the_hulls_distance() {
        let mut seed = 12345u64;
        let mut rand = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..20_000 {
            let n = 1 + case % 6;
            let mut pts: Vec<DVec2> = (0..n).map(|_| DVec2::new(rand(), rand())).collect();
            if case % 5 == 0 {
                // On one line.
                let (a, d) = (pts[0], DVec2::new(rand() - 0.5, rand() - 0.5));
                for (k, q) in pts.iter_mut().enumerate() {
                    *q = a + d * k as f64;
                }
            }
            if case % 7 == 0 && n > 1 {
                pts[n - 1] = pts[0];
            }
            let p = DVec2::new(rand() * 2.0 - 0.5, rand() * 2.0 - 0.5);
            let (few, hull) = (distance_outside(p, &pts), distance_outside_hull(p, &pts));
            assert!(
                (few - hull).abs() < 1e-9,
                "{case}: {few} vs {hull} for {p} in {pts:?}"
            );
        }
    }

    use crate::dynamics::cop_on_floor;

    /// A force through a known floor point with a vertical free moment: the point is found.
    #[test]
    fn the_cop_of_a_force_through_a_floor_point_is_that_point() {
        let up = DVec3::Z;
        let p = DVec3::new(0.31, -0.12, 0.02);
        let f = DVec3::new(40.0, -25.0, 700.0);
        let m = p.cross(f) + up * 3.0;
        let c = cop_on_floor(f, m, 0.02, up);
        assert!((c - p).length() < 1e-9, "{c}");
        let up = DVec3::Y;
        let p = DVec3::new(0.5, 0.0, 1.2);
        let f = DVec3::new(10.0, 650.0, 30.0);
        let c = cop_on_floor(f, p.cross(f) + up * -2.0, 0.0, up);
        assert!((c - p).length() < 1e-9, "{c}");
    }
}
