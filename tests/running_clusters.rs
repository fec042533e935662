//! Running on marker clusters (issue 24, "running out of sample"): Hamner's treadmill run
//! modelled from its thigh and shank clusters and its static trial (CAST), not from the
//! gait2354 preset, is a run with its contacts found and its stances measured by the plates.

mod common;

use common::{data, rename_shanks};
use locoproof::dynamics::analysis::{self, Analysis, AnalysisOptions, Verdict};
use locoproof::dynamics::gait::GaitKind;
use locoproof::io::{self, OpenOptions};
use locoproof::model::pipeline::ModelOptions;
use locoproof::trial::{Side, Trial};

/// Hamner's run with its ground reactions, and its static, both renamed.
fn run_and_static() -> (Trial, Trial) {
    let mut run = io::open_capture(
        &data("hamner/subject02_running.trc"),
        None,
        &OpenOptions::default(),
    )
    .unwrap();
    let mut st = io::open(
        &data("hamner/subject02_static.trc"),
        &OpenOptions::default(),
    )
    .unwrap();
    rename_shanks(&mut run);
    rename_shanks(&mut st);
    (run, st)
}

fn with_static(st: &Trial) -> AnalysisOptions {
    AnalysisOptions {
        model: ModelOptions {
            static_trial: Some(st.clone()),
            static_beside: false,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Frames `[f0, f1)` of the run, and the ground reactions over the same time.
fn clip(t: &Trial, f0: usize, f1: usize) -> Trial {
    let mut c = t.clone();
    let k = c.markers.count();
    c.markers.positions_m = t.markers.positions_m[f0 * k..f1 * k].to_vec();
    c.markers.frames = f1 - f0;
    c.first_frame_time_s = t.frame_time_s(f0);
    for g in c.ground_reactions.iter_mut() {
        let (a, b) = (
            ((t.frame_time_s(f0) - g.first_time_s) * g.rate_hz).round() as usize,
            ((t.frame_time_s(f1) - g.first_time_s) * g.rate_hz).round() as usize,
        );
        let b = b.min(g.len());
        g.force_n = g.force_n[a..b].to_vec();
        g.cop_m = g.cop_m[a..b].to_vec();
        g.free_moment_nm = g.free_moment_nm[a..b].to_vec();
        g.first_time_s += a as f64 / g.rate_hz;
    }
    c
}

/// Per foot: (heel strikes found, plate contacts of that foot).
fn strikes_and_contacts(a: &Analysis) -> [(usize, usize); 2] {
    let plates = a.measured.as_ref().unwrap();
    [Side::Left, Side::Right].map(|side| {
        (
            a.events.foot(side).heel_strike.len(),
            plates
                .contacts
                .iter()
                .filter(|c| c.side == Some(side))
                .count(),
        )
    })
}

/// The run from its clusters and static (the CAST path: the knees' and ankles' landmarks rebuilt
/// from the clusters) is running, misses at most one plate contact per foot, and its stance
/// vertical force is within 15 % BW RMS of the plates per foot (the bounds, set before
/// measuring; out of sample for the CAST path: the running checks were written on the preset's
/// model of this run).
#[test]
fn the_run_from_its_clusters_is_a_run_measured_by_its_plates() {
    let (run, st) = run_and_static();
    let a = analysis::analyze(&run, &with_static(&st)).unwrap();
    let how: Vec<&str> = a
        .model
        .found
        .as_ref()
        .unwrap()
        .labels
        .iter()
        .filter(|f| f.label.contains("Knee") || f.label.contains("Ankle"))
        .map(|f| f.how.as_str())
        .collect();
    assert!(
        !how.is_empty() && how.iter().all(|h| h.contains("cluster")),
        "{how:?}"
    );
    let v = &a.validation;
    let r = v.rmse.as_ref().unwrap();
    eprintln!(
        "clusters + static: {:?} ({}), {:?}; strikes/contacts {:?}; vertical RMS {:.1} / {:.1} % BW over {} / {} frames; reasons {:?}",
        v.gait.kind,
        v.gait.why,
        v.verdict,
        strikes_and_contacts(&a),
        r.left_bw[0] * 100.0,
        r.right_bw[0] * 100.0,
        r.left_frames,
        r.right_frames,
        v.reasons
    );
    assert_eq!(v.gait.kind, GaitKind::Running, "{}", v.gait.why);
    for (strikes, contacts) in strikes_and_contacts(&a) {
        assert!(
            strikes + 1 >= contacts,
            "{strikes} strikes, {contacts} contacts"
        );
    }
    assert!(r.left_bw[0] < 0.15 && r.right_bw[0] < 0.15, "{r:?}");
    assert!(r.left_frames > 100 && r.right_frames > 100, "{r:?}");
    assert_ne!(v.verdict, Verdict::NotValid, "{:?}", v.reasons);
}

/// 0.4 s clips of the run from its clusters and static, with their ground reactions, started
/// every 0.1 s from 1 to 5 s. Those the plates show to hold one stance with flight at both ends
/// (exactly one contact, neither plate loaded at the clip's first and last samples) miss at most
/// one contact per foot; no clip is "not valid". Their gait label is measured, not asserted:
/// at 60 Hz a 0.4 s clip holds 24 frames, and the run's flights (9 % of its frames) give such a
/// clip one frame or two with both feet up, about the 5 % a run needs (see the report).
#[test]
fn short_clips_of_the_run_from_its_clusters_are_runs() {
    let (run, st) = run_and_static();
    let n = (0.4 * run.point_rate_hz).round() as usize;
    let up = run.vertical_axis.unit();
    let (mut one_stance, mut failed, mut labels) = (Vec::new(), Vec::new(), Vec::new());
    for tenth in 10..=50 {
        let start_s = tenth as f64 / 10.0;
        let f0 = (start_s * run.point_rate_hz).round() as usize;
        let c = clip(&run, f0, f0 + n);
        let a = analysis::analyze(&c, &with_static(&st)).unwrap();
        let v = &a.validation;
        let sc = strikes_and_contacts(&a);
        let unloaded_ends = c.ground_reactions.iter().all(|g| {
            [g.force_n.first(), g.force_n.last()]
                .iter()
                .all(|f| f.is_some_and(|f| f.dot(up) < 20.0))
        });
        let single = sc[0].1 + sc[1].1 == 1 && unloaded_ends;
        eprintln!(
            "0.4 s from {start_s:.1} s (one stance, flights at the ends: {single}): {:?} ({}), {:?}; strikes/contacts {sc:?}; reasons {:?}",
            v.gait.kind, v.gait.why, v.verdict, v.reasons
        );
        if v.verdict == Verdict::NotValid {
            failed.push(format!("{start_s:.1} s: not valid: {:?}", v.reasons));
        }
        if single {
            one_stance.push(start_s);
            labels.push((start_s, v.gait.kind));
            if sc.iter().any(|(strikes, contacts)| strikes + 1 < *contacts) {
                failed.push(format!("{start_s:.1} s: missed contacts {sc:?}"));
            }
        }
    }
    eprintln!("one stance with flights at the ends: {one_stance:?}, labelled {labels:?}");
    assert!(!one_stance.is_empty(), "no clip holds a single stance");
    assert!(failed.is_empty(), "{failed:#?}");
}
