#![cfg(feature = "gui")]
//! The desktop application driven headless with egui_kittest: hand labelling by keyboard and
//! by dragging on the timeline, the session file it writes and reads back, C3D event import,
//! errors shown in the window, recent files, drag-and-drop.
//!
//! No display is needed. Most tests run without a renderer (the 3D view then shows a label
//! instead, which changes nothing for the logic); `the_window_renders_on_wgpu_with_labels` renders
//! the real frame on a software adapter (lavapipe), unless `LOCOPROOF_SKIP_GPU=1`.

use std::path::{Path, PathBuf};

use eframe::egui::{self, Key, Modifiers};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use locoproof::session::{self, Foot, GaitEvent, Label};
use locoproof::trial::{Event, Side};
use locoproof::ui::App;

mod ui_common;
use ui_common::{labels, TempDir};

fn harness(app: App) -> Harness<'static, App> {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(move |_cc| app)
}

/// A copy of tests/data/walking2.c3d in `dir`.
fn walking2_in(dir: &Path) -> PathBuf {
    let to = dir.join("walking2.c3d");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/walking2.c3d"),
        &to,
    )
    .unwrap();
    to
}

fn sample_session(dir: &Path) -> PathBuf {
    session::path_in(dir, locoproof::samples::SAMPLE_TRC_NAME)
}

/// Q puts a left heel strike at the current frame; the session file is written at once, in the
/// data directory for the embedded sample; a new window on the same sample reads it back.
#[test]
fn heel_strike_key_labels_the_current_frame_and_the_session_reloads() {
    let tmp = TempDir::new("q");
    // A data directory that does not exist yet (as on a first run).
    let dir = TempDir(tmp.path().join("share/locoproof"));
    let mut h = harness(App::with_data_dir(None, Some(dir.path().to_path_buf())));
    assert!(
        h.state().shared.error.is_none(),
        "{:?}",
        h.state().shared.error
    );
    // Go a few frames in, so the label is not at the trial's first instant.
    for _ in 0..5 {
        h.key_press(Key::ArrowRight);
    }
    h.step();
    assert_eq!(h.state().shared.frame(), 5);
    let t = h.state().shared.frame_time_s();
    assert!(!sample_session(dir.path()).exists());

    h.key_press(Key::Q);
    h.step();
    assert_eq!(
        labels(&h),
        vec![Label {
            event: GaitEvent::HeelStrike,
            side: Foot::Left,
            time_s: t
        }]
    );
    let on_disk = session::load(&sample_session(dir.path())).unwrap().unwrap();
    assert_eq!(on_disk.trial, locoproof::samples::SAMPLE_TRC_NAME);
    assert_eq!(on_disk.labels, labels(&h));
    // The notice and the label list show it.
    h.get_by_label_contains("added left heel strike");
    drop(h);

    let again = App::with_data_dir(None, Some(dir.path().to_path_buf()));
    assert_eq!(
        again.shared.loaded.as_ref().unwrap().labels.labels(),
        on_disk.labels.as_slice()
    );
    let h = harness(again);
    h.get_by_label_contains("Hand labels: 1");
}

