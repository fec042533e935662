//! The learned contact detector (`events::learned`): scored leave-one-lab-out on the visible
//! training data (plate contacts and the files' own events of `assets/events/data.tsv`), its
//! shipped weights reproduced by the training program, a malformed weights file refused, and
//! Table 1's learned row scored out of sample.
//!
//! The data list reads `../shared/data/gait-corpus` beside the clone (as CI has it); files it
//! cannot model are left out by the training program too (said on its stderr).

mod common;

use std::sync::OnceLock;

use common::data;
use locoproof::cli::train::{lolo_scores, pooled, training_trials, TrialScores};
use locoproof::events::learned::{self, Weights, WeightsError};
use locoproof::events::score::Score;
use locoproof::events::train::LabTrial;
use locoproof::events::SupportSet;

fn trials() -> &'static [LabTrial] {
    static T: OnceLock<Vec<LabTrial>> = OnceLock::new();
    T.get_or_init(|| {
        let list = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/events/data.tsv");
        training_trials(&list).unwrap().0
    })
}

fn shipped() -> &'static Weights {
    learned::shipped().expect("the shipped weights read")
}

fn missed(s: &Score) -> f64 {
    s.missing as f64 / s.contacts.max(1) as f64
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Per trial (each reference it has), the per-trial HS and TO MAE of `pick`.
fn per_trial(
    scores: &[TrialScores],
    pick: fn(&TrialScores) -> [&Option<Score>; 2],
) -> (Vec<f64>, Vec<f64>) {
    let all: Vec<&Score> = scores
        .iter()
        .flat_map(|t| pick(t).into_iter().flatten())
        .collect();
    (
        all.iter().map(|s| s.heel_strike_mae_ms).collect(),
        all.iter().map(|s| s.toe_off_mae_ms).collect(),
    )
}

/// Leave-one-lab-out (each trial detected by the model trained without its lab), pooled over
/// every trial of the data list: the learned detector against the plates' contacts and against
/// the files' own events, beside `best` (speed heel strikes, Zeni toe offs) on the same trials.
/// The first bounds (learned no worse than `best` in heel-strike MAE, toe-off MAE and missed
/// events, on both references) were written after the first leave-one-lab-out run (commit
/// f3266d6), the detector's design and options fixed before it. They held until the plates'
/// events were corrected (a plate contact's end lost to a noisy unloading gave gait-pig-nz's fp2
/// to the wrong foot; contacts far from both feet were given to the nearer): retrained on the
/// corrected labels with the same options, the learned heel strikes were worse than `best`'s
/// (plates 55.1 against 39.7 ms, file events 29.3 against 24.3). The plates' events then kept
/// clean strikes only (a plate's onset with the heel beside the plate is no heel strike: walking2's
/// two, TYPE-3's one); retrained with the same options: plates 43.4 against 40.2 ms, file events
/// 24.1 against 24.3, toe offs against the plates 29.4 against 66.4 ms, missed 1.0 against 2.0 %.
/// What held throughout is asserted; the heel strikes were held by regression bounds (46 and
/// 26 ms, a little above 43.4 and 24.1, set after measuring), now by `best`'s and 36 and 21 ms. Since each model's learning rate
/// and rounds are chosen by leave-one-lab-out over the labs it is trained on (nested for the
/// folds, 2026-12-25): plates HS 42.6 against 40.2 ms, TO 26.6 against 66.4, file events HS
/// 19.6 against 24.3; with the points' vertical accelerations among the features (the same day):
/// plates HS 33.9, TO 29.1, file events HS 19.7. Since a capture counts once (newwalk's markers
/// are TYPE-2a's; the second is left out of the training and of the scores, 2026-12-25):
/// plates HS 34.6 against 41.5, TO 28.7 against 68.8, file events HS 21.1 against 24.3. The
/// issue's absolute goals are `learned_meets_the_toe_off_and_missed_goals` and
/// `learned_reaches_the_issue_goals` (ignored: the heel strikes' is not reached).
#[test]
fn learned_leave_one_lab_out_no_worse_than_best() {
    let scores = lolo_scores(shipped(), trials());
    for (name, learned, best) in [
        (
            "plates",
            pooled(scores.iter().filter_map(|t| t.learned_plates.as_ref())),
            pooled(scores.iter().filter_map(|t| t.best_plates.as_ref())),
        ),
        (
            "file events",
            pooled(scores.iter().filter_map(|t| t.learned_visual.as_ref())),
            pooled(scores.iter().filter_map(|t| t.best_visual.as_ref())),
        ),
    ] {
        eprintln!(
            "{name}: learned {} events, missed {:.3}, HS {:.1} ms, TO {:.1} ms; best missed {:.3}, HS {:.1} ms, TO {:.1} ms",
            learned.contacts,
            missed(&learned),
            learned.heel_strike_mae_ms,
            learned.toe_off_mae_ms,
            missed(&best),
            best.heel_strike_mae_ms,
            best.toe_off_mae_ms
        );
        assert!(learned.contacts >= 15, "{name}: {learned:?}");
        assert_eq!(learned.contacts, best.contacts);
        assert!(missed(&learned) <= missed(&best), "{name}");
        if name == "plates" {
            assert!(learned.toe_off_mae_ms <= best.toe_off_mae_ms, "{name}");
        }
        // The heel strikes, worse than `best`'s from the correction until the accelerations
        // joined the features, below them since (33.9 against 40.2 ms, 19.7 against 24.3; a
        // capture counted once, 34.6 against 41.5, 21.1 against 24.3), and held by regression
        // bounds a little above (set after measuring them: 36 and 21 ms, the second 22 since the
        // duplicate capture left).
        assert!(
            learned.heel_strike_mae_ms < best.heel_strike_mae_ms,
            "{name}: learned heel strikes {:.1} ms against best's {:.1}",
            learned.heel_strike_mae_ms,
            best.heel_strike_mae_ms
        );
        let hs_bound_ms = if name == "plates" { 36.0 } else { 22.0 };
        assert!(
            learned.heel_strike_mae_ms <= hs_bound_ms,
            "{name}: learned heel strikes {:.1} ms",
            learned.heel_strike_mae_ms
        );
    }
    // Per trial (each reference a trial has), the medians the issue's goal counts: the learned
    // heel strikes below `best`'s (16.8 against 22.5 ms since the clean strikes, 13.2 since the
    // nested choice of options, 11.3 with the accelerations; a capture counted once, 16.2
    // against 26.2; asserted after measuring). Its toe offs were above `best`'s (Zeni's) until
    // the duplicate capture left (27.7, then 24.2, against 14.1), below since (12.0 against
    // 14.1): not asserted either way, the folds' choice of rounds moves them by more (VALIDATION).
    let (lh, lt) = per_trial(&scores, |t| [&t.learned_plates, &t.learned_visual]);
    let (bh, bt) = per_trial(&scores, |t| [&t.best_plates, &t.best_visual]);
    let (lh, lt, bh, bt) = (median(lh), median(lt), median(bh), median(bt));
    eprintln!("per-trial medians: learned HS {lh:.1} TO {lt:.1} ms; best HS {bh:.1} TO {bt:.1} ms");
    assert!(lh < bh, "learned HS median {lh:.1} against best's {bh:.1}");
    // Every listed lab with a modelled trial has its fold.
    for t in trials() {
        assert!(shipped().folds.iter().any(|f| f.lab == t.lab), "{}", t.lab);
    }
}

/// Issue 26's goals for events, leave-one-lab-out, over the trials of the data list (each capture
/// once, each reference it has): the medians over trials of heel-strike and toe-off MAE, ms, and
/// the share of the reference events missed, by the shipped weights.
fn issue_figures() -> (f64, f64, f64) {
    issue_figures_of(shipped())
}

/// [`issue_figures`] by any weights (their folds detect each trial).
fn issue_figures_of(weights: &Weights) -> (f64, f64, f64) {
    let scores = lolo_scores(weights, trials());
    let (hs, to) = per_trial(&scores, |t| [&t.learned_plates, &t.learned_visual]);
    let all = pooled(
        scores
            .iter()
            .flat_map(|t| [&t.learned_plates, &t.learned_visual])
            .filter_map(Option::as_ref),
    );
    let (hs, to) = (median(hs), median(to));
    eprintln!(
        "median HS {hs:.1} ms, TO {to:.1} ms, missed {:.3}",
        missed(&all)
    );
    (hs, to, missed(&all))
}

/// The toe-off and missed-event goals: median toe-off MAE ≤ 15 ms (11.4 since a plate out of
/// step with the motion is no label; 12.0 before), ≤ 2 % of the reference events missed (0.9 %).
/// Met by the shipped weights, trained on every second grid sample, and by the same training on
/// every third (14.9); on every sample 15.3 (`the_events_medians_on_other_grids`).
#[test]
fn learned_meets_the_toe_off_and_missed_goals() {
    let (_, to, missed) = issue_figures();
    assert!(to <= 15.0, "toe-off median {to:.1} ms");
    assert!(missed <= 0.02, "missed {missed:.3}");
}

/// The heel-strike goal: median heel-strike MAE ≤ 10 ms (12.2 since a plate out of step with the
/// motion is no label; 16.2 since a capture counts once; 11.3 before, with newwalk's motion
/// counted twice).
#[test]
#[ignore = "issue 26's heel-strike goal, not reached yet (see VALIDATION.md, learned detector)"]
fn learned_reaches_the_issue_goals() {
    let (hs, to, missed) = issue_figures();
    assert!(hs <= 10.0 && to <= 15.0 && missed <= 0.02);
}

/// How firm the events' medians are: the training program with its options as shipped but for
/// the stride of its samples (the shipped weights take every second grid sample, a choice made
/// for speed before any score, never tuned), on every sample and on every third. Measured
/// 2026-12-25, leave-one-lab-out as always, since a plate out of step with the motion is no label
/// (`a_plate_out_of_step_with_the_motion_is_no_label`): toe offs 15.3 and 14.9 ms against the
/// shipped 11.4, heel strikes 16.8 and 15.8 against 12.2, 0.9 % missed on each. Before, with
/// sub_labels' fp2 among the labels: toe offs 19.6 and 19.9 against 12.0, heel strikes 15.6 and
/// 15.0 against 16.2; the 13 per-trial toe-off MAEs had a gap between about 12 and 20 ms with
/// the median on its edge. Asserted: the heel-strike goal is missed on both other grids (and on
/// the shipped one: `learned_reaches_the_issue_goals`, ignored), and their toe offs are within
/// about a millisecond of the goal's 15 (bound set after measuring). Also measured once before,
/// with scratch switches, not asserted: the other half of the every-second grid, 17.9 / 18.1 ms
/// (HS / TO); an average of 2 or 4 models each trained on a share of every sample (bagging),
/// 16.6 / 17.1 and 18.0 / 19.9; the samples within 30–200 ms of a label's change weighted 1–4
/// times, HS 13.5–26.4.
#[test]
fn the_events_medians_on_other_grids() {
    let base = shipped().options;
    for stride in [1, 3] {
        let opts = locoproof::events::learned::TrainOptions { stride, ..base };
        let w = locoproof::events::train::train(trials(), &opts);
        let (hs, to, missed) = issue_figures_of(&w);
        eprintln!("stride {stride}: HS {hs:.1} ms, TO {to:.1} ms, missed {missed:.3}");
        assert!(to <= 16.0, "stride {stride}: toe-off median {to:.1} ms");
        assert!(hs > 10.0, "stride {stride}: heel-strike median {hs:.1} ms");
        assert!(missed <= 0.02, "stride {stride}: missed {missed:.3}");
    }
}

/// A plate out of step with the motion is no label and no reference: sub_labels' fp2 (its force
/// leads the markers by 117 ms, `accuracy::the_plates_keep_time_with_the_motion_but_one`) is
/// refused where the detectors' sources are opened (`report::files::event_sources`, which the
/// training program and Table 1 read), said in the trial's warnings, and its contacts are
/// gone from the plates' events; fp1 stays. walking2 keeps both plates. With it among the labels
/// the folds of the other labs learned its 0.1 s-early strikes: the issue's per-trial medians
/// were HS 16.2 / TO 12.0 ms, since HS 12.2 / TO 11.4 (subject01's heel strikes 16.2 → 6.0,
/// Hamner's run 40.8 → 31.5); Table 1's learned row against the plates, HS median 16.2 → 8.2.
#[test]
fn a_plate_out_of_step_with_the_motion_is_no_label() {
    use locoproof::report::files::event_sources;
    let sub = event_sources(
        &data("corpus/sample_04__sub_labels.c3d"),
        None,
        &Default::default(),
    )
    .unwrap();
    let g = |name: &str| {
        sub.trial
            .ground_reactions
            .iter()
            .find(|g| g.name == name)
            .unwrap()
    };
    assert!(g("fp2").refused() && !g("fp1").refused());
    assert!(
        sub.trial
            .warnings
            .iter()
            .any(|w| w.starts_with("fp2 refused for the events") && w.contains("out of step")),
        "{:?}",
        sub.trial.warnings
    );
    let t = trials()
        .iter()
        .find(|t| t.file.ends_with("sample_04__sub_labels.c3d"))
        .unwrap();
    let plates = t.plates.as_ref().unwrap();
    // fp1's right foot alone: its strike and toe off; fp2's left foot none.
    assert!(plates.left.heel_strike.is_empty() && plates.left.toe_off.is_empty());
    assert_eq!(plates.right.heel_strike.len(), 1);
    let w2 = event_sources(&data("walking2.c3d"), None, &Default::default()).unwrap();
    assert!(w2.trial.ground_reactions.iter().all(|g| !g.refused()));
    assert!(!w2.trial.warnings.iter().any(|w| w.contains("out of step")));
}

/// A capture counts once in the training and its scores: newwalk and TYPE-2a (c3d.org's sample
/// sets 06 and 10) hold the same markers to the bit, and the second listed is left out with the
/// first's name; no two training trials share a fingerprint.
#[test]
fn a_capture_listed_twice_counts_once() {
    let list = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/events/data.tsv");
    let (kept, skipped) = training_trials(&list).unwrap();
    let (file, why) = skipped
        .iter()
        .find(|(f, _)| f.ends_with("sample_10__TYPE-2a.c3d"))
        .expect("TYPE-2a left out");
    assert!(
        why.contains("the same markers as") && why.contains("sample_06__newwalk.c3d"),
        "{file}: {why}"
    );
    let mut prints: Vec<&str> = kept.iter().map(|t| t.fingerprint.as_str()).collect();
    prints.sort_unstable();
    let n = prints.len();
    prints.dedup();
    assert_eq!(prints.len(), n, "two training trials share their markers");
    assert!(kept
        .iter()
        .any(|t| t.file.ends_with("sample_06__newwalk.c3d")));
}

/// The shipped weights are what the training program makes from the data list with their own
/// options (no random draw anywhere: the same to the bit).
#[test]
fn shipped_weights_reproduce_from_the_training_program() {
    let w = shipped();
    let retrained = locoproof::events::train::train(trials(), &w.options);
    assert_eq!(retrained.trials, w.trials);
    assert_eq!(retrained.model, w.model);
    assert_eq!(retrained.folds, w.folds);
    assert_eq!(&retrained, w);
    assert!(!w.model.stumps.is_empty());
}

/// A malformed weights file is a clear error naming what is wrong, never a panic.
#[test]
fn malformed_weights_are_a_clear_error() {
    let good = serde_json::to_value(shipped()).unwrap();
    let e = Weights::from_json("{\"version\": 1, \"model\": [").unwrap_err();
    assert!(matches!(e, WeightsError::Json(_)), "{e}");
    assert!(e.to_string().contains("not valid JSON"), "{e}");
    let mut v = good.clone();
    v["version"] = 7.into();
    let e = Weights::from_json(&v.to_string()).unwrap_err();
    assert!(e.to_string().contains("version 7"), "{e}");
    let mut v = good.clone();
    v["features"][3] = "heel_colour@0ms".into();
    let e = Weights::from_json(&v.to_string()).unwrap_err();
    assert!(e.to_string().contains("first difference at 3"), "{e}");
    let mut v = good.clone();
    v["folds"][0]["model"]["stumps"][2]["feature"] = 9999.into();
    let e = Weights::from_json(&v.to_string()).unwrap_err();
    assert!(e.to_string().contains("stump 2 reads feature 9999"), "{e}");
    let mut v = good.clone();
    v["model"]["stumps"][0]["below"] = "NaN".into();
    assert!(Weights::from_json(&v.to_string()).is_err());
    // A trial it was not trained on gets the model of every lab.
    let (m, lab) = shipped().model_for("not a fingerprint");
    assert!(lab.is_none());
    assert_eq!(m, &shipped().model);
}

/// Events near a trial's ends: the window is clamped to the trial and the velocities' difference
/// shrunk there, so every grid time where the feet are seen has features, the first and last
/// included; and a transition one grid step from the start is an event.
#[test]
fn the_window_fits_at_the_trial_ends() {
    for t in trials() {
        let feet = learned::features(&t.input, &t.walk).expect("features");
        for (k, f) in feet.iter().enumerate() {
            let foot = if k == 0 {
                &t.input.left
            } else {
                &t.input.right
            };
            let rear = if foot.heel.iter().any(|p| p.is_finite()) {
                &foot.heel
            } else {
                &foot.ankle
            };
            let seen = |i: usize| {
                foot.toe[i].is_finite() && rear[i].is_finite() && t.input.pelvis[i].is_finite()
            };
            // The frames the window reaches from an end (its taps and differences: 80 ms).
            let n = t.input.pelvis.len();
            let reach = (0.08 * t.input.rate_hz).ceil() as usize + 1;
            if (0..reach).all(seen) {
                assert!(f.x[0].is_some(), "{} first frame", t.file);
            }
            if (n - reach..n).all(seen) {
                assert!(f.x.last().unwrap().is_some(), "{} last frame", t.file);
            }
        }
    }
    let times: Vec<f64> = (0..100).map(|k| k as f64 * learned::STEP_S).collect();
    let logits: Vec<Option<f64>> = (0..100)
        .map(|k| Some(if (1..60).contains(&k) { 1.0 } else { -1.0 }))
        .collect();
    let e = learned::foot_events(&times, &logits);
    assert_eq!(e.heel_strike.len(), 1);
    assert!(
        (e.heel_strike[0] - 0.5 * learned::STEP_S).abs() < 1e-12,
        "{e:?}"
    );
    assert!(
        (e.toe_off[0] - 59.5 * learned::STEP_S).abs() < 1e-12,
        "{e:?}"
    );
}

/// Table 1's learned row, on two trials of the training data, is the leave-one-lab-out one (the
/// same errors as the training program's folds give) and the table says so.
#[test]
fn table_one_scores_the_learned_row_out_of_sample() {
    let files = [data("subject01_walk1.trc"), data("walking2.c3d")];
    let table = locoproof::report::files::score_files(
        &files,
        SupportSet::HeelToe,
        "forceplate",
        &Default::default(),
    )
    .unwrap();
    assert_eq!(table.learned.held_out_trials, 2);
    assert_eq!(table.learned.unseen_trials, 0);
    assert_eq!(table.learned.held_out_labs.len(), 2);
    let row = table
        .methods
        .iter()
        .find(|m| m.method == "learned")
        .unwrap();
    let mine: Vec<&LabTrial> = trials()
        .iter()
        .filter(|t| t.file.ends_with("subject01_walk1.trc") || t.file.ends_with("walking2.c3d"))
        .collect();
    assert_eq!(mine.len(), 2);
    let scores: Vec<TrialScores> = mine
        .iter()
        .map(|t| {
            lolo_scores(shipped(), std::slice::from_ref(*t))
                .pop()
                .unwrap()
        })
        .collect();
    let lolo = pooled(scores.iter().filter_map(|t| t.learned_plates.as_ref()));
    assert_eq!(row.score.contacts, lolo.contacts);
    assert_eq!(row.score.missing, lolo.missing);
    assert!((row.score.heel_strike_mae_ms - lolo.heel_strike_mae_ms).abs() < 1e-9);
    assert!((row.score.toe_off_mae_ms - lolo.toe_off_mae_ms).abs() < 1e-9);
}
