#![cfg(feature = "gui")]
//! The plot panel's stacked plots (issue 27 item 1), driven headless with egui_kittest on
//! walking2.c3d: three plots shown one above the other sharing one time axis (a Ctrl + wheel zoom
//! over one zooms them all), the panel's height kept, the joint angles in degrees, and the knee
//! angle over the gait cycle with each cycle, their mean ± SD and the corpus' normative band.

use std::path::{Path, PathBuf};

use eframe::egui::{self, Modifiers};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use locoproof::ui::{App, PlotChoice, SeriesKind};

mod ui_common;
use ui_common::TempDir;

fn walking2_in(dir: &TempDir) -> PathBuf {
    let to = dir.path().join("walking2.c3d");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/walking2.c3d"),
        &to,
    )
    .unwrap();
    to
}

fn harness(app: App) -> Harness<'static, App> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(move |_cc| app);
    h.run();
    h
}

const THREE: [&str; 3] = ["vertical GRF", "knee angle", "knee moment"];

const ALL: [&str; 9] = [
    "vertical GRF",
    "fore-aft GRF",
    "lateral GRF",
    "hip angle",
    "knee angle",
    "ankle angle",
    "hip moment",
    "knee moment",
    "ankle moment",
];

fn three_plots(dir: &TempDir) -> Harness<'static, App> {
    let mut app = App::with_data_dir(Some(walking2_in(dir)), Some(dir.path().to_path_buf()));
    app.plots.set_stack(&THREE);
    let mut h = harness(app);
    h.run_steps(3);
    h
}

/// Three plots, top to bottom, each a share of the panel, none overlapping, all over the same
/// time span; a Ctrl + wheel over the bottom one zooms all three alike; the panel keeps its
/// height through it; the settings remember the stack.
#[test]
fn three_stacked_plots_share_one_time_axis() {
    let dir = TempDir::new("stack");
    let mut h = three_plots(&dir);
    let panel = h.state().plots.panel.unwrap();
    let areas = h.state().plots.areas.clone();
    let choices: Vec<PlotChoice> = areas.iter().map(|a| a.0).collect();
    assert_eq!(
        choices,
        [
            PlotChoice::Vertical,
            PlotChoice::KneeAngle,
            PlotChoice::Knee
        ]
    );
    for w in areas.windows(2) {
        assert!(
            w[0].1.bottom() <= w[1].1.top(),
            "{:?} over {:?}",
            w[0].1,
            w[1].1
        );
        assert!((w[0].2 .0 - w[1].2 .0).abs() < 1e-9 && (w[0].2 .1 - w[1].2 .1).abs() < 1e-9);
    }
    for a in &areas {
        // The bottom plot gives its time axis' labels part of its share.
        assert!(a.1.height() > 25.0, "{:?}: {} px", a.0, a.1.height());
        assert!(panel.contains_rect(a.1), "{:?} outside the panel", a.0);
    }
    assert_eq!(h.state().shared.settings.plots, THREE);
    let (span0, bottom) = (areas[2].2, areas[2].1);
    h.event(egui::Event::PointerMoved(bottom.center()));
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, 200.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
        modifiers: Modifiers::CTRL,
    });
    h.run_steps(30);
    let after = h.state().plots.areas.clone();
    let (a, b) = after[2].2;
    assert!(
        b - a < 0.7 * (span0.1 - span0.0),
        "Ctrl + wheel: {span0:?} became {a}–{b}"
    );
    for x in &after {
        assert!(
            (x.2 .0 - a).abs() < 1e-9 && (x.2 .1 - b).abs() < 1e-9,
            "{:?} shows {:?}, the zoomed plot {a}–{b}",
            x.0,
            x.2
        );
    }
    let end = h.state().plots.panel.unwrap();
    assert!(
        (end.height() - panel.height()).abs() < 1.0,
        "{panel:?} → {end:?}"
    );
}

