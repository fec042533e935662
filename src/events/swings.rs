//! Stances the detectors merged: where the events keep a foot down while its own kinematics
//! show a swing — neither of its two points (heel, toe) slow, both above their floors — for as
//! long as a swing lasts, the toe off and heel strike the detectors missed are added at the
//! swing's first and last frames. A slow walk whose toes barely clear the floor, or a turn, can
//! make a detector that follows the toe's forward position miss a step.

use glam::DVec3;

use super::{Events, FootEvents, Input};
use crate::kinematics::signal::percentile;

/// What makes a swing, in the analysis' own terms: the slower point faster than `slow_m_s`
/// (relative to `belt_m_s`), both points more than `up_m` above their floors (each point's 5th
/// percentile height), for `min_s` or more.
#[derive(Clone, Copy, Debug)]
pub struct SwingRule {
    pub belt_m_s: DVec3,
    pub slow_m_s: f64,
    pub up_m: f64,
    pub min_s: f64,
}

/// Adds to `events` the toe off and heel strike of every swing the rule finds inside a stance
/// they give; returns how many swings were found (0: the events are left as they were).
pub fn complete(events: &mut Events, input: &Input, rule: &SwingRule) -> usize {
    let mut found = 0;
    for (foot, ev) in [
        (&input.left, &mut events.left),
        (&input.right, &mut events.right),
    ] {
        let swinging = swinging(&foot.heel, &foot.toe, input, rule);
        found += complete_foot(ev, &swinging, input, rule);
    }
    found
}

/// Per frame: the foot swings (`Some(true)`), stands or rolls (`Some(false)`), or is not
/// observed (`None`: a point unknown there or beside it).
fn swinging(heel: &[DVec3], toe: &[DVec3], input: &Input, rule: &SwingRule) -> Vec<Option<bool>> {
    let n = heel.len().min(toe.len());
    let up = input.up;
    let floor = |p: &[DVec3]| percentile(p.iter().map(|x| x.dot(up)).collect(), 0.05);
    let (fh, ft) = (floor(heel), floor(toe));
    let rate = input.rate_hz;
    let speed =
        |p: &[DVec3], i: usize| ((p[i + 1] - p[i - 1]) * (rate / 2.0) - rule.belt_m_s).length();
    (0..n)
        .map(|i| {
            if i == 0 || i + 1 >= n {
                return None;
            }
            let slowest = speed(heel, i).min(speed(toe, i));
            let high = (heel[i].dot(up) - fh).min(toe[i].dot(up) - ft);
            (slowest.is_finite() && high.is_finite())
                .then_some(slowest > rule.slow_m_s && high > rule.up_m)
        })
        .collect()
}

fn complete_foot(
    ev: &mut FootEvents,
    swinging: &[Option<bool>],
    input: &Input,
    rule: &SwingRule,
) -> usize {
    let rate = input.rate_hz;
    let frame = |t: f64| input.frame_at(t).round();
    let min_frames = (rule.min_s * rate).round().max(2.0) as usize;
    let n = swinging.len();
    let mut added: Vec<(f64, f64)> = Vec::new();
    for &hs in &ev.heel_strike {
        // The stance: to the first toe off after the heel strike, with no heel strike between.
        let Some(&to) = ev.toe_off.iter().find(|&&t| t > hs) else {
            continue;
        };
        if ev.heel_strike.iter().any(|&h| h > hs && h < to) {
            continue;
        }
        let (a, b) = (
            frame(hs).max(0.0) as usize,
            (frame(to).max(0.0) as usize).min(n),
        );
        // Only a stance the foot is seen through: one across an unobserved stretch (the
        // subject out of view) is the detectors' guess, not a merged step.
        if a >= b || swinging[a..b].iter().any(Option::is_none) {
            continue;
        }
        let mut i = a;
        while i < b {
            if swinging[i] == Some(true) {
                let s = i;
                while i < b && swinging[i] == Some(true) {
                    i += 1;
                }
                if i - s >= min_frames && s > a && i < b {
                    added.push((input.time(s as f64), input.time((i - 1) as f64)));
                }
            } else {
                i += 1;
            }
        }
    }
    for &(off, strike) in &added {
        ev.toe_off.push(off);
        ev.heel_strike.push(strike);
    }
    ev.toe_off.sort_by(f64::total_cmp);
    ev.heel_strike.sort_by(f64::total_cmp);
    added.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scripted walk's own events, one toe off and the heel strike after it dropped: the
    /// two are found again within a frame or two; the whole events are left as they are.
    #[test]
    fn a_missed_step_is_found_again() {
        let (input, truth) = crate::events::scripted_walk(6.0, 100.0);
        let rule = SwingRule {
            belt_m_s: DVec3::ZERO,
            slow_m_s: 0.5,
            up_m: 0.0225,
            min_s: 0.15,
        };
        let mut whole = truth.clone();
        assert_eq!(complete(&mut whole, &input, &rule), 0);
        assert_eq!(whole, truth);
        let mut cut = truth.clone();
        let k = cut.left.toe_off.iter().position(|&t| t > 2.0).unwrap();
        let off = cut.left.toe_off.remove(k);
        let j = cut.left.heel_strike.iter().position(|&t| t > off).unwrap();
        let strike = cut.left.heel_strike.remove(j);
        assert_eq!(complete(&mut cut, &input, &rule), 1);
        assert_eq!(cut.left.toe_off.len(), truth.left.toe_off.len());
        let (got_off, got_strike) = (cut.left.toe_off[k], cut.left.heel_strike[j]);
        // The swing is read where the foot is up by `up_m` and moving: a few frames inside
        // the true toe off and heel strike.
        assert!(
            (got_off - off).abs() < 0.1 && got_off >= off,
            "{got_off} {off}"
        );
        assert!(
            (got_strike - strike).abs() < 0.1 && got_strike <= strike,
            "{got_strike} {strike}"
        );
        assert_eq!(cut.right, truth.right);
    }
}
