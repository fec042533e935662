//! The verdict, tested both ways: real captures from several labs are judged valid (or "cannot
//! judge" with a reason that is true), and motions made implausible are judged not valid, each
//! by the check meant to catch it.

mod common;

use common::data;
use glam::DVec3;
use locoproof::adapt::{self, Param};
use locoproof::dynamics::analysis::{self, Analysis, AnalysisOptions, Status, Verdict};
use locoproof::dynamics::gait::GaitKind;
use locoproof::io::{self, OpenOptions};
use locoproof::trial::{Side, Trial};

/// The capture: the trial with its ground reactions (its own or its `_grf.mot`'s).
fn open(name: &str) -> Trial {
    io::open_capture(&data(name), None, &OpenOptions::default()).unwrap()
}

fn analyse(t: &Trial, opts: &AnalysisOptions) -> Analysis {
    analysis::analyze(t, opts).unwrap()
}

/// The motion alone, its plates withheld.
fn bare(t: &Trial) -> Trial {
    t.clone().without_plates()
}

fn failing(a: &Analysis) -> Vec<&'static str> {
    a.validation
        .checks
        .iter()
        .filter(|c| c.status == Status::Fail)
        .map(|c| c.id.as_str())
        .collect()
}

/// Asserts that a motion is not valid and that `check` is among the failures.
fn not_valid_by(a: &Analysis, check: &str) {
    assert_eq!(
        a.validation.verdict,
        Verdict::NotValid,
        "{:?}",
        a.validation.reasons
    );
    assert!(
        failing(a).contains(&check),
        "expected {check} to fail, failing: {:?}",
        failing(a)
    );
}

/// subject01 (treadmill; the embedded sample, no static trial beside it: generic offsets),
/// walking2 (overground), and two c3d.org trials of other labs: a Plug-in Gait lower body whose
/// plate moments are N·mm labelled N·m, and a Helen Hayes set with a sacrum marker. All valid.
#[test]
fn real_walks_are_valid() {
    for name in [
        "subject01_walk1.trc",
        "walking2.c3d",
        "corpus/sample_03__gait-pig-nz.c3d",
        "corpus/sample_10__TYPE-2a.c3d",
    ] {
        let t = open(name);
        let a = analyse(&t, &AnalysisOptions::default());
        assert_eq!(a.validation.gait.kind, GaitKind::Walking, "{name}");
        assert_eq!(
            a.validation.verdict,
            Verdict::Valid,
            "{name}: {:?}",
            a.validation.reasons
        );
    }
}

/// Hamner's treadmill run is recognised as a run and judged by the running checks: events on
/// both feet within one missed contact of the plates, the vertical force within 12 % BW of the
/// plates over the stance frames they measure (per foot), no force in flight, valid.
#[test]
fn the_run_is_judged_as_a_run() {
    let t = open("hamner/subject02_running.trc");
    let a = analyse(&t, &AnalysisOptions::default());
    assert_eq!(a.validation.gait.kind, GaitKind::Running);
    assert_eq!(
        a.validation.verdict,
        Verdict::Valid,
        "{:?}",
        a.validation.reasons
    );
    let plates = a.measured.as_ref().unwrap();
    for side in [Side::Left, Side::Right] {
        let contacts = plates
            .contacts
            .iter()
            .filter(|c| c.side == Some(side))
            .count();
        let strikes = a.events.foot(side).heel_strike.len();
        assert!(
            strikes + 1 >= contacts,
            "{side:?}: {strikes} heel strikes for {contacts} plate contacts"
        );
    }
    let r = a.validation.rmse.as_ref().unwrap();
    assert!(r.left_bw[0] < 0.12 && r.right_bw[0] < 0.12, "{r:?}");
    assert!(r.left_frames > 150 && r.right_frames > 150, "{r:?}");
    // Flight: the estimate carries nothing with both feet off the ground.
    let flight: Vec<usize> = (0..a.time_s.len())
        .filter(|&i| a.contacts.left[i].is_none() && a.contacts.right[i].is_none())
        .collect();
    assert!(flight.len() > 40, "{} flight frames", flight.len());
    for i in flight {
        assert_eq!(a.estimate.left_n[i] + a.estimate.right_n[i], DVec3::ZERO);
    }
    let ids: Vec<&str> = a.validation.checks.iter().map(|c| c.id.as_str()).collect();
    for id in [
        "vertical_peak_running",
        "stance_share_running",
        "flight_is_free_fall",
    ] {
        assert!(ids.contains(&id), "{id} in {ids:?}");
    }
}

