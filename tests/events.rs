//! Support-phase detection: a scripted walk with known contacts, and the real trials scored
//! against their force-plate contacts.

mod common;

use common::data;
use locoproof::events::{self, score::Score, SupportSet, Thresholds};

/// Every contact of a scripted walk is found within one frame by speed, Zeni and `best`
/// (the foot stops dead at heel strike and leaves the floor at toe off).
#[test]
fn scripted_walk_contacts_to_the_frame() {
    let rate = 100.0;
    let (input, truth) = events::scripted_walk(6.0, rate);
    assert!(!input.walk().treadmill);
    for method in ["speed", "zeni", "best"] {
        let got =
            events::detect(&input, method, SupportSet::HeelToe, &Thresholds::default()).unwrap();
        let mut s = Score::default();
        s.add(&truth, &got, rate);
        assert_eq!(s.failures, 0, "{method}: {s:?}");
        assert!(s.contacts >= 20);
        for e in &s.errors_frames {
            assert!(e.abs() <= 1.0, "{method}: error {e} frames");
        }
    }
}

#[test]
fn force_threshold_contacts_are_exact() {
    use glam::DVec3;
    use locoproof::trial::{GroundReaction, Side};
    let rate = 1000.0;
    let force: Vec<DVec3> = (0..2000)
        .map(|i| {
            if (300..900).contains(&i) {
                DVec3::new(0.0, 0.0, 700.0)
            } else {
                DVec3::ZERO
            }
        })
        .collect();
    let g = GroundReaction {
        name: "fp1".into(),
        side: Some(Side::Left),
        rate_hz: rate,
        first_time_s: 1.0,
        cop_m: vec![DVec3::ZERO; force.len()],
        free_moment_nm: vec![0.0; force.len()],
        force_n: force,
    };
    let e = events::from_force(&[g], &[], DVec3::Z, 20.0, None);
    assert_eq!(e.left.heel_strike.len(), 1);
    assert!(
        (e.left.heel_strike[0] - 1.2990).abs() < 1e-3,
        "{:?}",
        e.left
    );
    assert!((e.left.toe_off[0] - 1.8990).abs() < 1e-3, "{:?}", e.left);
    assert!(e.right.heel_strike.is_empty());
}

#[test]
fn file_event_labels_are_read() {
    use locoproof::trial::{Event, Side};
    let ev = |label: &str, context, time_s| Event {
        label: label.into(),
        context,
        time_s,
        frame: 0,
    };
    let e = events::from_labels(&[
        ev("Foot Strike", Side::Left, 1.0),
        ev("Foot Off", Side::Right, 1.2),
        ev("RHS", Side::General, 1.5),
        ev("LTO", Side::General, 1.7),
        ev("Event", Side::General, 2.0),
    ]);
    assert_eq!(e.left.heel_strike, vec![1.0]);
    assert_eq!(e.right.toe_off, vec![1.2]);
    assert_eq!(e.right.heel_strike, vec![1.5]);
    assert_eq!(e.left.toe_off, vec![1.7]);
}

