//! The points of a curve a plot needs to draw it as it would draw them all: the ones outside the
//! time shown left out (but one on each side, so that the line reaches the edges), then the
//! ones that lie within a fraction of a pixel of the line through their neighbours
//! (Ramer–Douglas–Peucker in screen units), after a first pass that keeps, of each pixel
//! column holding more than a few points, its first, lowest, highest and last. The plates'
//! forces come at 600–2000 Hz: their curves are most of the plot's triangles, and the software
//! rasteriser's time goes with the triangles (docs/VALIDATION.md, frame time).

/// How the curve is drawn: the x span shown, and pixels per unit of x and y.
#[derive(Clone, Copy, Debug)]
pub struct Scale {
    pub x_shown: (f64, f64),
    pub px_per_x: f64,
    pub px_per_y: f64,
}

/// The points of `run` (finite, in drawing order) to draw at `scale`: none farther than
/// `tolerance_px` from the line drawn through those kept. Returns `run` whole when the scale
/// is not usable (a zero or non-finite size, as on a plot's first frame).
pub fn decimate(run: &[[f64; 2]], scale: Scale, tolerance_px: f64) -> Vec<[f64; 2]> {
    let usable = [
        scale.px_per_x,
        scale.px_per_y,
        scale.x_shown.0,
        scale.x_shown.1,
    ]
    .iter()
    .all(|v| v.is_finite())
        && scale.px_per_x > 0.0
        && scale.px_per_y > 0.0
        && scale.x_shown.1 > scale.x_shown.0;
    if !usable || run.len() <= 2 {
        return run.to_vec();
    }
    let shown = visible(run, scale.x_shown);
    let px: Vec<[f64; 2]> = shown
        .iter()
        .map(|p| [p[0] * scale.px_per_x, p[1] * scale.px_per_y])
        .collect();
    let kept = columns(&px);
    let kept = simplify(&px, &kept, tolerance_px);
    kept.into_iter().map(|i| shown[i]).collect()
}

/// The stretch of `run` inside the x span, with one point beyond each end; all of it when its
/// x is not increasing.
fn visible(run: &[[f64; 2]], (x0, x1): (f64, f64)) -> &[[f64; 2]] {
    if run.windows(2).any(|w| w[1][0] < w[0][0]) {
        return run;
    }
    let first = run.partition_point(|p| p[0] < x0).saturating_sub(1);
    let last = (run.partition_point(|p| p[0] <= x1) + 1).min(run.len());
    if first >= last {
        return &run[..0];
    }
    &run[first..last]
}

/// The indices kept by the column pass: of each run of consecutive points in one pixel column,
/// the first, the lowest, the highest and the last (in their order).
fn columns(px: &[[f64; 2]]) -> Vec<usize> {
    let mut kept = Vec::with_capacity(px.len().min(4096));
    let mut start = 0;
    while start < px.len() {
        let column = px[start][0].floor();
        let mut end = start + 1;
        while end < px.len() && px[end][0].floor() == column {
            end += 1;
        }
        if end - start <= 4 {
            kept.extend(start..end);
        } else {
            let (mut lo, mut hi) = (start, start);
            for i in start..end {
                if px[i][1] < px[lo][1] {
                    lo = i;
                }
                if px[i][1] > px[hi][1] {
                    hi = i;
                }
            }
            let mut four = [start, lo, hi, end - 1];
            four.sort_unstable();
            for (k, i) in four.iter().enumerate() {
                if k == 0 || four[k - 1] != *i {
                    kept.push(*i);
                }
            }
        }
        start = end;
    }
    kept
}

/// Ramer–Douglas–Peucker over the points `idx` of `px` (an explicit stack: no recursion depth
/// to fear on long curves).
fn simplify(px: &[[f64; 2]], idx: &[usize], tolerance_px: f64) -> Vec<usize> {
    if idx.len() <= 2 {
        return idx.to_vec();
    }
    let mut keep = vec![false; idx.len()];
    keep[0] = true;
    keep[idx.len() - 1] = true;
    let mut stack = vec![(0, idx.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        let (pa, pb) = (px[idx[a]], px[idx[b]]);
        let mut far = (0.0, a);
        for k in a + 1..b {
            let d = distance_to_segment(px[idx[k]], pa, pb);
            if d > far.0 {
                far = (d, k);
            }
        }
        if far.0 > tolerance_px {
            keep[far.1] = true;
            stack.push((a, far.1));
            stack.push((far.1, b));
        }
    }
    idx.iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(i, _)| *i)
        .collect()
}

