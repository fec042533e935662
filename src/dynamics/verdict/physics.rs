//! The laws every motion obeys, read off the kinematics and the whole-body force they need.

use super::{max, min, Builder, Check, CheckId, Input, Status};
use crate::trial::Side;

const PHYSICS: &str = "physics: the ground only pushes, and a body in flight falls freely";
/// The largest change of a segment's length from one frame to the next, as a share of the leg.
pub const BONE_JUMP_LEG: f64 = 0.02;
/// How far the feet's lowest point may move over the trial, as a share of the leg.
pub const FLOOR_DRIFT_LEG: f64 = 0.04;

/// Physics: the ground only pushes, stance feet stay on the floor, bones keep their length, the
/// floor stays at one level (the flights' free fall and the planted feet's glide are
/// `planted`'s).
/// The physics checks, and whether the ground was found not level (then the checks made for
/// level ground cannot judge).
pub(super) struct Physics {
    pub checks: Vec<Check>,
    pub uneven_ground: bool,
}

/// `rise_m_s`: the planted feet's mean vertical speed (a body floating up lifts them; on stairs
/// and slopes each stance stands on its step).
pub(super) fn physics_checks(
    inp: &Input,
    feet: &[super::planted::FootContact; 2],
    rise_m_s: Option<f64>,
) -> Physics {
    let bw = inp.body_weight_n;
    let n = inp.times.len();
    let mut pull = Builder::new(
        CheckId::GroundOnlyPushes,
        "the ground only pushes: the vertical force the motion needs is never negative while a foot is down",
        "≥ −0.1 BW where a foot is down by the events and slow",
        PHYSICS,
        false,
    );
    // Runs of frames within a span, to report them compactly.
    let runs = |span: std::ops::Range<usize>, mask: &dyn Fn(usize) -> bool| {
        super::planted::runs(span.end.min(n), |i| i >= span.start && mask(i))
    };
    let vert = |i: usize| inp.total_force_n[i].dot(inp.up);
    let finite = |i: usize| vert(i).is_finite();
    let whole = inp.physics_span();
    let known = inp.span(true);
    let known =
        known.start.max(whole.start)..known.end.min(whole.end).max(known.start.max(whole.start));
    // At frames with a foot down (a flight's force is the free-fall check's).
    // Away from each stance's first and last tenth (the events' timing error, where a run's
    // flight begins or ends).
    // And where that foot is slow (its slower contact point under the planted feet's detection
    // speed): a foot the events hold down while it already leaves the ground fast (a run's toe
    // off found late) is neither down nor in flight; neither check judges it.
    let inner = |c: &Option<f64>| c.is_some_and(|s| (0.1..=0.9).contains(&s));
    let down = |k: usize, i: usize| {
        let c = if k == 0 {
            &inp.contacts.left
        } else {
            &inp.contacts.right
        };
        // A foot whose contact points are unknown there is taken as the events say.
        let slow = feet[k].slow.get(i).copied().unwrap_or(true)
            || !feet[k].velocity_m_s.get(i).is_some_and(|v| v.is_finite());
        inner(&c[i]) && slow
    };
    let supported = |i: usize| finite(i) && (known.is_empty() || down(0, i) || down(1, i));
    for r in runs(whole.clone(), &supported) {
        let m = min((r[0]..=r[1]).map(vert)) / bw;
        pull.item(r, m, m >= -0.1, || {
            format!("frames {}–{}: down to {m:.2} BW", r[0], r[1])
        });
    }
    let mut checks = vec![
        pull.done(&if !whole.is_empty() {
            "no frame with a foot down by the events inside the frames judged".to_string()
        } else if inp.observed.len() < n {
            // The body is observed over part of the trial only (a marker the model reads
            // missing elsewhere): that part is what is too short.
            format!(
                "the body is observed over {:.2} s of the trial's {:.2} s ({} frames): nothing is left once {:.1} s is kept off each end of that",
                inp.observed.len() as f64 / inp.rate_hz,
                n as f64 / inp.rate_hz,
                inp.observed.len(),
                super::OBSERVED_MARGIN_S
            )
        } else {
            format!(
                "the trial ({:.2} s) is no longer than its two trimmed ends ({:.1} s each)",
                n as f64 / inp.rate_hz,
                crate::dynamics::TRIM_S
            )
        }),
    ];
    let mut float = stance_on_floor_check(inp);
    checks.push(bone_check(inp));
    let mut floor = floor_check(inp);
    let uneven_ground =
        floor.status == Status::Fail && rise_m_s.is_some_and(|v| v.abs() <= STANCE_RISE_M_S);
    if uneven_ground {
        // The lowest point moves but each stance stands still: the ground is not level.
        floor.status = Status::CannotJudge;
        floor.detail = format!(
            "{}, while the planted feet stay at their level (mean vertical speed {:.3} m/s, \
             ≤ {STANCE_RISE_M_S}): {UNEVEN}",
            floor.detail,
            rise_m_s.unwrap_or(f64::NAN)
        );
        float.status = Status::CannotJudge;
        float.detail = format!("{UNEVEN} (the floor is the lowest of the trial)");
    }
    checks.insert(checks.len() - 1, float);
    checks.push(floor);
    Physics {
        checks,
        uneven_ground,
    }
}

