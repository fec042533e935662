#![cfg(feature = "gui")]
//! The window as a gait lab uses it (issue 15), driven headless with egui_kittest on real
//! files: the plot's tick labels read from the text it paints, the file dialog when there is
//! no desktop portal, labels that survive a folder that cannot be written and a quit, a trial
//! whose model is refused still showing its plates and their contacts, the marker-set panel's
//! file accepted by `locoproof model --markerset`, the adaptation slider holding the value
//! applied, and 100,000 labels rendered without a crash.

use std::path::{Path, PathBuf};

use eframe::egui::{self, Key, Modifiers};
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;
use locoproof::session::{self, Foot, GaitEvent, Label};
use locoproof::ui::dialog::Request;
use locoproof::ui::{App, PlotChoice, Tool};

mod ui_common;
use ui_common::TempDir;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The shared corpus, when this machine has it (CI has a copy of shared/ beside the clone).
fn corpus(name: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/gait-corpus/c3d")
        .join(name);
    p.exists().then_some(p)
}

fn copy_into(dir: &Path, from: &Path) -> PathBuf {
    let to = dir.join(from.file_name().unwrap());
    std::fs::copy(from, &to).unwrap();
    to
}

fn harness(app: App) -> Harness<'static, App> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(move |_cc| app);
    h.run();
    h
}