/// A standing trial is said to be one: the gait literature's checks are not made, the laws of
/// physics judge it (its feet planted and still, the ground pushing): valid, with a note that
/// says so.
#[test]
fn a_static_trial_is_standing() {
    let t = io::open(&data("subject01_static.trc"), &OpenOptions::default()).unwrap();
    let a = analyse(&t, &AnalysisOptions::default());
    assert_eq!(a.validation.gait.kind, GaitKind::Standing);
    assert_eq!(
        a.validation.verdict,
        Verdict::Valid,
        "{:?}",
        a.validation.reasons
    );
    assert!(
        a.validation.notes.iter().any(|n| n.contains("standing")),
        "{:?}",
        a.validation.notes
    );
    for c in &a.validation.checks {
        assert_ne!(
            c.family(),
            locoproof::dynamics::verdict::Family::Literature,
            "{}",
            c.id
        );
    }
}

/// The same walk played 1.5 and 2 times too fast: a cadence no walker has. The adapted motion
/// is judged on the original's frames; where those hold fewer than two heel strikes (walking2:
/// its markers are missing at the ends) the cadence cannot be judged on the original either,
/// and the fast motion is still not valid by its forces.
#[test]
fn a_walk_played_too_fast_is_not_valid() {
    use locoproof::dynamics::analysis::CheckId;
    let mut judged_on = Vec::new();
    for name in ["subject01_walk1.trc", "walking2.c3d"] {
        let t = open(name);
        let opts = AnalysisOptions::default();
        let original = analyse(&t, &opts);
        let cadence = |a: &Analysis| {
            a.validation
                .checks
                .iter()
                .find(|c| c.id == CheckId::Cadence)
                .map(|c| c.status)
        };
        let judged = cadence(&original) == Some(Status::Pass);
        if judged {
            judged_on.push(name);
        }
        let mut aopts = opts.clone();
        aopts.model.subject.mass_kg = Some(original.model.body.mass_kg);
        for speed in [1.5, 2.0] {
            let ad = adapt::adapt(
                &original.model,
                &t,
                Param::Speed,
                speed,
                &aopts,
                original.up,
                original.progression,
            )
            .unwrap();
            let a = analysis::analyze_model(&ad.trial, ad.model, &aopts).unwrap();
            if judged {
                not_valid_by(&a, "cadence");
            } else {
                assert_eq!(cadence(&a), cadence(&original), "{name} × {speed}");
                assert_eq!(
                    a.validation.verdict,
                    Verdict::NotValid,
                    "{name} × {speed}: {:?}",
                    a.validation.reasons
                );
            }
        }
    }
    assert!(!judged_on.is_empty(), "no trial's cadence is judged");
}

/// Moves markers by `offset(frame)` (labels chosen by `which`).
fn moved(t: &Trial, which: impl Fn(&str) -> bool, offset: impl Fn(usize) -> DVec3) -> Trial {
    let mut t = t.clone();
    for k in 0..t.markers.count() {
        if !which(&t.markers.labels[k]) {
            continue;
        }
        for f in 0..t.frames() {
            let p = t.markers.at(f, k);
            t.markers.set(f, k, p + offset(f));
        }
    }
    t
}