/// The knee angle is in degrees with its unit on the axis, per foot, from the model.
#[test]
fn the_knee_angle_is_in_degrees() {
    let dir = TempDir::new("angle");
    let mut h = three_plots(&dir);
    h.state_mut().plots.choice = PlotChoice::KneeAngle;
    h.run();
    let data = h.state().plot_data();
    assert_eq!(data.y_label, "knee angle (deg)");
    let values: Vec<f64> = data
        .series
        .iter()
        .flat_map(|s| &s.points)
        .map(|p| p[1])
        .filter(|v| v.is_finite())
        .collect();
    assert!(values.len() > 100);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!((40.0..90.0).contains(&max), "knee flexion up to {max}°");
    assert_eq!(data.series.len(), 2, "left and right");
}

/// Over the gait cycle the knee angle shows each cycle thin, the mean of each foot's cycles with
/// ± 1 SD filled, and the corpus' band named "corpus walks (N trials)"; the notes say the cycles
/// come from the detectors (walking2 has no events and no labels).
#[test]
fn the_knee_angle_per_cycle_has_its_band() {
    let dir = TempDir::new("cycle");
    let mut h = three_plots(&dir);
    h.state_mut().plots.choice = PlotChoice::KneeAngle;
    h.get_by_label("% gait cycle").click();
    h.run_steps(3);
    assert!(h.state().plots.view.gait_cycle);
    let data = h.state().plot_data();
    assert_eq!(data.x_range, (0.0, 100.0));
    assert!(data.series.iter().any(|s| s.thin), "no cycle drawn thin");
    let means: Vec<_> = data.series.iter().filter(|s| !s.thin).collect();
    assert!(!means.is_empty(), "no mean");
    for m in &means {
        assert_eq!(m.points.len(), 101, "{}", m.name);
        assert!(m.name.contains("mean of"), "{}", m.name);
    }
    let band = data
        .areas
        .iter()
        .find(|a| a.name.starts_with("corpus walks ("))
        .expect("the normative band");
    assert_eq!(band.lo.len(), 101);
    assert!(band.lo.iter().zip(&band.hi).all(|(l, h)| l < h));
    let notes = data.notes.join(" · ");
    assert!(notes.contains("from the detectors"), "{notes}");
    assert!(notes.contains("grey band: corpus walks ("), "{notes}");
    assert!(
        h.query_all_by_label_contains("corpus walks (").count() >= 1,
        "the band is not named on screen"
    );
}

/// Over the gait cycle the knee moment is drawn against the corpus' moment band in the curve's
/// unit: in N·m the stored band (per kg) times walking2's mass, said in the notes; with
/// "N·m/kg" ticked the stored band itself. The notes give the band's cycles, and say that the
/// moment from the plates keeps only the cycles whose stance the plates measure completely
/// (walking2: none of its whole cycles; its one measured stance has no next heel strike).
#[test]
fn the_knee_moment_per_cycle_has_its_band_in_the_curves_unit() {
    let dir = TempDir::new("moment-band");
    let mut app = App::with_data_dir(Some(walking2_in(&dir)), Some(dir.path().to_path_buf()));
    app.plots.set_stack(&["knee moment"]);
    let mut h = harness(app);
    h.run_steps(3);
    h.get_by_label("% gait cycle").click();
    h.run_steps(3);
    let stored = locoproof::events::cycles::Norms::stored().unwrap();
    let band = &stored.band("knee_moment_nm_per_kg").unwrap().stats;
    let mass_kg = h
        .state()
        .shared
        .loaded
        .as_ref()
        .unwrap()
        .analysed()
        .unwrap()
        .model
        .body
        .mass_kg;
    let drawn = |h: &Harness<'static, App>| {
        let data = h.state().plot_data();
        let area = data
            .areas
            .iter()
            .find(|a| a.name.starts_with("corpus walks ("))
            .expect("the moment band")
            .clone();
        (area, data.notes.join(" · "), data.y_label)
    };
    let (area, notes, y) = drawn(&h);
    assert_eq!(y, "knee moment (N·m)");
    for p in 0..band.mean.len() {
        let want = (band.mean[p] + band.sd[p]) * mass_kg;
        assert!(
            (area.hi[p] - want).abs() < 1e-9,
            "{p}: {} drawn, {want}",
            area.hi[p]
        );
    }
    assert!(
        notes.contains(&format!("{} cycles of ", band.cycles)),
        "{notes}"
    );
    assert!(
        notes.contains(&format!("× this trial's {mass_kg:.1} kg")),
        "{notes}"
    );
    assert!(
        notes.contains("whose stance the plates measure completely"),
        "{notes}"
    );
    h.get_by_label("N·m/kg").click();
    h.run_steps(3);
    let (area, notes, y) = drawn(&h);
    assert_eq!(y, "knee moment (N·m/kg)");
    for p in 0..band.mean.len() {
        let want = band.mean[p] - band.sd[p];
        assert!(
            (area.lo[p] - want).abs() < 1e-9,
            "{p}: {} drawn, {want}",
            area.lo[p]
        );
    }
    assert!(!notes.contains("× this trial's"), "{notes}");
}