/// All four label keys, Delete, undo (Ctrl+Z) and redo (Ctrl+Shift+Z, Ctrl+Y), each change
/// saved; a repeated key at the same frame does not duplicate the label.
#[test]
fn label_keys_delete_undo_redo() {
    let dir = TempDir::new("keys");
    let file = walking2_in(dir.path());
    let session_path = session::path_beside(&file).unwrap();
    assert_eq!(
        session_path.file_name().unwrap(),
        "walking2.c3d.locoproof.json"
    );
    let mut h = harness(App::with_data_dir(Some(file.clone()), None));
    assert!(
        h.state().shared.error.is_none(),
        "{:?}",
        h.state().shared.error
    );
    let saved = || session::load(&session_path).unwrap().unwrap().labels;

    for key in [Key::Q, Key::W, Key::O, Key::P] {
        for _ in 0..10 {
            h.key_press(Key::ArrowRight);
        }
        h.key_press(key);
        h.step();
    }
    h.key_press(Key::P);
    h.step();
    let got = labels(&h);
    assert_eq!(got.len(), 4, "{got:?}");
    let kinds: Vec<(GaitEvent, Foot)> = got.iter().map(|l| (l.event, l.side)).collect();
    assert_eq!(
        kinds,
        vec![
            (GaitEvent::HeelStrike, Foot::Left),
            (GaitEvent::ToeOff, Foot::Left),
            (GaitEvent::HeelStrike, Foot::Right),
            (GaitEvent::ToeOff, Foot::Right),
        ]
    );
    // 250 Hz: frames 10, 20, 30, 40.
    for (k, l) in got.iter().enumerate() {
        assert!((l.time_s - 0.04 * (k + 1) as f64).abs() < 1e-9, "{l:?}");
    }
    assert_eq!(saved().len(), 4);

    // Back to frame 21: the nearest label is the left toe off at frame 20.
    for _ in 0..19 {
        h.key_press(Key::ArrowLeft);
    }
    h.key_press(Key::Delete);
    h.step();
    assert_eq!(h.state().shared.frame(), 21);
    assert!(!labels(&h)
        .iter()
        .any(|l| l.event == GaitEvent::ToeOff && l.side == Foot::Left));
    assert_eq!(saved().len(), 3);

    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.step();
    assert_eq!(labels(&h).len(), 4);
    assert_eq!(saved().len(), 4);
    h.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, Key::Z);
    h.step();
    assert_eq!(labels(&h).len(), 3);
    assert_eq!(saved().len(), 3);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.key_press_modifiers(Modifiers::COMMAND, Key::Y);
    h.step();
    assert_eq!(labels(&h).len(), 3);
    // The previous version is kept beside it.
    assert!(session::backup_path(&session_path).exists());

    // Space plays, Space again pauses.
    h.key_press(Key::Space);
    h.step();
    assert!(h.state().shared.playing);
    h.key_press(Key::Space);
    h.step();
    assert!(!h.state().shared.playing);

    // The same file opened again has its labels.
    let again = App::with_data_dir(Some(file), None);
    assert_eq!(
        again.shared.loaded.as_ref().unwrap().labels.labels().len(),
        3,
        "labels reloaded with the trial"
    );
}

/// Dragging a mark on the timeline moves its label (snapped to a frame), moves the current
/// time with it, saves once at the end, and is one undo step.
#[test]
fn dragging_a_mark_on_the_timeline_moves_the_label() {
    let dir = TempDir::new("drag");
    let file = walking2_in(dir.path());
    let session_path = session::path_beside(&file).unwrap();
    let mut h = harness(App::with_data_dir(Some(file), None));
    for _ in 0..250 {
        h.key_press(Key::ArrowRight);
    }
    h.key_press(Key::O);
    h.step();
    let before = labels(&h)[0];
    assert!((before.time_s - 1.0).abs() < 1e-9);

    let mark = h.get_by_label("right heel strike at 1.000 s").rect();
    let from = mark.center();
    let to = from + egui::vec2(120.0, 0.0);
    h.hover_at(from);
    h.drag_at(from);
    h.step();
    for k in 1..=6 {
        h.hover_at(from + egui::vec2(20.0 * k as f32, 0.0));
        h.step();
    }
    h.drop_at(to);
    h.step();
    h.step();

    let after = labels(&h)[0];
    assert_eq!(after.event, GaitEvent::HeelStrike);
    assert_eq!(after.side, Foot::Right);
    assert!(after.time_s > before.time_s + 0.2, "{after:?}");
    let frames = after.time_s * 250.0;
    assert!((frames - frames.round()).abs() < 1e-6, "snapped: {after:?}");
    assert!((h.state().shared.time_s - after.time_s).abs() < 1e-9);
    assert_eq!(
        session::load(&session_path).unwrap().unwrap().labels,
        vec![after]
    );

    h.get_by_label_contains("moved the right heel strike to");

    h.key_press_modifiers(Modifiers::COMMAND, Key::Z);
    h.step();
    assert_eq!(labels(&h), vec![before], "the drag is one undo step");
}

