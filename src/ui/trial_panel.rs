//! The Trial side panel: the subject and analysis settings with the verdict, the hand labels,
//! and what each file holds.

use eframe::egui;

use super::app::App;

impl App {
    /// The subject panel (mass, sex, filter cut-off) and the validation verdict.
    pub(super) fn analysis_ui(&mut self, ui: &mut egui::Ui) {
        ui.strong("Subject and analysis");
        let before = self.subject.clone();
        ui.horizontal(|ui| {
            let label = ui.label("mass (kg, 0 = unknown)");
            ui.add(
                egui::DragValue::new(&mut self.subject.mass_kg)
                    .range(0.0..=400.0)
                    .speed(0.5),
            )
            .labelled_by(label.id);
        });
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.subject.female, "female tables");
            let label = ui.label("low-pass");
            ui.add(
                egui::DragValue::new(&mut self.subject.cutoff_hz)
                    .range(1.0..=20.0)
                    .speed(0.1)
                    .suffix(" Hz"),
            )
            .labelled_by(label.id);
            ui.checkbox(&mut self.subject.vaughan_legs, "Vaughan legs")
                .on_hover_text(
                    "Vaughan et al. 1999 regressions for thighs, shanks and feet, circumferences \
                     estimated; the feet need the malleolus measurements (command line: --tables \
                     vaughan --malleolus-height --malleolus-width)",
                );
        });
        if self.subject != before {
            self.analyse();
        }
        let Some(l) = &self.loaded else { return };
        match &l.analysis {
            None => {}
            Some(Err(e)) => {
                ui.colored_label(egui::Color32::LIGHT_RED, format!("analysis failed: {e}"));
            }
            Some(Ok(a)) => {
                let b = &a.model.body;
                ui.label(format!(
                    "{} marker set, {:.1} kg ({:?}), {:.3} m ({:?}), events by {}",
                    a.model.markerset,
                    b.mass_kg,
                    b.mass_source,
                    b.height_m,
                    b.height_source,
                    a.events_method
                ));
                let colour = if a.validation.verdict == "valid" {
                    egui::Color32::LIGHT_GREEN
                } else {
                    egui::Color32::from_rgb(255, 170, 90)
                };
                ui.colored_label(colour, format!("verdict: {}", a.validation.verdict));
                if let Some(r) = &a.validation.rmse {
                    ui.label(format!(
                        "GRF RMS vs plates (% BW, vertical / fore-aft / lateral): left {:.1} / {:.1} / {:.1}, right {:.1} / {:.1} / {:.1}",
                        r.left_bw[0] * 100.0,
                        r.left_bw[1] * 100.0,
                        r.left_bw[2] * 100.0,
                        r.right_bw[0] * 100.0,
                        r.right_bw[1] * 100.0,
                        r.right_bw[2] * 100.0
                    ));
                }
                for c in &a.validation.checks {
                    let mark = if c.passed() { "ok  " } else { "FAIL" };
                    ui.label(format!("{mark} {}", c.name))
                        .on_hover_text(&c.detail);
                }
            }
        }
    }

    pub(super) fn summary_ui(&mut self, ui: &mut egui::Ui) {
        let Some(l) = &self.loaded else {
            ui.label("No trial. File > Open…, or drop a file on the window.");
            return;
        };
        ui.heading(&l.name);
        ui.separator();
        self.labels_ui(ui);
        ui.separator();
        let Some(l) = &self.loaded else { return };
        // The files' details (every marker label, plates, events) fold away by default: the
        // headline says what was read, and a page of text redrawn at every frame of playback
        // costs a few milliseconds on a software renderer.
        egui::ScrollArea::vertical()
            .id_salt("summary")
            .show(ui, |ui| {
                for (i, t) in std::iter::once(&l.trial).chain(&l.forces).enumerate() {
                    let text = crate::trial::summary::text(t);
                    let (first, rest) = text.split_once('\n').unwrap_or((&text, ""));
                    // "TRC trial: 151 frames at 60 Hz"; the span and axis are in the details.
                    let (headline, more) = first.split_once(" (").unwrap_or((first, ""));
                    let details = if more.is_empty() {
                        rest.to_owned()
                    } else {
                        format!("({more}\n{rest}")
                    };
                    egui::CollapsingHeader::new(headline)
                        .id_salt(("file details", i))
                        .default_open(false)
                        .show(ui, |ui| ui.monospace(details.trim_end()));
                }
            });
    }
}