/// A one-sided set (the corpus's sample21: markers on one leg only) is analysed, and its plots
/// draw no force or moment estimated from the motion (the estimate shares the body's force
/// between two feet, one of them unobserved): the notes say why. Its angles are drawn. Every
/// plot is made, over time and over the gait cycle (the unobserved leg's moments once panicked).
#[test]
fn a_one_sided_set_draws_no_estimated_forces_or_moments() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/gait-corpus/c3d/sample_21__sample21.c3d");
    if !file.exists() {
        eprintln!("skipped: {} is not beside the clone", file.display());
        return;
    }
    let dir = TempDir::new("one-sided");
    let to = dir.path().join("sample21.c3d");
    std::fs::copy(&file, &to).unwrap();
    let mut app = App::with_data_dir(Some(to), Some(dir.path().to_path_buf()));
    assert!(
        matches!(
            app.shared.loaded.as_ref().and_then(|l| l.analysis.as_ref()),
            Some(Ok(_))
        ),
        "sample21 is analysed"
    );
    for cycle in [false, true] {
        app.plots.view.gait_cycle = cycle;
        for choice in ALL {
            app.plots.set_stack(&[choice]);
            let _ = app.plot_data();
        }
    }
    app.plots.view.gait_cycle = false;
    for choice in [
        "vertical GRF",
        "fore-aft GRF",
        "hip moment",
        "knee moment",
        "ankle moment",
    ] {
        app.plots.set_stack(&[choice]);
        let data = app.plot_data();
        assert!(
            data.series.iter().all(|s| s.kind == SeriesKind::Measured),
            "{choice}: {:?}",
            data.series.iter().map(|s| &s.name).collect::<Vec<_>>()
        );
        assert!(
            data.notes
                .iter()
                .any(|n| n.contains("estimated curves not drawn")),
            "{choice}: {:?}",
            data.notes
        );
    }
    app.plots.set_stack(&["knee angle"]);
    assert!(
        !app.plot_data().series.is_empty(),
        "the observed knee's angle"
    );
}

