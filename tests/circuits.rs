//! Circuit-like trials (issue 24): real straight walks turned at one stance, two walks joined
//! by an unobserved gap into an out-and-back circuit (plates carried along), and real captures
//! that start and end standing or walk back and forth. Each is judged valid or "cannot judge",
//! never "not valid", with its steps found along the path.

mod common;

use common::{data, open_shared};
use glam::{DQuat, DVec3};
use locoproof::dynamics::analysis::{self, Analysis, AnalysisOptions, Verdict};
use locoproof::dynamics::bouts::BoutKind;
use locoproof::io::{self, OpenOptions};
use locoproof::trial::{GroundReaction, Trial};

fn open(name: &str) -> Trial {
    io::open(&data(name), &OpenOptions::default()).unwrap()
}

fn analyse(t: &Trial) -> Analysis {
    analysis::analyze(t, &AnalysisOptions::default()).unwrap()
}

fn heel_strikes(a: &Analysis) -> (usize, usize) {
    (
        a.events.left.heel_strike.len(),
        a.events.right.heel_strike.len(),
    )
}

fn measured_stances(a: &Analysis) -> usize {
    a.measured
        .as_ref()
        .map_or(0, |m| m.stances.iter().filter(|s| s.measured).count())
}

/// The centre of a foot (mean of its heel and toe centres), NaN where either is unknown.
fn foot(a: &Analysis, side: &str, i: usize) -> DVec3 {
    let c = &a.model.centres;
    match (
        c.get(i, &format!("{side}_heel")),
        c.get(i, &format!("{side}_toe")),
    ) {
        (Some(h), Some(t)) => (h + t) / 2.0,
        _ => DVec3::NAN,
    }
}

