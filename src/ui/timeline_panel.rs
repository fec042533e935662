//! The timeline panel under the 3D view: play and pause, speed, the time and frame, then the
//! tracks ([`super::timeline`]): the hand labels with the file's events, the plates' contacts
//! and the bouts; the physics checks' frames (or, with the detector panel open, each
//! detector's events); the labelling keys and the last notice.

use eframe::egui;

use super::detectors::DetectorPanel;
use super::keys::KEY_HELP;
use super::state::Shared;
use super::timeline;

/// The panel; `detectors` when the detector panel is open (its track replaces the physics').
pub fn ui(ui: &mut egui::Ui, s: &mut Shared, detectors: Option<&DetectorPanel>) {
    let span = s.duration();
    controls_ui(ui, s, span);
    // The tracks draw the time the controls left (a label dragged moves it for the next frame).
    let now = s.time_s;
    labels_ui(ui, s, span, now);
    let seek = match detectors {
        None => physics_ui(ui, s, span, now),
        Some(d) => {
            let rows: Vec<timeline::DetectorRow<'_>> = d
                .results
                .iter()
                .filter(|r| d.is_shown(r.method))
                .map(|r| timeline::DetectorRow {
                    method: r.method,
                    events: &r.events,
                })
                .collect();
            timeline::detector_track_ui(ui, &rows, d.reference_events(), span, now)
        }
    };
    if let Some(t) = seek {
        s.seek(t);
    }
    ui.horizontal_wrapped(|ui| {
        ui.label(
            egui::RichText::new(format!("Labels at the current frame: {KEY_HELP}"))
                .small()
                .weak(),
        );
    });
    if let Some(n) = &s.notice {
        ui.label(egui::RichText::new(super::plain(n)).small());
    }
}

/// Play/pause, the speed, the time and the frame.
fn controls_ui(ui: &mut egui::Ui, s: &mut Shared, (t0, t1): (f64, f64)) {
    ui.horizontal(|ui| {
        let label = if s.playing { "Pause" } else { "Play" };
        if ui
            .add_sized([56.0, 20.0], egui::Button::new(label))
            .on_hover_text("Space")
            .clicked()
        {
            s.playing = !s.playing;
        }
        ui.add(egui::Slider::new(&mut s.settings.speed, 0.1..=2.0).text("speed"));
        ui.separator();
        ui.label("time");
        ui.add(
            egui::DragValue::new(&mut s.time_s)
                .range(t0..=t1.max(t0))
                .speed(0.01)
                .max_decimals(3)
                .suffix(" s"),
        );
        ui.label(format!(
            "frame {} of {}",
            s.frame(),
            s.loaded.as_ref().map_or(0, |l| l.trial.frames())
        ));
        ui.separator();
        ui.label(egui::RichText::new("click or drag on the track to move in time").weak());
    });
}

/// The label track: a drag moves a label (snapped to a point frame), a click moves in time.
fn labels_ui(ui: &mut egui::Ui, s: &mut Shared, span: (f64, f64), now: f64) {
    let Some(l) = &mut s.loaded else { return };
    let trial = &l.trial;
    let snap = |t: f64| {
        if trial.point_rate_hz > 0.0 && trial.frames() > 0 {
            let f = trial.frame_at(t).clamp(0, trial.frames() as i64 - 1);
            trial.frame_time_s(f as usize)
        } else {
            t
        }
    };
    let before = (l.labels.save_error.clone(), l.labels.conflict.clone());
    let out = timeline::label_track_ui(
        ui,
        &mut l.labels,
        span,
        now,
        &snap,
        timeline::ExtraRows {
            file_events: &l.trial.events,
            contacts: &l.facts.plate_contacts,
            bouts: match &l.analysis {
                Some(Ok(a)) => &a.bouts,
                _ => &[],
            },
            gaps: timeline::GapRows {
                spans: &l.facts.gap_spans,
                first_frame_time_s: l.trial.first_frame_time_s,
                rate_hz: l.trial.point_rate_hz,
            },
        },
    );
    let changed = (l.labels.save_error.clone(), l.labels.conflict.clone()) != before;
    if let Some(t) = out.seek_s {
        s.seek(t);
    }
    if let Some(m) = out.moved {
        s.notice = Some(format!(
            "moved the {} {} to {:.3} s",
            m.side.name(),
            m.event.name(),
            m.time_s
        ));
    }
    if changed {
        s.after_edit();
    }
}

/// The laws of physics, as tracks: what each judged, near its bound, and fails; the time a
/// click asks for (`now`: the time the tracks draw). Folded (the setting, toggled by the
/// track's heading), one row holds them all: a frame is as bad as its worst law.
fn physics_ui(ui: &mut egui::Ui, s: &mut Shared, span: (f64, f64), now: f64) -> Option<f64> {
    let folded = s.settings.fold_physics;
    let a = s.analysed()?;
    let rows: Vec<timeline::PhysicsRow<'_>> = a
        .validation
        .checks
        .iter()
        .filter(|c| c.family() == crate::dynamics::verdict::Family::Physics)
        .map(|c| timeline::PhysicsRow {
            name: c.id.short_name(),
            what: &c.name,
            checked: &c.frames,
            borderline: &c.borderline,
            failing: &c.failing,
        })
        .collect();
    let merged = folded.then(|| timeline::FoldedRows::new(&rows));
    let out = match &merged {
        Some(m) => timeline::physics_track_ui(ui, &[m.row()], &a.time_s, span, now, true),
        None => timeline::physics_track_ui(ui, &rows, &a.time_s, span, now, false),
    };
    if out.toggle {
        s.settings.fold_physics = !folded;
    }
    out.seek_s
}