/// A slow frame carries several key presses: they apply in the order they were pressed (a
/// label goes to the frame reached by the steps before it, not after).
#[test]
fn keys_in_one_slow_frame_apply_in_order() {
    let dir = TempDir::new("order");
    let file = walking2_in(dir.path());
    let mut h = harness(App::with_data_dir(Some(file), None));
    let press = |key, modifiers| egui::Event::Key {
        key,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers,
    };
    let mut events = Vec::new();
    for _ in 0..5 {
        events.push(press(Key::ArrowRight, Modifiers::SHIFT));
    }
    events.push(press(Key::Q, Modifiers::NONE));
    for _ in 0..3 {
        events.push(press(Key::ArrowRight, Modifiers::NONE));
    }
    events.push(press(Key::P, Modifiers::NONE));
    // Ctrl+Q quits (asks the window to close); it is not a label.
    events.push(press(Key::Q, Modifiers::COMMAND));
    h.input_mut().events.extend(events);
    h.step();
    let commands = &h.output().viewport_output[&egui::ViewportId::ROOT].commands;
    assert!(
        commands.contains(&egui::ViewportCommand::Close),
        "{commands:?}"
    );
    let frames: Vec<(GaitEvent, Foot, i64)> = labels(&h)
        .iter()
        .map(|l| (l.event, l.side, (l.time_s * 250.0).round() as i64))
        .collect();
    assert_eq!(
        frames,
        vec![
            (GaitEvent::HeelStrike, Foot::Left, 50),
            (GaitEvent::ToeOff, Foot::Right, 53)
        ]
    );
    assert_eq!(h.state().shared.frame(), 53);
}

/// The file's own events (C3D EVENT group) become labels: Vicon names with a context, and
/// LHS/RTO abbreviations; a "General" event is skipped; importing twice adds nothing.
#[test]
fn the_files_events_import_as_labels() {
    let dir = TempDir::new("import");
    let file = walking2_in(dir.path());
    let mut app = App::with_data_dir(Some(file.clone()), None);
    let ev = |label: &str, context, time_s: f64| Event {
        label: label.into(),
        context,
        time_s,
        frame: (time_s * 250.0).round() as i64,
    };
    // walking2.c3d has no events; give it some as a reader would.
    app.shared.loaded.as_mut().unwrap().trial.events = vec![
        ev("Foot Strike", Side::Left, 0.5),
        ev("Foot Off", Side::Left, 1.1),
        ev("RHS", Side::General, 1.0),
        ev("RTO", Side::General, 1.62),
        ev("Event", Side::General, 2.0),
    ];
    let mut h = harness(app);
    h.get_by_label("Import the file's events (5)").click();
    h.step();
    h.step();
    let mut got = labels(&h);
    session::sort_labels(&mut got);
    let want = vec![
        Label {
            event: GaitEvent::HeelStrike,
            side: Foot::Left,
            time_s: 0.5,
        },
        Label {
            event: GaitEvent::HeelStrike,
            side: Foot::Right,
            time_s: 1.0,
        },
        Label {
            event: GaitEvent::ToeOff,
            side: Foot::Left,
            time_s: 1.1,
        },
        Label {
            event: GaitEvent::ToeOff,
            side: Foot::Right,
            time_s: 1.62,
        },
    ];
    assert_eq!(got, want);
    h.get_by_label_contains("imported 4 of the file's 5 events");
    assert_eq!(
        session::load(&session::path_beside(&file).unwrap())
            .unwrap()
            .unwrap()
            .labels,
        want
    );
    locoproof::ui::labelling::import_file_events(&mut h.state_mut().shared);
    assert_eq!(labels(&h).len(), 4, "importing twice adds nothing");
}