/// subject01 (treadmill, .mot GRF) and walking2 (overground, two plates) against force-plate
/// contacts: the automatic choice has no failure, heel strikes within 20 ms and toe offs within
/// 25 ms on average over both trials. 9 events: walking2's two plate onsets are not heel strikes
/// (each heel beside its plate then: `a_plate_onset_with_the_heel_beside_it_is_no_heel_strike`).
#[test]
fn real_trials_against_force_plates() {
    let files = [data("subject01_walk1.trc"), data("walking2.c3d")];
    let treadmill: Vec<bool> = files
        .iter()
        .map(|f| {
            locoproof::report::files::event_sources(f, None, &Default::default())
                .unwrap()
                .input
                .walk()
                .treadmill
        })
        .collect();
    assert_eq!(treadmill, vec![true, false]);
    let table = serde_json::to_value(
        locoproof::report::files::score_files(
            &files,
            SupportSet::HeelToe,
            "forceplate",
            &Default::default(),
        )
        .unwrap(),
    )
    .unwrap();
    let src =
        locoproof::report::files::event_sources(&files[0], None, &Default::default()).unwrap();
    let (chosen, _) = events::choose(&src.input);
    // A method's row of a score table.
    let row_of = |t: &serde_json::Value, m: &str| {
        t["methods"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["method"] == m)
            .unwrap()
            .clone()
    };
    let row = row_of(&table, chosen);
    assert_eq!(row["contacts"], 9);
    assert_eq!(row["failures"], 0, "{row}");
    assert!(row["heel_strike_mae_ms"].as_f64().unwrap() <= 20.0, "{row}");
    assert!(row["toe_off_mae_ms"].as_f64().unwrap() <= 25.0, "{row}");
    // The paper's speed method finds every contact too.
    let speed = row_of(&table, "speed");
    assert_eq!(speed["failures"], 0, "{speed}");
    // The printed Table 1: every time in ms (the trials' rates differ), one unit row under the
    // header, each method's row with its 10 columns, the count's plural said.
    let text = locoproof::report::score_text(&table);
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].ends_with(", 2 trials"), "{text}");
    assert_eq!(lines[2].split_whitespace().collect::<Vec<_>>(), ["ms"; 6]);
    assert!(!text.contains("fr)") && !text.contains("(s)"), "{text}");
    let speed_row = lines.iter().find(|l| l.starts_with("speed ")).unwrap();
    // method, events, failed, MAE, SD, HS MAE, TO MAE, HS med., TO med., SD norm.
    assert_eq!(speed_row.split_whitespace().count(), 10, "{text}");
    // The per-trial medians: each trial scored alone, the median of those that have the figure
    // (walking2 has no clean plate strike: no HS MAE), the upper of two as the table takes it.
    let alone: Vec<serde_json::Value> = files
        .iter()
        .map(|f| {
            serde_json::to_value(
                locoproof::report::files::score_files(
                    std::slice::from_ref(f),
                    SupportSet::HeelToe,
                    "forceplate",
                    &Default::default(),
                )
                .unwrap(),
            )
            .unwrap()
        })
        .collect();
    for m in ["speed", "zeni", "best"] {
        for (med, mae) in [
            ("heel_strike_trial_median_ms", "heel_strike_mae_ms"),
            ("toe_off_trial_median_ms", "toe_off_mae_ms"),
        ] {
            let each: Vec<f64> = alone
                .iter()
                .filter_map(|t| row_of(t, m)[mae].as_f64())
                .collect();
            assert!(!each.is_empty(), "{m} {mae}");
            let want = each.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let got = row_of(&table, m)[med].as_f64().unwrap();
            assert_eq!(got, want, "{m} {med}: {each:?}");
            // A trial's own median is its MAE.
            for t in &alone {
                assert_eq!(row_of(t, m)[med], row_of(t, m)[mae], "{m} {med}");
            }
        }
    }
}