/// Stance feet on the floor (40 mm for a 0.9 m leg, in proportion to the leg). Whether a
/// planted foot slides or lifts is `planted`'s.
fn stance_on_floor_check(inp: &Input) -> Check {
    let size = inp.leg_m / 0.9;
    let float_m = 0.04 * size;
    let mut float = Builder::new(
        CheckId::StanceFootOnFloor,
        "a foot in stance is on the floor",
        &format!(
            "lowest point ≤ {:.0} mm above the floor at mid-stance (4.4 % of the leg)",
            float_m * 1000.0
        ),
        "the motion's own floor (the feet's lowest points); the margin covers markers on the shoe",
        true,
    );
    for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
        let c = if k == 0 {
            &inp.contacts.left
        } else {
            &inp.contacts.right
        };
        // Each foot's own stances, where that foot's state is detected (the other foot's
        // events do not bound them: a foot whose stances the detectors miss leaves the other
        // foot's still judged).
        // Inside the frames the laws of physics are checked on: where every marker the model
        // reads observes the body (a foot's markers seen before the legs are modelled are no
        // stance of a modelled body).
        let own = inp.span_of(&[if k == 0 {
            &inp.events.left
        } else {
            &inp.events.right
        }]);
        let physics = inp.physics_span();
        let own = own.start.max(physics.start)
            ..own.end.min(physics.end).max(own.start.max(physics.start));
        for r in super::planted::runs(own.end, |i| {
            i >= own.start && c[i].is_some_and(|s| (0.3..=0.6).contains(&s))
        }) {
            if r[1] < r[0] + 2 {
                continue;
            }
            let h = min((r[0]..=r[1]).map(|i| inp.foot_low_m[k][i])) - inp.floor_m;
            float.item(r, h * 1000.0, h <= float_m, || {
                format!(
                    "{side:?} stance at frames {}–{}: {:.0} mm above the floor",
                    r[0],
                    r[1],
                    h * 1000.0
                )
            });
        }
    }
    float.done("no mid-stance frames")
}

/// What is said when the ground is not level.
pub const UNEVEN: &str =
    "the ground is not level (stairs or a slope): the checks are made for level ground";
/// The stance feet's mean vertical speed at mid-stance that still means standing on the
/// ground (a body floating up at a tenth of a metre per second lifts them by that).
pub const STANCE_RISE_M_S: f64 = 0.03;

/// The ground does not move: the feet's lowest point over each second of the trial stays at one
/// level. A body floating up or sinking moves it; so would a slope or stairs, which the checks
/// are not made for.
fn floor_check(inp: &Input) -> Check {
    let bound = FLOOR_DRIFT_LEG * inp.leg_m;
    let mut b = Builder::new(
        CheckId::FloorIsLevel,
        "the ground does not move: the feet's lowest point stays at one level",
        &format!(
            "the lowest point of each second within {:.0} mm of the others ({:.0} % of the leg)",
            bound * 1000.0,
            FLOOR_DRIFT_LEG * 100.0
        ),
        "physics: a level floor (a body floating up lifts its lowest point with it)",
        true,
    );
    let span = inp.span(false);
    let window = (inp.rate_hz.round() as usize).max(1);
    let mut lows: Vec<(usize, f64)> = Vec::new();
    let mut a = span.start;
    while a + window <= span.end {
        // Only a second that holds both feet at (nearly) every frame: at the edges of the
        // markers' visibility a second may hold just a swing.
        let tracked = (a..a + window)
            .filter(|&i| inp.foot_low_m[0][i].is_finite() && inp.foot_low_m[1][i].is_finite())
            .count();
        if tracked * 10 >= window * 9 {
            let m = min((a..a + window).flat_map(|i| [inp.foot_low_m[0][i], inp.foot_low_m[1][i]]));
            if m.is_finite() {
                lows.push((a, m));
            }
        }
        a += window;
    }
    if lows.len() >= 2 {
        let lo = min(lows.iter().map(|x| x.1));
        let hi = max(lows.iter().map(|x| x.1));
        let range = hi - lo;
        let at = |v: f64| lows.iter().find(|x| x.1 == v).map_or(0, |x| x.0);
        b.item(
            [span.start, span.end - 1],
            range * 1000.0,
            range <= bound,
            || {
                format!(
                    "the feet's lowest point moves by {:.0} mm (frame {} to frame {})",
                    range * 1000.0,
                    at(lo),
                    at(hi)
                )
            },
        );
    }
    b.done("fewer than two seconds with both feet tracked between the trimmed ends")
}

/// Bones keep their length: a segment between two centres changes length only by what the skin
/// and the markers on it move (soft-tissue artefact: centimetres over a gait cycle, millimetres
/// from one frame to the next), never suddenly. A landmark that jumps (a teleported pelvis, a
/// swapped label) changes it by centimetres in one frame.
fn bone_check(inp: &Input) -> Check {
    let bound = BONE_JUMP_LEG * inp.leg_m;
    let mut b = Builder::new(
        CheckId::BonesKeepTheirLength,
        "bones keep their length: no segment stretches or shrinks suddenly",
        &format!("≤ {:.0} mm from one frame to the next ({:.1} % of the leg)", bound * 1000.0, BONE_JUMP_LEG * 100.0),
        "rigid bones; soft-tissue artefact moves markers by centimetres over a cycle (Leardini et al. 2005, Gait & Posture 21:212)",
        true,
    );
    for (name, jump, at) in inp.length_jumps {
        b.item([*at, *at], jump * 1000.0, *jump <= bound, || {
            format!("{name}: {:.0} mm at frame {at}", jump * 1000.0)
        });
    }
    b.done("no rigid segment")
}