/// A file that is not a trial (garbage in `x.c3d`) gives a message in the window, no panic; the
/// window keeps rendering frames, and the current trial (if any) stays.
#[test]
fn a_corrupt_trial_file_shows_an_error_and_the_window_still_renders() {
    let dir = TempDir::new("corrupt");
    let bad = dir.path().join("x.c3d");
    std::fs::write(&bad, b"this is not a C3D file \x00\x01\x02 at all").unwrap();

    let mut h = harness(App::with_data_dir(Some(bad.clone()), None));
    let err = h.state().shared.error.clone().expect("an error is shown");
    assert!(err.contains("x.c3d"), "{err}");
    assert!(h.state().shared.loaded.is_none());
    h.step();
    h.get_by_label_contains("Error: cannot open");
    // Keys without a trial do nothing (and do not panic).
    h.key_press(Key::Q);
    h.step();

    // With the sample on screen, the failed open keeps it.
    let mut h = harness(App::with_data_dir(None, Some(dir.path().to_path_buf())));
    h.state_mut().open(&bad);
    h.step();
    assert!(h.state().shared.error.is_some());
    assert!(h
        .state()
        .shared
        .loaded
        .as_ref()
        .unwrap()
        .name
        .contains("sample"));
    h.get_by_label_contains("cannot open");
    // Dismissing the error removes the message.
    h.get_by_label("Dismiss").click();
    h.step();
    h.step();
    assert!(h.state().shared.error.is_none());
    // A missing file too.
    h.state_mut().open(&dir.path().join("missing.trc"));
    h.step();
    assert!(h.state().shared.error.is_some());
}

/// A session file that exists but cannot be read is reported and never written over; labels
/// made meanwhile stay in memory until the user sets the file aside (renamed, not deleted).
#[test]
fn a_corrupt_session_is_reported_and_never_overwritten() {
    let dir = TempDir::new("badsession");
    let file = walking2_in(dir.path());
    let session_path = session::path_beside(&file).unwrap();
    let garbage = b"{\"version\": 1, \"labels\": [ oops";
    std::fs::write(&session_path, garbage).unwrap();

    let mut h = harness(App::with_data_dir(Some(file), None));
    let err = h
        .state()
        .shared
        .error
        .clone()
        .expect("the session error is shown");
    assert!(err.contains("walking2.c3d.locoproof.json"), "{err}");
    h.get_by_label_contains("nothing is written over it");
    h.key_press(Key::Q);
    h.step();
    assert_eq!(labels(&h).len(), 1);
    assert_eq!(std::fs::read(&session_path).unwrap(), garbage);
    h.get_by_label_contains("NOT SAVED");

    h.get_by_label("Set the unreadable file aside and save these labels")
        .click();
    h.step();
    h.step();
    assert_eq!(
        session::load(&session_path).unwrap().unwrap().labels.len(),
        1
    );
    let aside: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().contains(".unreadable-"))
        .collect();
    assert_eq!(aside.len(), 1);
    assert_eq!(std::fs::read(&aside[0]).unwrap(), garbage);
    assert!(h.state().shared.error.is_none());
}

/// Two windows on one trial (a copy of walking2.c3d): the first's label is saved; the second's
/// save is refused because the file changed since it read it, the window says so and offers
/// "reload theirs / keep mine as NAME.mine.json / overwrite", and the first's labels survive on
/// disk. Keeping mine writes the second's labels beside the session and shows the first's.
#[test]
fn a_second_window_never_overwrites_the_first_windows_labels() {
    let dir = TempDir::new("twowindows");
    let file = walking2_in(dir.path());
    let session_path = session::path_beside(&file).unwrap();
    let mut first = harness(App::with_data_dir(Some(file.clone()), None));
    let mut second = harness(App::with_data_dir(Some(file), None));
    first.key_press(Key::Q);
    first.step();
    let theirs = labels(&first);
    assert_eq!(theirs.len(), 1);
    assert_eq!(
        session::load(&session_path).unwrap().unwrap().labels,
        theirs
    );
    let bytes = std::fs::read(&session_path).unwrap();

    for _ in 0..3 {
        second.key_press(Key::ArrowRight);
    }
    second.key_press(Key::W);
    second.step();
    second.step();
    let mine = labels(&second);
    assert_eq!(mine.len(), 1);
    assert_ne!(mine, theirs);
    let err = second
        .state()
        .shared
        .error
        .clone()
        .expect("the refusal is shown");
    assert!(err.contains("changed on disk"), "{err}");
    assert!(
        err.contains("reload theirs / keep mine as walking2.c3d.locoproof.mine.json / overwrite"),
        "{err}"
    );
    assert_eq!(std::fs::read(&session_path).unwrap(), bytes);
    second.get_by_label_contains("NOT SAVED");
    second.get_by_label("Reload theirs");
    second.get_by_label("Overwrite");

    second
        .get_by_label("Keep mine as walking2.c3d.locoproof.mine.json")
        .click();
    second.step();
    second.step();
    let mine_path = dir.path().join("walking2.c3d.locoproof.mine.json");
    assert_eq!(session::load(&mine_path).unwrap().unwrap().labels, mine);
    assert_eq!(labels(&second), theirs);
    assert!(
        second.state().shared.error.is_none(),
        "{:?}",
        second.state().shared.error
    );
    assert_eq!(std::fs::read(&session_path).unwrap(), bytes);
}