/// Every plot, over time and over the gait cycle, of every trial of tests/data/corpus and of the
/// shared gait corpus beside the clone: made without a panic (a trial's missing leg, plate or
/// event is a note, never an index out of range); a plot with no curve says why in its notes;
/// half the plots at least have a curve.
#[test]
fn every_plot_of_every_corpus_trial_is_made() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<PathBuf> = Vec::new();
    for dir in [
        root.join("tests/data/corpus"),
        root.join("../shared/data/gait-corpus/c3d"),
    ] {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        files.extend(
            entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file()),
        );
    }
    files.sort();
    assert!(files.len() >= 5, "{files:?}");
    let dir = TempDir::new("every-plot");
    let (mut made, mut drawn) = (0, 0);
    for file in &files {
        let to = dir.path().join(file.file_name().unwrap());
        std::fs::copy(file, &to).unwrap();
        let mut app = App::with_data_dir(Some(to), Some(dir.path().to_path_buf()));
        for cycle in [false, true] {
            app.plots.view.gait_cycle = cycle;
            for choice in ALL {
                app.plots.set_stack(&[choice]);
                let data = app.plot_data();
                made += 1;
                if data
                    .series
                    .iter()
                    .any(|s| s.points.iter().any(|p| p[1].is_finite()))
                {
                    drawn += 1;
                } else {
                    assert!(
                        !data.notes.is_empty(),
                        "{}: {choice}: nothing drawn and nothing said",
                        file.display()
                    );
                }
            }
        }
    }
    assert_eq!(made, files.len() * 18);
    assert!(2 * drawn >= made, "{drawn} of {made} plots have a curve");
}

/// The angles out of the sagittal plane: on walking2 (epicondyles and malleoli) the knee's
/// adduction is drawn per foot in degrees with its sign word; its ankle inversion, which needs
/// metatarsal markers it lacks, is not drawn and the notes say why; a BVH skeleton (joint
/// centres only) draws no hip rotation and says why, without a panic.
#[test]
fn the_three_plane_angles_are_drawn_or_said_missing() {
    let dir = TempDir::new("planes");
    let mut h = three_plots(&dir);
    h.state_mut().plots.choice = PlotChoice::KneeAdduction;
    h.run();
    let data = h.state().plot_data();
    assert_eq!(data.y_label, "knee adduction (deg)");
    assert!(
        data.notes.iter().any(|n| n.contains("varus")),
        "{:?}",
        data.notes
    );
    for s in &data.series {
        let n = s.points.iter().filter(|p| p[1].is_finite()).count();
        assert!(n > 100, "{}: {n} finite points", s.name);
    }
    assert_eq!(data.series.len(), 2, "left and right");
    h.state_mut().plots.choice = PlotChoice::AnkleInversion;
    h.run();
    let data = h.state().plot_data();
    assert!(
        data.notes
            .iter()
            .any(|n| n.contains("not drawn") && n.contains("metatarsal")),
        "{:?}",
        data.notes
    );
    let bvh = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/131_01.bvh");
    let app = App::with_data_dir(Some(bvh), Some(dir.path().to_path_buf()));
    let mut h = harness(app);
    h.run_steps(3);
    h.state_mut().plots.choice = PlotChoice::HipRotation;
    h.run();
    let data = h.state().plot_data();
    assert!(
        data.series
            .iter()
            .all(|s| s.points.iter().all(|p| !p[1].is_finite())),
        "a skeleton has no hip rotation"
    );
    assert!(
        data.notes.iter().any(|n| n.contains("not drawn")),
        "{:?}",
        data.notes
    );
}

/// The box that divides by the body weight or mass is named for what the stack shows, and an
/// angle alone shows none (degrees have nothing to divide).
#[test]
fn the_normalise_box_follows_the_stack() {
    let dir = TempDir::new("norm-box");
    let mut app = App::with_data_dir(Some(walking2_in(&dir)), Some(dir.path().to_path_buf()));
    app.plots.set_stack(&["knee angle"]);
    let mut h = harness(app);
    h.run_steps(3);
    for unit in ["% BW", "N·m/kg", "% BW, N·m/kg"] {
        assert!(h.query_by_label(unit).is_none(), "{unit} beside an angle");
    }
    h.state_mut()
        .plots
        .set_stack(&["knee angle", "knee moment"]);
    h.run_steps(3);
    h.get_by_label("N·m/kg");
    h.state_mut().plots.set_stack(&THREE);
    h.run_steps(3);
    h.get_by_label("% BW, N·m/kg");
}