/// The distance from `p` to the segment `a`–`b`.
pub fn distance_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (cx, cy) = (a[0] + t * dx - p[0], a[1] + t * dy - p[1]);
    (cx * cx + cy * cy).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scale(x: (f64, f64), px_per_x: f64, px_per_y: f64) -> Scale {
        Scale {
            x_shown: x,
            px_per_x,
            px_per_y,
        }
    }

    /// The largest distance, in pixels, from a point of `run` inside the span to the polyline
    /// through `kept`.
    fn worst_px(run: &[[f64; 2]], kept: &[[f64; 2]], s: Scale) -> f64 {
        let to_px = |p: &[f64; 2]| [p[0] * s.px_per_x, p[1] * s.px_per_y];
        let line: Vec<[f64; 2]> = kept.iter().map(to_px).collect();
        run.iter()
            .filter(|p| p[0] >= s.x_shown.0 && p[0] <= s.x_shown.1)
            .map(|p| {
                let q = to_px(p);
                line.windows(2)
                    .map(|w| distance_to_segment(q, w[0], w[1]))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    }

    /// A vertical force at 1 kHz (a stance's double hump, 1.2 s) on an 800 px plot: a few
    /// per cent of the points are kept, none of the others farther than the tolerance from the
    /// line drawn, and a one-sample spike stays.
    #[test]
    fn a_plates_curve_keeps_its_shape_in_few_points() {
        let mut run: Vec<[f64; 2]> = (0..1200)
            .map(|i| {
                let t = i as f64 / 1000.0;
                let f = 700.0 * (std::f64::consts::PI * t / 1.2).sin()
                    + 150.0 * (3.0 * std::f64::consts::PI * t / 1.2).sin();
                [t, f]
            })
            .collect();
        run[600][1] += 80.0;
        let s = scale((0.0, 1.2), 800.0 / 1.2, 200.0 / 1000.0);
        let kept = decimate(&run, s, 0.25);
        assert!(kept.len() < run.len() / 10, "{} points kept", kept.len());
        assert!(worst_px(&run, &kept, s) <= 0.25 + 1e-9);
        assert!(kept.contains(&run[600]), "the spike");
        assert_eq!(kept.first(), run.first());
        assert_eq!(kept.last(), run.last());
    }

    /// Zoomed in: only the points in the span shown, and one beyond each edge, are kept.
    #[test]
    fn points_outside_the_span_are_left_but_one_a_side() {
        let run: Vec<[f64; 2]> = (0..1000).map(|i| [i as f64, (i % 7) as f64]).collect();
        let s = scale((100.0, 200.0), 8.0, 10.0);
        let kept = decimate(&run, s, 0.25);
        assert_eq!(kept.first().unwrap()[0], 99.0);
        assert_eq!(kept.last().unwrap()[0], 201.0);
        assert!(worst_px(&run, &kept, s) <= 0.25 + 1e-9);
        // A span beyond the data keeps nothing but an edge point.
        assert!(decimate(&run, scale((2000.0, 3000.0), 1.0, 1.0), 0.25).len() <= 1);
    }

    /// Many points in one pixel column (an hour in 800 px): the column pass keeps its extremes,
    /// so the drawn band is as tall as all the points'.
    #[test]
    fn a_dense_column_keeps_its_extremes() {
        let run: Vec<[f64; 2]> = (0..100_000)
            .map(|i| [i as f64 / 100_000.0, ((i * 7919) % 1000) as f64])
            .collect();
        let s = scale((0.0, 1.0), 800.0, 0.2);
        let kept = decimate(&run, s, 0.25);
        assert!(kept.len() <= 4 * 801, "{}", kept.len());
        let hi = kept.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
        let lo = kept.iter().map(|p| p[1]).fold(f64::MAX, f64::min);
        assert_eq!((lo, hi), (0.0, 999.0));
    }

    /// No usable scale (a plot's first frame) or a curve not increasing in x: drawn whole.
    #[test]
    fn unusable_scales_and_unsorted_curves_are_drawn_whole() {
        let run: Vec<[f64; 2]> = (0..50).map(|i| [(i % 10) as f64, i as f64]).collect();
        assert_eq!(decimate(&run, scale((0.0, 0.0), 1.0, 1.0), 0.25), run);
        assert_eq!(decimate(&run, scale((0.0, 9.0), f64::NAN, 1.0), 0.25), run);
        let s = scale((0.0, 9.0), 100.0, 100.0);
        let kept = decimate(&run, s, 0.25);
        assert!(worst_px(&run, &kept, s) <= 0.25 + 1e-9);
        assert_eq!((kept.first(), kept.last()), (run.first(), run.last()));
    }
}