/// A session that another program corrupts while the window has it open: the next label's
/// save is refused and said, and the file is left byte for byte.
#[test]
fn a_session_corrupted_while_open_is_reported_and_left_byte_identical() {
    let dir = TempDir::new("corruptopen");
    let file = walking2_in(dir.path());
    let session_path = session::path_beside(&file).unwrap();
    let mut h = harness(App::with_data_dir(Some(file), None));
    h.key_press(Key::Q);
    h.step();
    assert!(session::load(&session_path).unwrap().is_some());
    let garbage = b"{\"version\": 1, \"labels\": [ oops".to_vec();
    std::fs::write(&session_path, &garbage).unwrap();
    h.key_press(Key::ArrowRight);
    h.key_press(Key::W);
    h.step();
    h.step();
    let err = h
        .state()
        .shared
        .error
        .clone()
        .expect("the refusal is shown");
    assert!(err.contains("changed on disk"), "{err}");
    assert_eq!(std::fs::read(&session_path).unwrap(), garbage);
    h.get_by_label("Reload theirs").click();
    h.step();
    h.step();
    assert!(
        h.state()
            .shared
            .loaded
            .as_ref()
            .unwrap()
            .labels
            .unreadable
            .is_some(),
        "reloading says the file is unreadable"
    );
    h.get_by_label_contains("NOT SAVED");
    assert_eq!(std::fs::read(&session_path).unwrap(), garbage);
    assert_eq!(labels(&h).len(), 2);
}

/// Opened files go to the recent list (most recent first, no duplicates), which is saved in
/// eframe's storage with the view settings and read back by the next window; File ▸ Open
/// Recent opens one.
#[test]
fn recent_files_and_settings_persist_through_storage() {
    #[derive(Default)]
    struct Memory(std::collections::HashMap<String, String>);
    impl eframe::Storage for Memory {
        fn get_string(&self, key: &str) -> Option<String> {
            self.0.get(key).cloned()
        }
        fn set_string(&mut self, key: &str, value: String) {
            self.0.insert(key.into(), value);
        }
        fn remove_string(&mut self, key: &str) {
            self.0.remove(key);
        }
        fn flush(&mut self) {}
    }

    let dir = TempDir::new("recent");
    let a = walking2_in(dir.path());
    let b = dir.path().join("copy.c3d");
    std::fs::copy(&a, &b).unwrap();
    let mut app = App::with_data_dir(Some(a.clone()), None);
    app.open(&b);
    app.open(&a);
    app.shared.settings.speed = 0.5;
    app.shared.settings.follow = false;
    let canon = |p: &Path| std::fs::canonicalize(p).unwrap();
    assert_eq!(app.shared.settings.recent, vec![canon(&a), canon(&b)]);
    let mut storage = Memory::default();
    eframe::App::save(&mut app, &mut storage);

    let restored = App::from_storage(Some(&storage), None, Some(dir.path().to_path_buf()));
    assert_eq!(restored.shared.settings, app.shared.settings);

    let mut h = harness(restored);
    h.get_by_label("File").click();
    h.run_steps(3);
    h.get_by_label("Open Recent").hover();
    h.run_steps(3);
    h.get_by_label(&canon(&b).display().to_string()).click();
    h.step();
    h.step();
    assert_eq!(
        h.state().shared.loaded.as_ref().unwrap().path.as_deref(),
        Some(canon(&b).as_path())
    );
}

