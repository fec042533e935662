//! Standing bouts get the standing check (issue 24): where the body stands, the foot it stands
//! on stays where it is (`standing_foot_still`). Real standing passes; a standing body that
//! glides or sinks fails it.

mod common;

use common::{data, open_shared};
use glam::DVec3;
use locoproof::dynamics::analysis::{self, Analysis, AnalysisOptions, CheckId, Status, Verdict};
use locoproof::io::{self, OpenOptions};
use locoproof::trial::Trial;

fn open(name: &str) -> Trial {
    io::open(&data(name), &OpenOptions::default()).unwrap()
}

fn standing_check(a: &Analysis) -> &locoproof::dynamics::analysis::Check {
    a.validation
        .checks
        .iter()
        .find(|c| c.id == CheckId::StandingFootStill)
        .unwrap()
}

/// Every marker (and a skeleton's every joint) moved by `offset(time)`.
fn moved(t: &Trial, offset: impl Fn(f64) -> DVec3) -> Trial {
    let mut out = t.clone();
    for f in 0..t.frames() {
        let d = offset(t.frame_time_s(f));
        for k in 0..t.markers.count() {
            out.markers.set(f, k, t.markers.at(f, k) + d);
        }
        if let (Some(sk), Some(o)) = (&t.skeleton, out.skeleton.as_mut()) {
            let j = sk.joints.len();
            for k in 0..j {
                o.world_from_joint[f * j + k].translation += d;
            }
        }
    }
    out
}

/// Real standing on markers: subject01's and Hamner's static trials (in-sample: the bound was
/// set on them) pass the check, valid. On skeletons (CMU 131_01, in-sample; 131_02, 142_08 and
/// the Adelaide step-up, out of sample) the check is reported, not judged (a skeleton's feet are
/// joints), and never the reason for the verdict.
#[test]
fn real_standing_keeps_a_foot_still() {
    let cases = [
        ("subject01 static", open("subject01_static.trc"), true),
        ("Hamner static", open("hamner/subject02_static.trc"), true),
        ("131_01", open("131_01.bvh"), false),
        (
            "131_02",
            open_shared("bvh-locomotion/cmu_131_02_start_walk_stop_metres.bvh"),
            false,
        ),
        (
            "142_08",
            open_shared("bvh-locomotion/cmu_142_08_walk_happy_turns.bvh"),
            false,
        ),
        (
            "Adelaide step-up",
            open_shared("bvh-locomotion/adelaide_louise_stepup.bvh"),
            false,
        ),
    ];
    let mut failed = Vec::new();
    for (what, t, markers) in &cases {
        let a = analysis::analyze(t, &AnalysisOptions::default()).unwrap();
        let c = standing_check(&a);
        eprintln!(
            "{what}: {:?} value {:?} over {} stretch(es): {}; verdict {:?} {:?}",
            c.status,
            c.value,
            c.frames.len(),
            c.detail,
            a.validation.verdict,
            a.validation.reasons
        );
        if c.frames.is_empty() {
            failed.push(format!("{what}: no standing stretch judged: {}", c.detail));
        }
        if *markers {
            if c.status != Status::Pass || a.validation.verdict != Verdict::Valid {
                failed.push(format!("{what}: {:?} {}", c.status, c.detail));
            }
        } else if a.validation.reasons.iter().any(|r| r.contains(&c.name)) {
            failed.push(format!(
                "{what}: judged on a skeleton: {:?}",
                a.validation.reasons
            ));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

/// A standing body that glides (every marker carried at 0.1 m/s over the floor: slower than the
/// 0.15 m/s the bouts call standing, and than the 0.25 m/s planted feet may skate) or sinks
/// (0.05 m/s into the floor: under the planted feet's 0.1 m/s): subject01's and Hamner's static
/// trials. The standing check fails, and the motion is not valid by it.
#[test]
fn a_standing_body_that_glides_or_sinks_is_not_valid() {
    for (what, t) in [
        ("subject01 static", open("subject01_static.trc")),
        ("Hamner static", open("hamner/subject02_static.trc")),
    ] {
        let up = t.vertical_axis.unit();
        let along = if up.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
        let along = (along - up * along.dot(up)).normalize();
        let t0 = t.frame_time_s(0);
        for (how, v) in [("glides", along * 0.1), ("sinks", -up * 0.05)] {
            let m = moved(&t, |s| v * (s - t0));
            let a = analysis::analyze(&m, &AnalysisOptions::default()).unwrap();
            let c = standing_check(&a);
            eprintln!(
                "{what} {how}: {:?} {:?} {}; {:?} {:?}",
                c.status, c.value, c.detail, a.validation.verdict, a.validation.reasons
            );
            assert_eq!(c.status, Status::Fail, "{what} {how}: {}", c.detail);
            assert_eq!(a.validation.verdict, Verdict::NotValid, "{what} {how}");
            assert!(
                a.validation.reasons.iter().any(|r| r.contains(&c.name)),
                "{what} {how}: {:?}",
                a.validation.reasons
            );
        }
    }
}