fn subject01() -> (Trial, AnalysisOptions) {
    let t = open("subject01_walk1.trc");
    assert!(
        t.ground_reactions_file.is_some(),
        "the GRF beside the markers"
    );
    let mut opts = AnalysisOptions::default();
    opts.model.subject.mass_kg = Some(72.6);
    (t, opts)
}

// The motions below are made implausible the way an adaptation would make them: they have no
// plates of their own (with the original's plates, a motion that disagrees with them is "cannot
// judge": the analysis cannot tell a bad motion from bad markers).

/// The pelvis markers teleported 5 cm up in one frame (and staying there): the thighs and the
/// hips' width jump in length in that frame.
#[test]
fn a_teleported_pelvis_is_not_valid() {
    let (t, opts) = subject01();
    let up = t.vertical_axis.unit();
    let jumped = moved(
        &t,
        |l| l.contains("ASIS") || l.contains("Sacral"),
        |i| if i >= 75 { up * 0.05 } else { DVec3::ZERO },
    );
    assert_eq!(analyse(&bare(&t), &opts).validation.verdict, Verdict::Valid);
    let a = analyse(&bare(&jumped), &opts);
    not_valid_by(&a, "bones_keep_their_length");
    // With the original's plates too: what the markers do decides.
    let a = analyse(&jumped, &opts);
    not_valid_by(&a, "bones_keep_their_length");
}

/// One foot sliding forward at 0.5 m/s while it is on the ground (its stance frames by the
/// original analysis): the stance foot moves.
#[test]
fn a_sliding_foot_is_not_valid() {
    let (t, opts) = subject01();
    let original = analyse(&t, &opts);
    let stance: Vec<bool> = original
        .contacts
        .right
        .iter()
        .map(Option::is_some)
        .collect();
    let prog = original.progression;
    let rate = t.point_rate_hz;
    // The drift accumulates over each stance and stays (the foot ends where it slid to).
    let mut drift = vec![0.0; t.frames()];
    for i in 1..t.frames() {
        drift[i] = drift[i - 1] + if stance[i] { 0.5 / rate } else { 0.0 };
    }
    let slid = moved(
        &t,
        |l| {
            l.starts_with("R.")
                && (l.contains("Heel") || l.contains("Toe") || l.contains("Midfoot"))
        },
        |i| prog * drift[i],
    );
    let a = analyse(&bare(&slid), &opts);
    // On a treadmill the belt's speed is the stance feet's median: a foot that slides drags
    // it, so the slide shows against the belt on one foot or the other.
    not_valid_by(&a, "stance_foot_still");
}

/// The whole body floating upward at 0.1 m/s: a constant velocity needs no force, but the feet
/// leave the floor (it is no walk then, but the level ground still judges it).
#[test]
fn a_floating_body_is_not_valid() {
    let (t, opts) = subject01();
    let up = t.vertical_axis.unit();
    let rate = t.point_rate_hz;
    let floating = moved(&bare(&t), |_| true, |i| up * (0.1 * i as f64 / rate));
    let a = analyse(&floating, &opts);
    not_valid_by(&a, "floor_is_level");
}

/// The mass given twice the subject's: the plates weigh half of it.
#[test]
fn a_doubled_mass_is_not_valid() {
    let (t, mut opts) = subject01();
    opts.model.subject.mass_kg = Some(2.0 * 72.6);
    let a = analyse(&t, &opts);
    not_valid_by(&a, "body_weight_vs_plates");
}

/// The two feet's ground-reaction records swapped (the .mot's right under the left foot and the
/// reverse): each record then carries a foot that the motion has in the air.
#[test]
fn swapped_plates_are_not_valid() {
    let (mut t, opts) = subject01();
    for g in &mut t.ground_reactions {
        g.side = g.side.map(|s| {
            if s == Side::Left {
                Side::Right
            } else {
                Side::Left
            }
        });
    }
    let a = analyse(&t, &opts);
    not_valid_by(&a, "plates_under_their_foot");
}