/// The single supports (foot, first, last) of 10 frames at least, inside the trial.
fn single_supports(a: &Analysis) -> Vec<(&'static str, usize, usize)> {
    let n = a.time_s.len();
    let single = |i: usize| match (a.contacts.left[i].is_some(), a.contacts.right[i].is_some()) {
        (true, false) => Some("l"),
        (false, true) => Some("r"),
        _ => None,
    };
    let mut runs: Vec<(&'static str, usize, usize)> = Vec::new();
    for i in 0..n {
        let s = single(i).filter(|s| foot(a, s, i).is_finite());
        match (runs.last_mut(), s) {
            (Some(r), Some(s)) if r.0 == s && r.2 + 1 == i => r.2 = i,
            (_, Some(s)) => runs.push((s, i, i)),
            _ => {}
        }
    }
    runs.retain(|r| r.2 > r.1 + 10 && r.1 > 0 && r.2 + 1 < n);
    runs
}

/// The walk's second half turned by `turn_rad` in all: from its middle single support on, the
/// body pivots at each single support about the stance foot (the centre of its heel and toe,
/// which stays where it stands) by an equal share, smoothly (the rate of turn sin² over the
/// single support); every frame after is carried by the turns made. Markers and skeleton
/// (a BVH's joints) alike; the trials used have no plates.
fn second_half_turned(t: &Trial, a: &Analysis, turn_rad: f64) -> (Trial, usize) {
    assert!(t.ground_reactions.is_empty(), "a trial without plates");
    let up = t.vertical_axis.unit();
    let mut runs = single_supports(a);
    let mid = runs.len() / 2;
    runs.drain(..mid);
    let per_run = turn_rad / runs.len() as f64;
    let tau = 2.0 * std::f64::consts::PI;
    let theta = |x: f64| per_run * (x - (tau * x).sin() / tau);
    let (mut rot, mut shift) = (DQuat::IDENTITY, DVec3::ZERO);
    let mut out = t.clone();
    let mut next = 0;
    for i in 0..t.frames() {
        if let Some(&(s, a0, b0)) = runs.get(next) {
            if (a0..=b0).contains(&i) {
                let x = |k: usize| (k - a0) as f64 / (b0 - a0) as f64;
                let d = if i == a0 {
                    0.0
                } else {
                    theta(x(i)) - theta(x(i - 1))
                };
                let pivot = rot * foot(a, s, i) + shift;
                let q = DQuat::from_axis_angle(up, d);
                rot = q * rot;
                shift = q * (shift - pivot) + pivot;
                if i == b0 {
                    next += 1;
                }
            }
        }
        for k in 0..t.markers.count() {
            out.markers.set(i, k, rot * t.markers.at(i, k) + shift);
        }
        if let (Some(sk), Some(o)) = (&t.skeleton, out.skeleton.as_mut()) {
            let m = glam::DAffine3::from_rotation_translation(rot, shift);
            let j = sk.joints.len();
            for k in 0..j {
                o.world_from_joint[i * j + k] = m * sk.world(i, k);
            }
        }
    }
    (out, runs.len())
}

/// A series shifted to start `before` samples later and hold `after` more samples, unloaded
/// outside its own (no force, no centre of pressure), its vectors moved by `q`, `shift`.
fn padded(
    g: &GroundReaction,
    before: usize,
    after: usize,
    q: DQuat,
    shift: DVec3,
) -> GroundReaction {
    let mut out = g.clone();
    let n = before + g.len() + after;
    out.force_n = vec![DVec3::ZERO; n];
    out.cop_m = vec![DVec3::NAN; n];
    out.free_moment_nm = vec![f64::NAN; n];
    for j in 0..g.len() {
        out.force_n[before + j] = q * g.force_n[j];
        out.cop_m[before + j] = q * g.cop_m[j] + shift;
        out.free_moment_nm[before + j] = g.free_moment_nm[j];
    }
    out
}

/// An out-and-back circuit from one walk: the walk, `gap_s` unobserved (the subject turns
/// round out of view), then the same walk back along a lane `lane_m` beside it (rotated by
/// 180° about the vertical). Each plate's record goes with its walk: the plates of the way
/// back are the originals moved with the walk (plates `fp3`, `fp4`, …), each unloaded while
/// the other walk is done.
fn out_and_back(t: &Trial, gap_s: f64, lane_m: f64) -> Trial {
    let up = t.vertical_axis.unit();
    let (n, k) = (t.frames(), t.markers.count());
    let seen: Vec<usize> = (0..n)
        .filter(|&f| (0..k).all(|m| t.markers.at(f, m).is_finite()))
        .collect();
    let mean = |f: usize| (0..k).map(|m| t.markers.at(f, m)).sum::<DVec3>() / k as f64;
    let (s, e) = (mean(seen[0]), mean(seen[seen.len() - 1]));
    let forward = (e - s - up * (e - s).dot(up)).normalize();
    let lateral = up.cross(forward);
    // 180° about the vertical through the path's middle, moved across by the lane.
    let q = DQuat::from_axis_angle(up, std::f64::consts::PI);
    let centre = (s + e) / 2.0;
    let shift = centre - q * centre + lateral * lane_m;
    let gap = (gap_s * t.point_rate_hz).round() as usize;
    let mut out = t.clone();
    out.path = None;
    out.analog = None;
    out.markers.frames = 2 * n + gap;
    out.markers.positions_m = t.markers.positions_m.clone();
    out.markers
        .positions_m
        .extend(std::iter::repeat_n(DVec3::NAN, gap * k));
    out.markers
        .positions_m
        .extend(t.markers.positions_m.iter().map(|p| q * *p + shift));
    let mut series = Vec::new();
    let mut plates = t.force_plates.clone();
    for g in &t.ground_reactions {
        let spf = g.len() / n;
        assert_eq!(g.len(), spf * n, "{}: whole samples per frame", g.name);
        series.push(padded(g, 0, (gap + n) * spf, DQuat::IDENTITY, DVec3::ZERO));
    }
    for (j, g) in t.ground_reactions.iter().enumerate() {
        let spf = g.len() / n;
        let mut back = padded(g, (gap + n) * spf, 0, q, shift);
        back.name = format!("fp{}", t.ground_reactions.len() + j + 1);
        series.push(back);
        if let Some(p) = t.force_plates.get(j) {
            let mut p = p.clone();
            for c in p.corners_m.iter_mut() {
                *c = q * *c + shift;
            }
            plates.push(p);
        }
    }
    out.ground_reactions = series;
    out.force_plates = plates;
    out
}

fn judged(a: &Analysis, what: &str) {
    let v = &a.validation;
    eprintln!(
        "{what}: {:?}, heel strikes {:?}, bouts {}; reasons {:?}",
        v.verdict,
        heel_strikes(a),
        locoproof::dynamics::bouts::describe(&a.bouts),
        v.reasons
    );
    assert_ne!(v.verdict, Verdict::NotValid, "{what}: {:?}", v.reasons);
}

/// Real straight walks (CMU 07_04, 07_05 and 12_01 from `../shared/data/bvh-locomotion`,
/// 0.89–0.97 m/s, 3.7–4.4 s; out of sample: none was looked at while the bouts or the local
/// direction were built) whose second half turns by 90° and by 180° (a U-turn), pivoting on the
/// stance foot at each single support from the middle one on (2–3 of them). Each is valid or
/// cannot judge, and keeps the original's heel strikes per foot: the events are found along
/// the turned path. Not here: CMU 69_02, not valid when straight (its first left stance brakes
/// by 0.06 BW and hardly propels), and walking2, whose one or two single supports in its second
/// half would pivot 45–90° each at 1.3 m/s (friction 1.21 at 90°: the physics speaking of the
/// synthetic pivot).
#[test]
fn a_walk_whose_second_half_turns_keeps_its_steps() {
    for name in [
        "cmu_07_04_slow_walk.bvh",
        "cmu_07_05_slow_walk.bvh",
        "cmu_12_01_walk.bvh",
    ] {
        let t = open_shared(&format!("bvh-locomotion/{name}"));
        let straight = analyse(&t);
        judged(&straight, &format!("{name} straight"));
        for deg in [90.0f64, 180.0] {
            let (c, stances) = second_half_turned(&t, &straight, deg.to_radians());
            let a = analyse(&c);
            judged(&a, &format!("{name} turned {deg}° over {stances} stances"));
            assert_eq!(heel_strikes(&a), heel_strikes(&straight), "{name} {deg}°");
        }
    }
}

/// walking2 (valid, its two plates measuring a stance each) out and back: the walk, 1 s out of
/// view, the walk back along a lane 2 m beside, its plates carried with it. Twice the heel
/// strikes, twice the measured stances, and the verdict of the walk alone.
#[test]
fn two_walks_joined_by_an_unobserved_gap_are_judged_as_each_alone() {
    let t = open("walking2.c3d");
    let one = analyse(&t);
    let c = out_and_back(&t, 1.0, 2.0);
    let a = analyse(&c);
    judged(&a, "walking2 out and back");
    let (l, r) = heel_strikes(&one);
    assert_eq!(heel_strikes(&a), (2 * l, 2 * r));
    assert_eq!(measured_stances(&a), 2 * measured_stances(&one));
    assert!(measured_stances(&one) > 0);
    assert_eq!(a.validation.verdict, one.validation.verdict);
    let kinds: Vec<BoutKind> = a.bouts.iter().map(|b| b.kind).collect();
    assert!(kinds.contains(&BoutKind::Unobserved), "{kinds:?}");
}

/// Real captures with standing ends or turnarounds, out of sample but 131_01 (looked at while
/// the bouts were built): CMU 131_01 and 131_02 (start, walk, stop; 131_02 stylised, mostly in
/// place), CMU 142_08 (back and forth, turning round four times, 25 s). Each is valid or cannot
/// judge, begins and ends with a standing bout (142_08 also stands at each turnaround: its
/// pelvis is slower than 0.15 m/s there), and every walking bout of 1.5 s or more holds a heel
/// strike of each foot — but 131_02's (Michael-Jackson-styled: 1.7 m in 10 s, the feet glide):
/// its right foot has 2 heel strikes in all, none in its 5.4 s walking bout (left: 5), which is
/// not asserted (the events are not this test's to change; said in docs/VALIDATION.md).
#[test]
fn real_walks_with_standing_ends_and_turns_are_judged() {
    let cases = [
        ("131_01", open("131_01.bvh"), true),
        (
            "131_02",
            open_shared("bvh-locomotion/cmu_131_02_start_walk_stop_metres.bvh"),
            false,
        ),
        (
            "142_08",
            open_shared("bvh-locomotion/cmu_142_08_walk_happy_turns.bvh"),
            true,
        ),
    ];
    let mut failed = Vec::new();
    for (what, t, steps) in &cases {
        let a = analyse(t);
        judged(&a, what);
        let kinds: Vec<BoutKind> = a.bouts.iter().map(|b| b.kind).collect();
        if kinds.first() != Some(&BoutKind::Standing) || kinds.last() != Some(&BoutKind::Standing) {
            failed.push(format!("{what}: not standing at both ends: {kinds:?}"));
        }
        for b in a
            .bouts
            .iter()
            .filter(|b| b.kind == BoutKind::Walking && b.end_s - b.start_s >= 1.5)
        {
            for (side, hs) in [
                ("left", &a.events.left.heel_strike),
                ("right", &a.events.right.heel_strike),
            ] {
                let n = hs
                    .iter()
                    .filter(|&&e| (b.start_s..=b.end_s).contains(&e))
                    .count();
                eprintln!(
                    "{what}: walking {:.2}–{:.2} s: {n} {side} heel strikes",
                    b.start_s, b.end_s
                );
                if n == 0 && *steps {
                    failed.push(format!(
                        "{what}: no {side} heel strike in walking {:.2}–{:.2} s",
                        b.start_s, b.end_s
                    ));
                }
            }
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}
