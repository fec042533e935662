#![cfg(feature = "gui")]
//! The window a gait lab works in (issue 27), driven headless with egui_kittest on walking2.c3d:
//! the plot panel keeps the height its splitter set through mouse moves and clicks, and a click
//! on a plot control after a splitter drag is not lost.

use std::path::{Path, PathBuf};

use eframe::egui::{self, Modifiers};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use locoproof::ui::App;

mod ui_common;
use ui_common::TempDir;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// walking2.c3d copied into `dir` (a session written beside it stays out of tests/data).
fn walking2_in(dir: &TempDir) -> PathBuf {
    let to = dir.path().join("walking2.c3d");
    std::fs::copy(data("tests/data/walking2.c3d"), &to).unwrap();
    to
}

fn harness(app: App) -> Harness<'static, App> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(move |_cc| app);
    h.run();
    h
}

fn panel_height(h: &Harness<'_, App>) -> f32 {
    h.state()
        .plots
        .panel
        .expect("the plot panel was laid out")
        .height()
}

fn button(h: &mut Harness<'_, App>, pos: egui::Pos2, pressed: bool) {
    h.event(egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: Modifiers::NONE,
    });
    h.run();
}

/// Mouse moves over the 3D view and the plot, one frame each, as a user's hand makes them.
fn wander(h: &mut Harness<'_, App>) {
    for k in 0..12 {
        let f = k as f32 / 11.0;
        h.event(egui::Event::PointerMoved(egui::pos2(
            500.0 + 400.0 * f,
            200.0 + 500.0 * f,
        )));
        h.run();
    }
}

/// The plot panel keeps its height: through mouse moves (it used to shrink to its 150 px
/// minimum at the first move), through a drag of its splitter (it takes the dragged height),
/// and through the click that follows the drag, which reaches the plot control it was meant
/// for (the "% gait cycle" box).
#[test]
fn the_plot_panel_keeps_its_height() {
    let dir = TempDir::new("panel");
    let mut h = harness(App::with_data_dir(
        Some(walking2_in(&dir)),
        Some(dir.path().to_path_buf()),
    ));
    assert!(
        h.state().shared.loaded.is_some(),
        "walking2 opened: {:?}",
        h.state().shared.error
    );
    let start = panel_height(&h);
    assert!(start > 200.0, "the default height, {start} px");
    wander(&mut h);
    let after_moves = panel_height(&h);
    assert!(
        (after_moves - start).abs() < 1.0,
        "mouse moves changed the panel from {start} to {after_moves} px"
    );

    // Drag the splitter (the panel's top edge) 120 px up, the physics tracks folded first: open,
    // they leave a 1280 × 800 window room for about 35 px more while the 3D view keeps 150 px.
    h.get_by_label("- physics").click();
    h.run();
    assert!(
        (panel_height(&h) - start).abs() < 1.0,
        "folding the tracks keeps the plots' height"
    );
    let rect = h.state().plots.panel.unwrap();
    let x = rect.center().x;
    // Just inside the panel's edge, within the splitter's grab radius.
    let from = egui::pos2(x, rect.top() + 2.0);
    h.event(egui::Event::PointerMoved(from));
    h.run();
    button(&mut h, from, true);
    for k in 1..=6 {
        h.event(egui::Event::PointerMoved(egui::pos2(
            x,
            from.y - 20.0 * k as f32,
        )));
        h.run();
    }
    button(&mut h, egui::pos2(x, from.y - 120.0), false);
    let dragged = panel_height(&h);
    assert!(
        (dragged - (start + 120.0)).abs() < 4.0,
        "the drag set {dragged} px, {start} + 120 wanted"
    );

    // The click after the drag reaches the control and leaves the height alone.
    assert!(!h.state().plots.view.gait_cycle);
    let at = h.get_by_label("% gait cycle").rect().center();
    h.event(egui::Event::PointerMoved(at));
    h.run();
    button(&mut h, at, true);
    button(&mut h, at, false);
    h.run();
    assert!(
        h.state().plots.view.gait_cycle,
        "the click on \"% gait cycle\" was lost"
    );
    wander(&mut h);
    let end = panel_height(&h);
    assert!(
        (end - dragged).abs() < 1.0,
        "the click and moves changed the panel from {dragged} to {end} px"
    );
}