/// A file dropped on the window opens.
#[test]
fn dropping_a_file_on_the_window_opens_it() {
    #[derive(Debug)]
    struct Dropped(PathBuf);
    impl egui::DroppedFile for Dropped {
        fn path(&self) -> &Path {
            &self.0
        }
        fn bytes(&self) -> Result<Vec<u8>, String> {
            std::fs::read(&self.0).map_err(|e| e.to_string())
        }
    }
    let dir = TempDir::new("drop");
    let file = walking2_in(dir.path());
    let mut h = harness(App::with_data_dir(None, Some(dir.path().to_path_buf())));
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(file.clone())));
    h.step();
    assert_eq!(
        h.state().shared.loaded.as_ref().unwrap().path.as_deref(),
        Some(file.as_path())
    );
    assert!(h.state().shared.error.is_none());
}

/// The real frame, rendered on wgpu (lavapipe), with the 3D view and labels: the marks are
/// drawn in the feet's colours on the label track.
#[test]
fn the_window_renders_on_wgpu_with_labels() {
    if std::env::var_os("LOCOPROOF_SKIP_GPU").is_some_and(|v| v == "1") {
        eprintln!("SKIPPED: LOCOPROOF_SKIP_GPU=1");
        return;
    }
    let dir = TempDir::new("wgpu");
    let file = walking2_in(dir.path());
    std::fs::write(
        session::path_beside(&file).unwrap(),
        r#"{"version": 1, "trial": "walking2.c3d", "labels": [
            {"event": "heel_strike", "side": "left", "time_s": 1.5},
            {"event": "toe_off", "side": "right", "time_s": 1.7}]}"#,
    )
    .unwrap();
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .wgpu()
        .build_eframe(move |cc| {
            assert!(cc.wgpu_render_state.is_some());
            App::with_data_dir(Some(file), None)
        });
    h.step();
    h.step();
    assert!(h.state().view.viewport.is_some(), "the 3D view was created");
    assert!(h.query_by_label_contains("3D view unavailable").is_none());
    let image = h.render().expect("render");
    let ppp = image.width() as f32 / 1280.0;
    let mark = h.get_by_label("left heel strike at 1.500 s").rect();
    let left = locoproof::ui::timeline::foot_colour(Foot::Left);
    let near = |x: f32, y: f32| {
        let p = image.get_pixel((x * ppp) as u32, (y * ppp) as u32).0;
        (i32::from(p[0]) - i32::from(left.r())).abs() < 30
            && (i32::from(p[1]) - i32::from(left.g())).abs() < 30
            && (i32::from(p[2]) - i32::from(left.b())).abs() < 30
    };
    let hits = (0..mark.height() as i32)
        .filter(|dy| near(mark.center().x, mark.top() + *dy as f32))
        .count();
    assert!(
        hits > 5,
        "the left heel strike mark is drawn in the left foot's colour"
    );
}

/// Labels made while the session file was unreadable are not lost when another trial is
/// opened: they are written beside the session as `….unsaved-SECONDS`.
#[test]
fn unsaved_labels_are_rescued_when_another_trial_opens() {
    let dir = TempDir::new("rescue");
    let file = walking2_in(dir.path());
    let session_path = session::path_beside(&file).unwrap();
    std::fs::write(&session_path, b"not json").unwrap();
    let mut h = harness(App::with_data_dir(Some(file), None));
    h.key_press(Key::W);
    h.step();
    h.state_mut().open_sample();
    h.step();
    let err = h.state().shared.error.clone().unwrap_or_default();
    assert!(
        err.contains("unsaved labels of the previous trial are in"),
        "{err}"
    );
    let rescued: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().contains(".unsaved-"))
        .collect();
    assert_eq!(rescued.len(), 1);
    let labels = session::load(&rescued[0]).unwrap().unwrap().labels;
    assert_eq!(labels.len(), 1);
    assert_eq!(labels[0].event, GaitEvent::ToeOff);
    assert_eq!(std::fs::read(&session_path).unwrap(), b"not json");
}