/// Every text the last frame painted, with its position.
fn painted_texts(h: &Harness<'_, App>) -> Vec<(egui::Pos2, String)> {
    fn walk(s: &egui::Shape, out: &mut Vec<(egui::Pos2, String)>) {
        match s {
            egui::Shape::Text(t) => out.push((t.pos, t.galley.text().to_string())),
            egui::Shape::Vec(v) => v.iter().for_each(|x| walk(x, out)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    for c in &h.output().shapes {
        walk(&c.shape, &mut out);
    }
    out
}

/// The plot's x tick labels (left to right) and y tick labels (top to bottom), read from the
/// painted text around the plot's data area.
fn plot_ticks(h: &Harness<'_, App>) -> (Vec<String>, Vec<String>) {
    let (area, _) = h.state().plots.area.expect("the plot was drawn");
    if std::env::var_os("TICKS_DEBUG").is_some() {
        eprintln!("area {area:?}");
        for (p, t) in painted_texts(h) {
            if t.trim().parse::<f64>().is_ok() {
                eprintln!("{p:?} {t}");
            }
        }
    }
    let mut x: Vec<(f32, String)> = Vec::new();
    let mut y: Vec<(f32, String)> = Vec::new();
    for (p, t) in painted_texts(h) {
        if t.trim().parse::<f64>().is_err() {
            continue;
        }
        if p.y >= area.bottom() - 1.0
            && p.y <= area.bottom() + 24.0
            && p.x >= area.left() - 30.0
            && p.x <= area.right() + 10.0
        {
            x.push((p.x, t));
        } else if p.x < area.left()
            && p.x > area.left() - 90.0
            && p.y >= area.top() - 12.0
            && p.y <= area.bottom()
        {
            // (The side panel's numbers, further left, are not the axis's.)
            y.push((p.y, t));
        }
    }
    x.sort_by(|a, b| a.0.total_cmp(&b.0));
    y.sort_by(|a, b| a.0.total_cmp(&b.0));
    (
        x.into_iter().map(|(_, t)| t).collect(),
        y.into_iter().map(|(_, t)| t).collect(),
    )
}

/// Tick labels that are right: evenly spaced values, each written with the decimals of the
/// step, all distinct, no "-0".
fn assert_ticks_right(labels: &[String], what: &str) {
    assert!(labels.len() >= 2, "{what}: {labels:?}");
    let mut v: Vec<f64> = labels.iter().map(|s| s.parse().unwrap()).collect();
    v.sort_by(f64::total_cmp);
    let step = v[1] - v[0];
    assert!(step > 0.0, "{what}: {labels:?}");
    for w in v.windows(2) {
        assert!(
            ((w[1] - w[0]) - step).abs() < step * 1e-6,
            "{what}: uneven {labels:?}"
        );
    }
    let decimals = locoproof::plot::tick_decimals(step);
    for s in labels {
        let d = s.split('.').nth(1).map_or(0, str::len);
        assert_eq!(d, decimals, "{what}: {s} for a step of {step} ({labels:?})");
        assert!(
            s != "-0" && !s.starts_with("-0.") || s.parse::<f64>().unwrap() != 0.0,
            "{what}: {s}"
        );
    }
}

/// walking2 (0–4.99 s): the time ticks say what they are (0.5 s ticks read 0.5, not `0 0 1 2
/// 2 2`), the last one at or before the data's end; the GRF's value ticks are right; an empty
/// plot (no moments without a model… here the hip moment with one) still has right ticks.
#[test]
fn tick_labels_on_walking2_are_right() {
    let dir = TempDir::new("ticks");
    let file = copy_into(dir.path(), &data("tests/data/walking2.c3d"));
    let mut h = harness(App::with_data_dir(
        Some(file),
        Some(dir.path().to_path_buf()),
    ));
    h.run();
    let (x, y) = plot_ticks(&h);
    assert_ticks_right(&x, "walking2 time");
    assert_ticks_right(&y, "walking2 vertical GRF");
    let end = {
        let t = &h.state().shared.loaded.as_ref().unwrap().trial;
        t.frame_time_s(t.frames() - 1)
    };
    let last: f64 = x.last().unwrap().parse().unwrap();
    assert!(
        last <= end + 1e-9,
        "last tick {last} after the data's end {end}"
    );
    for choice in [PlotChoice::Hip, PlotChoice::ForeAft] {
        h.state_mut().plots.choice = choice;
        h.run();
        let (x, y) = plot_ticks(&h);
        assert_ticks_right(&x, &format!("{choice:?} time"));
        assert_ticks_right(&y, &format!("{choice:?} values"));
    }
}

/// sample_04 (data to 5.55 s): no tick at 6 s; the ticks are right.
#[test]
fn tick_labels_on_sample_04_stop_at_the_data() {
    let Some(src) = corpus("sample_04__sub_labels.c3d") else {
        eprintln!("SKIPPED: ../shared/data/gait-corpus is not on this machine");
        return;
    };
    let dir = TempDir::new("ticks04");
    let file = copy_into(dir.path(), &src);
    let mut h = harness(App::with_data_dir(
        Some(file),
        Some(dir.path().to_path_buf()),
    ));
    h.run();
    let (x, y) = plot_ticks(&h);
    assert_ticks_right(&x, "sample_04 time");
    assert_ticks_right(&y, "sample_04 values");
    let l = h.state().shared.loaded.as_ref().unwrap();
    let end = h.state().plot_data().x_range.1;
    let last: f64 = x.last().unwrap().parse().unwrap();
    assert!(
        last <= end + 1e-9,
        "last tick {last} after the data's end {end}"
    );
    assert!(end < 6.0, "{end} ({})", l.name);
}

/// No desktop portal (no D-Bus session here): File ▸ Open… does not silently do nothing. The
/// window's own dialog opens, says why, and opens the file chosen in it.
#[test]
fn without_a_portal_the_file_dialog_falls_back_to_the_windows_own() {
    // SAFETY of the test's assumption: this test binary runs no other test that needs D-Bus.
    std::env::remove_var("DBUS_SESSION_BUS_ADDRESS");
    let dir = TempDir::new("dialog");
    let file = copy_into(dir.path(), &data("tests/data/walking2.c3d"));
    let mut h = harness(App::with_data_dir(None, Some(dir.path().to_path_buf())));
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Open…").click();
    h.run();
    // The system dialog runs on its own thread; its failure comes back within seconds.
    let started = std::time::Instant::now();
    while h.state().files.dialogs.browser.is_none() && started.elapsed().as_secs() < 20 {
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.step();
    }
    let st = h.state();
    assert!(
        st.files.dialogs.browser.is_some() || st.shared.error.is_some(),
        "neither a dialog nor a message"
    );
    let b = st
        .files
        .dialogs
        .browser
        .as_ref()
        .expect("the window's own dialog");
    assert_eq!(b.request, Request::OpenTrial);
    let why = st
        .files
        .dialogs
        .system_unavailable
        .clone()
        .unwrap_or_default();
    assert!(why.contains("not available"), "{why}");
    h.run();
    assert!(h.query_all_by_label_contains("not available").count() >= 1);
    // Choose the trial in it.
    h.state_mut()
        .files
        .dialogs
        .browser
        .as_mut()
        .unwrap()
        .enter(dir.path().to_path_buf());
    h.run();
    h.get_by_label("walking2.c3d").click();
    h.run();
    h.get_by_label("Open").click();
    h.run();
    let l = h.state().shared.loaded.as_ref().unwrap();
    assert_eq!(l.path.as_deref(), Some(file.as_path()));
    assert!(h.state().files.dialogs.browser.is_none());
    // Later dialogs go to the window's own at once.
    let app = h.state_mut();
    app.files.ask(
        &egui::Context::default(),
        &app.shared,
        Request::ExportPlotCsv,
        "p.csv",
    );
    assert!(h.state().files.dialogs.browser.is_some());
}

/// Makes `dir` read-only; where that does not stop writing (the tests run as root), the
/// session's path beside the trial is made a link into a folder that does not exist, so that
/// writing it fails all the same.
fn unwritable(dir: &Path, trial: &Path) {
    use std::os::unix::fs::PermissionsExt;
    let session = session::path_beside(trial).unwrap();
    std::os::unix::fs::symlink(dir.join("gone/away.json"), &session).unwrap();
    std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o555)).unwrap();
}

/// A trial in a folder that cannot be written: the label goes to the user data folder (the
/// window says where), a new window on the trial reads it from there; a session with a UTF-8
/// BOM reads; with nowhere to save, quitting asks first, and Save labels as… in the question
/// keeps the labels and lets the window close.
#[test]
fn labels_survive_a_read_only_folder_and_a_quit() {
    let trials = TempDir::new("ro");
    let user = TempDir::new("user");
    let file = copy_into(trials.path(), &data("tests/data/walking2.c3d"));
    unwritable(trials.path(), &file);
    let mut h = harness(App::with_data_dir(
        Some(file.clone()),
        Some(user.path().to_path_buf()),
    ));
    h.key_press(Key::Q);
    h.run();
    let st = h.state();
    let book = &st.shared.loaded.as_ref().unwrap().labels;
    assert_eq!(book.labels().len(), 1);
    assert!(!book.unsaved, "{}", book.status());
    let saved = book.path.clone().unwrap();
    assert!(saved.starts_with(user.path()), "{}", saved.display());
    assert!(
        book.status().contains("user data folder"),
        "{}",
        book.status()
    );
    h.get_by_label_contains("user data folder");
    assert_eq!(st.unsaved_labels(), 0, "nothing to lose on quitting");
    drop(h);
    let again = App::with_data_dir(Some(file.clone()), Some(user.path().to_path_buf()));
    assert_eq!(
        again.shared.loaded.as_ref().unwrap().labels.labels().len(),
        1
    );

    // A BOM at the start of a session file.
    let bom = TempDir::new("bom");
    let f2 = copy_into(bom.path(), &data("tests/data/walking2.c3d"));
    let mut text = b"\xEF\xBB\xBF".to_vec();
    text.extend_from_slice(
        br#"{"version": 1, "trial": "walking2.c3d", "labels": [{"event": "toe_off", "side": "right", "time_s": 2.0}]}"#,
    );
    std::fs::write(session::path_beside(&f2).unwrap(), text).unwrap();
    let app = App::with_data_dir(Some(f2), None);
    let l = app.shared.loaded.as_ref().unwrap();
    assert!(l.labels.unreadable.is_none(), "{:?}", l.labels.unreadable);
    assert_eq!(l.labels.labels().len(), 1);

    // Nowhere to save (no user data folder): quitting asks.
    let mut app = App::with_data_dir(Some(file), None);
    app.files.dialogs.builtin_only = true;
    let mut h = harness(app);
    h.key_press(Key::W);
    h.run();
    let status = h.state().shared.loaded.as_ref().unwrap().labels.status();
    assert_eq!(h.state().unsaved_labels(), 1, "{status}");
    h.input_mut()
        .viewports
        .entry(egui::ViewportId::ROOT)
        .or_default()
        .events
        .push(egui::ViewportEvent::Close);
    h.run();
    assert!(h.state().labelling.asking_to_quit);
    h.get_by_label_contains("1 hand label is not saved");
    h.get_by_label("Save labels as…").click();
    h.run();
    let kept = user.path().join("kept.locoproof.json");
    {
        let b = h
            .state_mut()
            .files
            .dialogs
            .browser
            .as_mut()
            .expect("save dialog");
        assert_eq!(b.request, Request::SaveLabelsAs);
        b.enter(user.path().to_path_buf());
        b.file_name = "kept.locoproof.json".into();
    }
    h.run();
    h.get_by_label("Save").click();
    h.run();
    h.run();
    let on_disk = session::load(&kept).unwrap().unwrap();
    assert_eq!(on_disk.labels.len(), 1);
    assert_eq!(on_disk.labels[0].event, GaitEvent::ToeOff);
    assert!(
        h.state().labelling.quit_confirmed,
        "the window closes once they are kept"
    );
    assert!(!h.state().labelling.asking_to_quit);
}

/// walking2 with its ASIS labels renamed: the model is refused, and the window says what
/// anatomy is missing, yet still shows the plates (outlines and the measured GRF's arrows at
/// the contacts), the plates' contacts on the track, and the measured GRF on the plot.
#[test]
fn a_refused_trial_still_shows_plates_and_force_plate_events() {
    let dir = TempDir::new("refused");
    let mut bytes = std::fs::read(data("tests/data/walking2.c3d")).unwrap();
    let data_block = u16::from_le_bytes([bytes[16], bytes[17]]) as usize;
    let params = 512..(data_block - 1) * 512;
    let section = &mut bytes[params];
    for (from, to) in [(b"RASI", b"ZZQ1"), (b"LASI", b"ZZQ2")] {
        let mut i = 0;
        while i + 4 <= section.len() {
            if &section[i..i + 4] == from {
                section[i..i + 4].copy_from_slice(to);
            }
            i += 1;
        }
    }
    let file = dir.path().join("no-asis.c3d");
    std::fs::write(&file, &bytes).unwrap();
    let mut h = harness(App::with_data_dir(
        Some(file),
        Some(dir.path().to_path_buf()),
    ));
    let st = h.state();
    let l = st.shared.loaded.as_ref().unwrap();
    let refusal = l
        .refusal
        .as_ref()
        .expect("the model is refused for its anatomy");
    assert!(!refusal.missing.is_empty());
    h.get_by_label_contains("No model: the trial lacks");
    assert_eq!(
        l.facts.plate_contacts.len(),
        2,
        "{:?}",
        l.facts.plate_contacts
    );
    let series = st.plot_series();
    assert_eq!(
        series
            .iter()
            .filter(|s| s.kind == locoproof::ui::SeriesKind::Measured)
            .count(),
        2,
        "{:?}",
        series.iter().map(|s| &s.name).collect::<Vec<_>>()
    );
    // At 2.5 s the subject stands on plate 2: its outline and its arrow are in the scene.
    h.state_mut().shared.time_s = 2.5;
    let mut scene = locoproof::render::Scene::default();
    {
        let l = h.state().shared.loaded.as_ref().unwrap();
        locoproof::ui::scene::build_with(&mut scene, &l.trial, 2.5, &l.facts.not_marker);
    }
    assert!(!scene.arrows.is_empty(), "a measured GRF arrow");
    assert!(scene
        .lines
        .iter()
        .any(|x| x.color == locoproof::ui::scene::PLATE));
    // The detectors panel says why the kinematic detectors are not there.
    h.get_by_label("Detectors").click();
    h.run();
    h.get_by_label_contains("no model of this trial");
    // The marker-set panel shows the refusal too.
    h.get_by_label("Marker set").click();
    h.run();
    h.get_by_label_contains("no model: missing");
    let painted: Vec<String> = painted_texts(&h).into_iter().map(|(_, t)| t).collect();
    assert!(
        painted.iter().any(|t| t == "plates"),
        "the track's plates row"
    );
}

/// Plates the reader refused are said in the Trial panel, under the verdict, with why: c3d.org's
/// sample14, whose three plates step to nothing within a sample mid-contact (issue 12).
#[test]
fn refused_plates_are_said_under_the_verdict() {
    let dir = TempDir::new("refused-plates");
    let file = copy_into(
        dir.path(),
        &data("tests/data/corpus/sample_14__sample14.c3d"),
    );
    let h = harness(App::with_data_dir(
        Some(file),
        Some(dir.path().to_path_buf()),
    ));
    h.get_by_label_contains("verdict: valid");
    h.get_by_label("3 of 3 plates refused by the reader's checks: fp1, fp2, fp3");
    assert_eq!(
        h.query_all_by_label_contains("refused: its vertical force steps by")
            .count(),
        3
    );
    h.get_by_label_contains("no stance of the left foot measured by the plates");
}

/// The marker-set panel's file, saved through the window's own dialog, is accepted by
/// `locoproof model --markerset`; an edit (the left ASIS taken away) is refused in the panel.
#[test]
fn the_marker_set_panel_writes_a_file_that_model_accepts() {
    let dir = TempDir::new("markerset");
    let file = copy_into(dir.path(), &data("tests/data/walking2.c3d"));
    let mut app = App::with_data_dir(Some(file.clone()), Some(dir.path().to_path_buf()));
    app.files.dialogs.builtin_only = true;
    app.tool = Tool::MarkerSet;
    let mut h = harness(app);
    h.get_by_label("Save marker set…").click();
    h.run();
    {
        let b = h
            .state_mut()
            .files
            .dialogs
            .browser
            .as_mut()
            .expect("the save dialog");
        assert_eq!(b.request, Request::SaveMarkerSet);
        b.enter(dir.path().to_path_buf());
    }
    h.run();
    h.get_by_label("Save").click();
    h.run();
    let saved = dir.path().join("walking2-markerset.json");
    assert!(saved.exists(), "{:?}", h.state().shared.error);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_locoproof"))
        .args(["model"])
        .arg(&file)
        .arg("--markerset")
        .arg(&saved)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "model --markerset refused the file: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Take the left ASIS away: the panel says what is missing.
    h.state_mut()
        .markerset_panel
        .assign("asis", locoproof::trial::Side::Left, Vec::new());
    let trial = h.state().shared.loaded.as_ref().unwrap().trial.clone();
    let built = h.state().markerset_panel.build(&trial);
    assert!(built.is_err());
}

/// `--adapt speed=1.5` (beyond the slider's 0.67–1.33): the slider shows 1.5, the value applied.
#[test]
fn the_speed_slider_shows_the_value_applied() {
    let dir = TempDir::new("speed");
    let mut app = App::with_data_dir(None, Some(dir.path().to_path_buf()));
    app.tool = Tool::Adaptation;
    app.adaptation.set(locoproof::adapt::Param::Speed, 1.5);
    let mut h = harness(app);
    h.run();
    let node = h.get_by_role_and_label(egui::Role::Slider, "speed γ");
    let shown = node.accesskit_node().numeric_value();
    assert_eq!(shown, Some(1.5));
    let ad = h.state().adaptation.adapted().expect("adapted");
    assert_eq!(ad.applied, vec![(locoproof::adapt::Param::Speed, 1.5)]);
    assert_eq!(
        h.state().adaptation.value(locoproof::adapt::Param::Speed),
        1.5
    );
    h.get_by_label_contains("legs out of reach");
    h.get_by_label_contains("mass scales as s²");
}

/// A click in the plot sets the time to the clicked instant; F1 opens the keyboard help and
/// Escape closes it; a view preset is taken.
#[test]
fn the_plot_seeks_and_the_help_opens() {
    let dir = TempDir::new("seek");
    let mut h = harness(App::with_data_dir(None, Some(dir.path().to_path_buf())));
    let (area, (x0, x1)) = h.state().plots.area.unwrap();
    let at = egui::pos2(area.left() + 0.25 * area.width(), area.center().y);
    h.event(egui::Event::PointerMoved(at));
    h.event(egui::Event::PointerButton {
        pos: at,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: Modifiers::NONE,
    });
    h.event(egui::Event::PointerButton {
        pos: at,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: Modifiers::NONE,
    });
    h.run();
    let want = x0 + 0.25 * (x1 - x0);
    let t = h.state().shared.time_s;
    assert!(
        (t - want).abs() < 0.02 * (x1 - x0),
        "time {t}, clicked at {want}"
    );
    h.key_press(Key::F1);
    h.run();
    assert!(h.state().help_open);
    h.get_by_label_contains("remove the label nearest");
    h.key_press(Key::Escape);
    h.run();
    assert!(!h.state().help_open);
    h.get_by_label("sagittal").click();
    h.run();
    assert!(h.state().view.request.is_some() || h.state().view.viewport.is_none());
}

/// 100,000 labels (far beyond the trial's 151 frames; a session file near its 16 MiB limit)
/// render on wgpu without a crash: the track draws them as a density, the plot leaves their
/// lines out and says so.
#[test]
fn a_hundred_thousand_labels_do_not_crash_the_renderer() {
    if std::env::var_os("LOCOPROOF_SKIP_GPU").is_some_and(|v| v == "1") {
        eprintln!("SKIPPED: LOCOPROOF_SKIP_GPU=1");
        return;
    }
    let dir = TempDir::new("many");
    let mut s = session::Session::new(locoproof::samples::SAMPLE_TRC_NAME);
    s.labels = (0..100_000)
        .map(|i| Label {
            event: if i % 2 == 0 {
                GaitEvent::HeelStrike
            } else {
                GaitEvent::ToeOff
            },
            side: if i % 3 == 0 { Foot::Left } else { Foot::Right },
            time_s: i as f64 * 2.5 / 100_000.0,
        })
        .collect();
    session::save(
        &session::path_in(dir.path(), locoproof::samples::SAMPLE_TRC_NAME),
        &s,
    )
    .unwrap();
    let d = dir.path().to_path_buf();
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .wgpu()
        .build_eframe(move |_cc| App::with_data_dir(None, Some(d)));
    h.run();
    assert_eq!(
        h.state()
            .shared
            .loaded
            .as_ref()
            .unwrap()
            .labels
            .labels()
            .len(),
        100_000
    );
    h.render().expect("render");
    h.get_by_label_contains("too many to draw as lines");
}

/// The plot exports: PNG bytes, an SVG with the plot's axis names, a CSV of every curve.
#[test]
fn the_plot_exports_as_png_svg_and_csv() {
    let dir = TempDir::new("export");
    let app = App::with_data_dir(None, Some(dir.path().to_path_buf()));
    let png = app
        .plot_export(&Request::ExportPlotImage { png: true })
        .unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    let svg = String::from_utf8(
        app.plot_export(&Request::ExportPlotImage { png: false })
            .unwrap(),
    )
    .unwrap();
    assert!(svg.contains("vertical GRF (N)"), "the y axis' name");
    assert!(svg.contains("estimated left"));
    let csv = String::from_utf8(app.plot_export(&Request::ExportPlotCsv).unwrap()).unwrap();
    assert!(csv.starts_with("series,time_s,value\n"));
    assert!(csv.lines().count() > 100);
    assert!(!csv.contains("NaN"));
}

/// The export of stacked plots holds every plot of the stack, top to bottom on one time axis:
/// the SVG each plot's axis name, the CSV each plot's rows under its name, the PNG taller.
#[test]
fn stacked_plots_export_every_plot() {
    let dir = TempDir::new("export-stack");
    let mut app = App::with_data_dir(None, Some(dir.path().to_path_buf()));
    let one = app
        .plot_export(&Request::ExportPlotImage { png: true })
        .unwrap();
    app.plots
        .set_stack(&["vertical GRF", "knee angle", "knee moment"]);
    let png = app
        .plot_export(&Request::ExportPlotImage { png: true })
        .unwrap();
    let height = |b: &[u8]| u32::from_be_bytes([b[20], b[21], b[22], b[23]]);
    assert!(
        height(&png) > height(&one),
        "{} vs {}",
        height(&png),
        height(&one)
    );
    let svg = String::from_utf8(
        app.plot_export(&Request::ExportPlotImage { png: false })
            .unwrap(),
    )
    .unwrap();
    for name in ["vertical GRF (N)", "knee angle", "knee moment"] {
        assert!(svg.contains(name), "{name} in the SVG");
    }
    let csv = String::from_utf8(app.plot_export(&Request::ExportPlotCsv).unwrap()).unwrap();
    assert!(
        csv.starts_with("plot,series,time_s,value\n"),
        "{}",
        &csv[..40]
    );
    for name in ["vertical GRF", "knee angle", "knee moment"] {
        let rows = csv
            .lines()
            .filter(|r| r.starts_with(&format!("\"{name}\",")))
            .count();
        assert!(rows > 100, "{name}: {rows} rows");
    }
    assert!(!csv.contains("NaN"));
}

/// The Adaptation panel in the window on walking2, whose missing markers made `style`,
/// `step-length` and `femur-tibia` panic (`f64::clamp` with NaN bounds): each slider at 1.01 and
/// at 0.8 gives an adapted analysis and the panel draws it; Reset gives the original's GRF back.
#[test]
fn the_adaptation_panel_on_walking2_never_panics() {
    use locoproof::adapt::Param;
    let dir = TempDir::new("adapt-walking2");
    let file = copy_into(dir.path(), &data("tests/data/walking2.c3d"));
    let mut app = App::with_data_dir(Some(file), Some(dir.path().to_path_buf()));
    app.tool = Tool::Adaptation;
    let mut h = harness(app);
    h.run();
    for (p, label) in [
        (Param::Style, "style θ"),
        (Param::StepLength, "step length α"),
        (Param::FemurTibia, "femur/tibia ×"),
        (Param::Scale, "scale s"),
        (Param::Speed, "speed γ"),
    ] {
        for v in [1.01, 0.8] {
            h.get_by_role_and_label(egui::Role::Slider, label)
                .set_value_accesskit(v);
            h.run();
            let ad = h.state().adaptation.adapted().unwrap_or_else(|| {
                panic!(
                    "{label} = {v}: {:?}",
                    h.state()
                        .adaptation
                        .result
                        .as_ref()
                        .map(|r| r.as_ref().err())
                )
            });
            assert_eq!(ad.applied, vec![(p, v)], "{label}");
            assert!(
                ad.comparison.rmse_n.iter().all(|x| x.is_finite()),
                "{label} = {v}"
            );
            h.get_by_label_contains("adapted verdict:");
        }
        h.get_by_label("Reset (original motion)").click();
        h.run();
        let ad = h.state().adaptation.adapted().unwrap();
        assert!(ad.applied.is_empty());
        assert!(
            ad.comparison.rmse_n.iter().all(|x| *x < 1e-9),
            "{label}: {:?}",
            ad.comparison.rmse_n
        );
    }
}