fn wheel(h: &mut Harness<'_, App>, at: egui::Pos2, dy: f32, ctrl: bool) {
    let modifiers = if ctrl {
        Modifiers::CTRL | Modifiers::COMMAND
    } else {
        Modifiers::NONE
    };
    h.event(egui::Event::PointerMoved(at));
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, dy),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
        modifiers,
    });
    // egui spreads a wheel's turn over a few frames.
    h.run_steps(30);
}

/// The y range shown holds every point of the curves inside the time span shown, with no more
/// than 25 % of room (the curves fill the plot's height: they never scroll off).
fn assert_y_fits(h: &Harness<'_, App>, what: &str) {
    let (_, (a, b)) = h.state().plots.area.unwrap();
    let (y0, y1) = h.state().plots.y.unwrap();
    let data = h.state().plot_data();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in data.series.iter().flat_map(|c| &c.points) {
        if p[0] >= a && p[0] <= b && p[1].is_finite() {
            lo = lo.min(p[1]);
            hi = hi.max(p[1]);
        }
    }
    if data.zero_line {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    assert!(lo.is_finite(), "{what}: no point in {a}–{b}");
    assert!(
        y0 <= lo && y1 >= hi,
        "{what}: y shown {y0:.1}–{y1:.1}, curves {lo:.1}–{hi:.1}"
    );
    assert!(
        y1 - y0 <= 1.25 * (hi - lo),
        "{what}: y shown {y0:.1}–{y1:.1} for curves {lo:.1}–{hi:.1}"
    );
}

/// Ctrl + wheel zooms in time at the pointer; the plain wheel then moves in time without
/// changing the span, and the y axis stays fitted to the curves in the span shown (the wheel
/// used to pan y until the curves vanished); "Reset view" shows the whole trial again; the F1
/// help says how.
#[test]
fn the_plot_zooms_and_pans_in_time() {
    let dir = TempDir::new("zoom");
    let mut h = harness(App::with_data_dir(
        Some(walking2_in(&dir)),
        Some(dir.path().to_path_buf()),
    ));
    let (area, (a0, b0)) = h.state().plots.area.unwrap();
    assert_y_fits(&h, "at the start");
    let at = egui::pos2(area.left() + 0.6 * area.width(), area.center().y);
    let y_before = h.state().plots.y.unwrap();
    wheel(&mut h, at, 200.0, true);
    let (_, (a1, b1)) = h.state().plots.area.unwrap();
    assert!(
        b1 - a1 < 0.7 * (b0 - a0),
        "Ctrl + wheel: span {a0:.3}–{b0:.3} s became {a1:.3}–{b1:.3} s"
    );
    assert!(a1 >= a0 - 1e-9 && b1 <= b0 + 1e-9);
    assert_y_fits(&h, "zoomed");
    for _ in 0..4 {
        wheel(&mut h, at, -120.0, false);
    }
    let (_, (a2, b2)) = h.state().plots.area.unwrap();
    assert!(
        ((b2 - a2) - (b1 - a1)).abs() < 1e-6 * (b1 - a1),
        "the wheel changed the span: {a1:.3}–{b1:.3} → {a2:.3}–{b2:.3}"
    );
    assert!(
        a2 > a1 + 0.05 * (b1 - a1),
        "the wheel did not move in time: {a1:.3} → {a2:.3}"
    );
    assert_y_fits(&h, "after the wheel");
    // Many turns the other way: time stops at the trial's start, the curves stay in view.
    for _ in 0..30 {
        wheel(&mut h, at, 400.0, false);
    }
    let (_, (a3, _)) = h.state().plots.area.unwrap();
    assert!(
        (a3 - a0).abs() < 1e-6 * (b0 - a0),
        "{a3} past the start {a0}"
    );
    assert_y_fits(&h, "at the start after many turns");
    // "Reset view": the whole trial, y fitted again.
    h.get_by_label("Reset view").click();
    h.run_steps(5);
    let (_, (a4, b4)) = h.state().plots.area.unwrap();
    assert!(
        (a4 - a0).abs() < 1e-6 && (b4 - b0).abs() < 1e-6,
        "Reset view: {a4}–{b4}, whole {a0}–{b0}"
    );
    let y_after = h.state().plots.y.unwrap();
    assert!(
        (y_after.0 - y_before.0).abs() < 1e-6 * (y_before.1 - y_before.0).abs().max(1.0),
        "y at the whole trial {y_after:?}, first {y_before:?}"
    );
    h.key_press(egui::Key::F1);
    h.run();
    h.get_by_label_contains("zoom in time");
}