/// The window analyses the sample on opening: the skeleton's cylinders have the radii of their
/// segments' masses (visibly different), the estimated and measured GRF both plot, and the knee
/// moment plot has the estimated- and measured-GRF curves.
#[test]
fn the_sample_is_analysed_and_plotted() {
    let dir = std::env::temp_dir().join(format!("locoproof-ui-analysis-{}", std::process::id()));
    let mut app = locoproof::ui::App::with_data_dir(None, Some(dir.clone()));
    let loaded = app.shared.loaded.as_ref().unwrap();
    let a = loaded.analysis.as_ref().unwrap().as_ref().unwrap();
    // Weighed by its plates, as `analyze` weighs the file (72.6 kg in OpenSim's scale setup).
    assert_eq!(
        a.model.body.mass_source,
        locoproof::model::body::Source::Plates
    );
    assert!((a.model.body.mass_kg - 72.6).abs() < 0.005 * 72.6);
    let mut scene = locoproof::render::Scene::default();
    locoproof::ui::scene::add_model(&mut scene, a, 40);
    let radii: Vec<f32> = scene.cylinders.iter().map(|c| c.radius).collect();
    let (lo, hi) = radii
        .iter()
        .fold((f32::MAX, 0.0f32), |(a, b), &r| (a.min(r), b.max(r)));
    assert!(radii.len() >= 12 && hi > 2.5 * lo, "radii {radii:?}");
    assert!(!scene.arrows.is_empty(), "an estimated GRF arrow");
    let grf = app.plot_series();
    assert!(
        grf.iter().any(|s| s.name.starts_with("measured"))
            && grf.iter().any(|s| s.name.starts_with("estimated"))
    );
    app.plots.choice = locoproof::ui::PlotChoice::Knee;
    let knee = app.plot_series();
    assert_eq!(
        knee.len(),
        4,
        "{:?}",
        knee.iter().map(|s| &s.name).collect::<Vec<_>>()
    );
    std::fs::remove_dir_all(dir).ok();
}

/// Issue 29 item 1: the window's exports use the program's writer, and they too never replace a
/// file the trial on screen was read with: the labels' CSV or a plot onto the trial, the
/// ExternalLoads XML and `NAME_grf.mot` beside a marker file, or the static trial beside it, is
/// refused with a message, the file intact; the same export to a new file is written.
#[test]
fn window_exports_never_replace_the_trials_inputs() {
    use locoproof::ui::dialog::Request;
    let dir = TempDir::new("exports");
    let data = Path::new(env!("CARGO_MANIFEST_DIR"));
    let copy = |from: &str, to: &str| {
        let p = dir.path().join(to);
        let src = [
            data.join("tests/data").join(from),
            data.join("assets/samples").join(from),
        ]
        .into_iter()
        .find(|p| p.exists())
        .unwrap();
        std::fs::copy(src, &p).unwrap();
        p
    };
    let trial = copy("subject01_walk1.trc", "walk.trc");
    let grf = copy("subject01_walk1_grf.mot", "walk_grf.mot");
    let xml = copy("subject01_walk1_grf.xml", "walk_grf.xml");
    let st = copy("subject01_static.trc", "walk_static.trc");
    let mut app = App::with_data_dir(Some(trial.clone()), None);
    assert!(app.shared.error.is_none(), "{:?}", app.shared.error);
    for (request, onto) in [
        (Request::ExportLabelsCsv, &trial),
        (Request::ExportPlotCsv, &grf),
        (Request::ExportLabelsCsv, &xml),
        (Request::SaveMarkerSet, &st),
    ] {
        let before = std::fs::read(onto).unwrap();
        app.shared.error = None;
        app.dialog_done(&request, onto);
        let e = app.shared.error.clone().unwrap_or_default();
        assert!(
            e.contains("also an input"),
            "{request:?} onto {}: {e}",
            onto.display()
        );
        assert_eq!(std::fs::read(onto).unwrap(), before, "{}", onto.display());
    }
    app.shared.error = None;
    let fresh = dir.path().join("labels.csv");
    app.dialog_done(&Request::ExportLabelsCsv, &fresh);
    assert!(app.shared.error.is_none(), "{:?}", app.shared.error);
    assert!(fresh.is_file());
}