/// A session beside the trial that cannot be read is said by the command line's visual events
/// (and the analysis with `--events visual`), never taken as "no hand labels", and the file is
/// left byte for byte.
#[test]
fn an_unreadable_session_is_said_not_ignored() {
    let dir = std::env::temp_dir().join(format!("locoproof-badvisual-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let trc = dir.join("subject01_walk1.trc");
    std::fs::copy(data("subject01_walk1.trc"), &trc).unwrap();
    let session = dir.join("subject01_walk1.trc.locoproof.json");
    let garbage = b"{\"version\": 1, \"labels\": [ oops".to_vec();
    std::fs::write(&session, &garbage).unwrap();
    let src = locoproof::report::files::event_sources(&trc, None, &Default::default()).unwrap();
    let e = locoproof::events::sources::all_events(&src, SupportSet::HeelToe).unwrap_err();
    assert!(
        e.to_string().contains("subject01_walk1.trc.locoproof.json"),
        "{e}"
    );
    let e = locoproof::report::files::events_doc(
        &trc,
        None,
        "visual",
        SupportSet::HeelToe,
        &Default::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("not a valid session file"), "{e}");
    assert_eq!(std::fs::read(&session).unwrap(), garbage);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The visual reference comes from the session file the window writes beside the trial
/// (`NAME.EXT.locoproof.json`), and scores against the plates like any method.
#[test]
fn visual_reference_from_the_session_file() {
    let dir = std::env::temp_dir().join(format!("locoproof-visual-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let trc = dir.join("subject01_walk1.trc");
    std::fs::copy(data("subject01_walk1.trc"), &trc).unwrap();
    std::fs::copy(
        data("subject01_walk1_grf.mot"),
        dir.join("subject01_walk1_grf.mot"),
    )
    .unwrap();
    let session = r#"{"version": 1, "trial": "subject01_walk1.trc", "labels": [
        {"event": "heel_strike", "side": "right", "time_s": 0.6167},
        {"event": "toe_off", "side": "left", "time_s": 0.7833},
        {"event": "heel_strike", "side": "left", "time_s": 1.25},
        {"event": "toe_off", "side": "right", "time_s": 1.4167}]}"#;
    std::fs::write(dir.join("subject01_walk1.trc.locoproof.json"), session).unwrap();
    let src = locoproof::report::files::event_sources(&trc, None, &Default::default()).unwrap();
    let all = locoproof::events::sources::all_events(&src, SupportSet::HeelToe).unwrap();
    let visual = &all
        .iter()
        .find(|(n, _)| n == "visual")
        .expect("visual events")
        .1;
    assert_eq!(visual.right.heel_strike, vec![0.6167]);
    assert_eq!(visual.left.toe_off, vec![0.7833]);
    let table = serde_json::to_value(
        locoproof::report::files::score_files(
            std::slice::from_ref(&trc),
            SupportSet::HeelToe,
            "visual",
            &Default::default(),
        )
        .unwrap(),
    )
    .unwrap();
    let best = table["methods"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["method"] == "best")
        .unwrap();
    assert_eq!(best["contacts"], 4);
    assert_eq!(best["failures"], 0, "{best}");
    std::fs::remove_dir_all(dir).ok();
}

/// Table 1 over a folder of mixed captures counts what it can score and says what it left out:
/// a static trial (no plate contacts: no reference), a file that is not a capture and a copy of
/// a capture counted already (its markers the same: one motion counts once) are skipped with
/// their reasons, walking2 is counted (and scored as it is alone); when nothing can be scored,
/// the error lists every file's reason.
#[test]
fn table_1_skips_what_it_cannot_score_and_says_why() {
    use locoproof::report::files::score_files;
    let dir = std::env::temp_dir().join(format!("locoproof-score-skip-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let junk = dir.join("notes.trc");
    std::fs::write(&junk, "not a TRC file\n").unwrap();
    let score = |files: &[std::path::PathBuf]| {
        score_files(
            files,
            SupportSet::HeelToe,
            "forceplate",
            &Default::default(),
        )
    };
    let copy = dir.join("walking2 again.c3d");
    std::fs::copy(data("walking2.c3d"), &copy).unwrap();
    let mixed = [
        data("subject01_static.trc"),
        data("walking2.c3d"),
        junk.clone(),
        copy.clone(),
    ];
    let table = score(&mixed).unwrap();
    assert_eq!(table.trials, 1);
    let skipped: Vec<&str> = table.skipped.iter().map(|s| s.file.as_str()).collect();
    assert_eq!(skipped.len(), 3, "{:?}", table.skipped);
    assert!(skipped[0].ends_with("subject01_static.trc") && skipped[1].ends_with("notes.trc"));
    assert!(skipped[2].ends_with("walking2 again.c3d"));
    let why = &table.skipped[2].why;
    assert!(
        why.contains("the same markers as") && why.contains("walking2.c3d"),
        "{why}"
    );
    assert!(
        table.skipped[0]
            .why
            .contains("no forceplate reference events"),
        "{}",
        table.skipped[0].why
    );
    let alone = score(&[data("walking2.c3d")]).unwrap();
    let rows = |t: &locoproof::events::score::ScoreTable| {
        serde_json::to_value(&t.methods).unwrap().to_string()
    };
    assert_eq!(
        rows(&table),
        rows(&alone),
        "the skipped files change no row"
    );
    let e = score(&[data("subject01_static.trc"), junk.clone()])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no capture could be scored") && e.contains("notes.trc"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A plate's first load is the foot's heel strike only when the heel is over the plate then
/// (clean strikes, `events::from_force`). walking2's left foot comes down with its heel 0.17 m
/// behind fp2's edge (the plate loads 70 ms after the heel stops, when the forefoot reaches it):
/// that onset is left out, its toe off (toe over the plate) kept. Both ways: with fp2 moved
/// 0.3 m back under the heel the onset is a heel strike again, and without the plates' outlines
/// (the analysis' `--events forceplate`) every onset is kept.
#[test]
fn a_plate_onset_with_the_heel_beside_it_is_no_heel_strike() {
    let src =
        locoproof::report::files::event_sources(&data("walking2.c3d"), None, &Default::default())
            .unwrap();
    let t = &src.trial;
    let up = t.vertical_axis.unit();
    let e = events::from_trial_forces(t, 20.0, Some(&src.input)).unwrap();
    assert!(e.left.heel_strike.is_empty(), "{:?}", e.left);
    assert_eq!(e.left.toe_off.len(), 1, "{:?}", e.left);
    let all = events::from_force(&t.ground_reactions, &[], up, 20.0, Some(&src.input));
    assert_eq!(all.left.heel_strike.len(), 1, "{:?}", all.left);
    assert!(
        (all.left.heel_strike[0] - 2.2475).abs() < 0.002,
        "{:?}",
        all.left
    );
    let mut moved = t.force_plates.clone();
    for c in &mut moved[1].corners_m {
        c.x -= 0.3;
    }
    let back = events::from_force(&t.ground_reactions, &moved, up, 20.0, Some(&src.input));
    assert_eq!(back.left.heel_strike, all.left.heel_strike);
}
