//! What a standing body obeys: in a standing bout ([`crate::dynamics::bouts`]) the foot it
//! stands on stays where it is — it neither slides over the floor nor sinks into it or rises
//! off it. A body stepping or turning in place always has a still foot (the slower of the two);
//! a body that glides or sinks has none.

use glam::DVec3;

use super::{Builder, Check, CheckId, Input, Status};
use crate::dynamics::bouts::BoutKind;

/// The slower foot's speed a standing body keeps under, m/s (0.9 m leg; × √(leg / 0.9 m)):
/// horizontally (the median over the bout) and vertically (the mean over it). A centimetre a
/// second: fourteen times the development trials' worst (subject01's and Hamner's static
/// trials, 0.2 and 0.7 mm/s: in-sample) and a tenth of what a planted foot may skate or lift in
/// gait (0.25 and 0.1 m/s), so that a glide or a sinking too slow for those is seen. On a
/// skeleton (its feet are joints: CMU's standing ends glide by 21–84 mm/s) it is reported, not
/// judged, as the planted feet's checks are.
pub const STANDING_FOOT_M_S: f64 = 0.01;
/// The shortest standing stretch judged, s.
pub const STANDING_MIN_S: f64 = 0.5;
/// The window a foot's displacement is read over, s (a marker's noise is small over it).
pub const STANDING_WINDOW_S: f64 = 0.2;

/// [`CheckId::StandingFootStill`]: per standing bout of [`STANDING_MIN_S`] or more inside the
/// frames the laws of physics are checked on (no gap), the slower foot's horizontal speed over
/// each [`STANDING_WINDOW_S`] window, relative to the floor or belt (median over the bout), and
/// its mean vertical speed.
pub(super) fn standing_check(inp: &Input) -> Check {
    let bound = STANDING_FOOT_M_S * (inp.leg_m / 0.9).sqrt();
    let mut b = Builder::new(
        CheckId::StandingFootStill,
        "a standing body's foot stays where it stands (no glide, no sinking)",
        &format!(
            "the slower foot's speed over {:.0} ms windows ≤ {bound:.3} m/s: horizontally (median over the standing bout), vertically (mean over it)",
            STANDING_WINDOW_S * 1e3
        ),
        "physics: a body that stands has a foot at rest on the floor; the bound, 1 cm/s, is fourteen times the development trials' worst (subject01's and Hamner's static trials, in-sample) and a tenth of the gait's skate and lift bounds",
        true,
    );
    let span = inp.physics_span();
    let w = ((STANDING_WINDOW_S * inp.rate_hz).round() as usize).max(1);
    let min_len = (STANDING_MIN_S * inp.rate_hz).round() as usize;
    let up = inp.up;
    let flat = |v: DVec3| v - up * v.dot(up);
    let centre =
        |k: usize, i: usize| (inp.foot_points_m[k][0][i] + inp.foot_points_m[k][1][i]) / 2.0;
    let dt = w as f64 / inp.rate_hz;
    for bout in inp.bouts.iter().filter(|b| b.kind == BoutKind::Standing) {
        let (a, e) = (
            bout.frames[0].max(span.start),
            (bout.frames[1] + 1).min(span.end),
        );
        if e < a + min_len.max(w + 1) || (a..e).any(|i| inp.in_gap.get(i).copied().unwrap_or(true))
        {
            continue;
        }
        let (mut horizontal, mut vertical) = (Vec::new(), Vec::new());
        for i in a..e - w {
            // The slower foot over the window: the one the body stands on.
            let moves: Vec<DVec3> = (0..2).map(|k| centre(k, i + w) - centre(k, i)).collect();
            let Some(d) = moves
                .into_iter()
                .filter(|d| d.is_finite())
                .min_by(|x, y| x.length().total_cmp(&y.length()))
            else {
                continue;
            };
            horizontal.push((flat(d) / dt - flat(inp.belt_m_s)).length());
            vertical.push(d.dot(up) / dt);
        }
        if horizontal.is_empty() {
            continue;
        }
        horizontal.sort_by(f64::total_cmp);
        let h = horizontal[horizontal.len() / 2];
        let v = vertical.iter().sum::<f64>() / vertical.len() as f64;
        let worst = h.max(v.abs());
        b.item([a, e - 1], worst, worst <= bound, || {
            format!(
                "standing {:.2}–{:.2} s: the slower foot glides at {h:.3} m/s (median), {} at {:.3} m/s",
                inp.times[a],
                inp.times[e - 1],
                if v < 0.0 { "sinks" } else { "rises" },
                v.abs()
            )
        });
    }
    let mut c = b.done("no standing stretch of 0.5 s or more inside the observed frames");
    // A trial that never stands has nothing for this check to judge (as a walk has no flight).
    if c.status == Status::CannotJudge && !inp.bouts.iter().any(|b| b.kind == BoutKind::Standing) {
        c.status = Status::Pass;
        c.detail = "no standing bout: the body never stands".into();
    }
    c
}
