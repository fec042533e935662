//! Hand labelling on the app: a label at the current frame, the nearest removed, undo and redo,
//! the file's events imported (the keys, the menu and the timeline call these), and the side
//! panel's list of labels with the session's state. The labels themselves and their saving are
//! in [`super::labels`].

use eframe::egui;

use super::app::App;
use super::timeline;
use crate::session::{self, Foot, GaitEvent, Label};

impl App {
    /// Puts a label of `event` for `side` at the current frame.
    pub fn add_label(&mut self, event: GaitEvent, side: Foot) {
        let label = Label {
            event,
            side,
            time_s: self.frame_time_s(),
        };
        let tolerance = self.same_label_s();
        let Some(l) = &mut self.loaded else { return };
        self.notice = Some(if l.labels.add(label, tolerance) {
            format!("added {}", label.describe())
        } else {
            format!("{} is already there", label.describe())
        });
        self.after_edit();
    }

    /// Removes the label nearest to the current time.
    pub fn remove_nearest_label(&mut self) {
        let now = self.time_s;
        let Some(l) = &mut self.loaded else { return };
        self.notice = Some(match l.labels.remove_nearest(now) {
            Some(removed) => format!("removed {}", removed.describe()),
            None => "no label to remove".into(),
        });
        self.after_edit();
    }

    pub fn undo(&mut self) {
        let Some(l) = &mut self.loaded else { return };
        self.notice = Some(
            if l.labels.undo() {
                "undone"
            } else {
                "nothing to undo"
            }
            .into(),
        );
        self.after_edit();
    }

    pub fn redo(&mut self) {
        let Some(l) = &mut self.loaded else { return };
        self.notice = Some(
            if l.labels.redo() {
                "redone"
            } else {
                "nothing to redo"
            }
            .into(),
        );
        self.after_edit();
    }

    /// Adds the heel strikes and toe offs among the file's own events (C3D EVENT group).
    pub fn import_file_events(&mut self) {
        let tolerance = self.same_label_s();
        let Some(l) = &mut self.loaded else { return };
        let (found, skipped) = session::labels_from_events(&l.trial.events);
        let added = l.labels.import(&found, tolerance);
        let mut msg = format!(
            "imported {added} of the file's {} as labels",
            super::count(l.trial.events.len(), "event", None)
        );
        if found.len() > added {
            msg += &format!(" ({} already there)", found.len() - added);
        }
        if skipped > 0 {
            msg += &format!(" ({skipped} are not a heel strike or toe off of a known foot)");
        }
        self.notice = Some(msg);
        self.after_edit();
    }

    /// Shows a failed save, or a session changed by another window, as the window's error.
    pub(super) fn after_edit(&mut self) {
        let Some(l) = self.loaded.as_ref() else {
            return;
        };
        if let Some(c) = &l.labels.conflict {
            let mine = l
                .labels
                .path
                .as_deref()
                .map(session::mine_path)
                .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
                .unwrap_or_default();
            self.error = Some(format!(
                "labels not saved: {c}. Choose in the labels panel: reload theirs / keep mine as {mine} / overwrite"
            ));
        } else if let Some(e) = &l.labels.save_error {
            self.error = Some(format!("labels not saved: {e}"));
        }
    }

    pub(super) fn labels_ui(&mut self, ui: &mut egui::Ui) {
        let Some(l) = &mut self.loaded else { return };
        let count = |e: GaitEvent, s: Foot| {
            l.labels
                .labels()
                .iter()
                .filter(|x| x.event == e && x.side == s)
                .count()
        };
        ui.strong(format!(
            "Hand labels: {} (left {} HS / {} TO, right {} HS / {} TO)",
            l.labels.labels().len(),
            count(GaitEvent::HeelStrike, Foot::Left),
            count(GaitEvent::ToeOff, Foot::Left),
            count(GaitEvent::HeelStrike, Foot::Right),
            count(GaitEvent::ToeOff, Foot::Right),
        ));
        let status = l.labels.status();
        let bad = status.starts_with("NOT SAVED");
        let text = egui::RichText::new(status).small();
        ui.label(if bad {
            text.color(egui::Color32::LIGHT_RED)
        } else {
            text.weak()
        });
        let mut retry = false;
        let mut aside = false;
        let mut resolve = None;
        if let Some(c) = &l.labels.conflict {
            ui.label(
                egui::RichText::new(c)
                    .small()
                    .color(egui::Color32::LIGHT_RED),
            );
            let mine = l.labels.path.as_deref().map(session::mine_path);
            let mine_name = mine
                .as_deref()
                .and_then(|p| p.file_name())
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
            ui.horizontal_wrapped(|ui| {
                if ui
                    .button("Reload theirs")
                    .on_hover_text("the file's labels replace these (Undo brings these back)")
                    .clicked()
                {
                    resolve = Some(Resolve::Theirs);
                }
                if ui
                    .button(format!("Keep mine as {mine_name}"))
                    .on_hover_text("these labels go to that file beside the session, then the file's labels are read")
                    .clicked()
                {
                    resolve = Some(Resolve::KeepMine);
                }
                if ui
                    .button("Overwrite")
                    .on_hover_text("these labels replace the file's (its content is kept as .bak)")
                    .clicked()
                {
                    resolve = Some(Resolve::Overwrite);
                }
            });
        }
        if l.labels.unreadable.is_some() {
            ui.horizontal_wrapped(|ui| {
                aside = ui
                    .button("Set the unreadable file aside and save these labels")
                    .on_hover_text("renames it to ….unreadable-SECONDS; nothing is deleted")
                    .clicked();
                retry = ui.button("Read it again").clicked();
            });
        }
        let events = l.trial.events.len();
        let mut import = false;
        if events > 0 {
            import = ui
                .button(format!("Import the file's events ({events})"))
                .on_hover_text("heel strikes / foot strikes and toe offs / foot offs with a foot")
                .clicked();
        }
        let mut seek = None;
        if !l.labels.labels().is_empty() {
            let sorted = l.labels.session.sorted_labels();
            let row_height = ui.text_style_height(&egui::TextStyle::Monospace) + 2.0;
            egui::ScrollArea::vertical()
                .id_salt("labels_list")
                .max_height(150.0)
                // Only the rows in view are laid out (a session may hold many labels).
                .show_rows(ui, row_height, sorted.len(), |ui, rows| {
                    for label in &sorted[rows] {
                        let text = egui::RichText::new(format!(
                            "{:>8.3} s  {} {}",
                            label.time_s,
                            label.side.name(),
                            label.event.name()
                        ))
                        .monospace()
                        .color(timeline::foot_colour(label.side));
                        if ui
                            .add(egui::Button::new(text).frame(false))
                            .on_hover_text("go to this label")
                            .clicked()
                        {
                            seek = Some(label.time_s);
                        }
                    }
                });
        }
        if retry {
            l.labels.retry_read();
            self.error = l.labels.unreadable.clone();
        }
        if aside {
            match l.labels.set_aside_unreadable() {
                Ok(to) => {
                    self.notice = Some(format!("the unreadable session is now {}", to.display()));
                    self.error = None;
                }
                Err(e) => self.error = Some(e),
            }
            self.after_edit();
        }
        if let Some(r) = resolve {
            self.resolve_conflict(r);
        }
        if import {
            self.import_file_events();
        }
        if let Some(t) = seek {
            self.time_s = t;
            self.playing = false;
        }
    }

    /// What the user chose for a session changed by another window: reload theirs, keep mine
    /// beside it, or overwrite.
    pub fn resolve_conflict(&mut self, choice: Resolve) {
        let Some(l) = &mut self.loaded else { return };
        let result = match choice {
            Resolve::Theirs => {
                l.labels.reload_theirs();
                match &l.labels.unreadable {
                    Some(why) => Err(why.clone()),
                    None => Ok(format!(
                        "read the session's {} labels from the file",
                        l.labels.labels().len()
                    )),
                }
            }
            Resolve::KeepMine => match l.labels.keep_mine_aside() {
                Ok(to) => match &l.labels.unreadable {
                    Some(why) => Err(format!("these labels are in {}; but {why}", to.display())),
                    None => Ok(format!(
                        "these labels are in {}; the session's {} labels were read from the file",
                        to.display(),
                        l.labels.labels().len()
                    )),
                },
                Err(e) => Err(e),
            },
            Resolve::Overwrite => {
                l.labels.overwrite();
                Ok("the session was overwritten with these labels (its previous content is in .bak)".into())
            }
        };
        match result {
            Ok(msg) => {
                self.notice = Some(msg);
                self.error = None;
                self.after_edit();
            }
            Err(e) => self.error = Some(format!("labels not saved: {e}")),
        }
    }
}

/// The choices offered when the session changed on disk since this window read it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resolve {
    /// The file's labels replace the window's.
    Theirs,
    /// The window's labels go to `NAME.locoproof.mine.json`, then the file's are read.
    KeepMine,
    /// The window's labels replace the file's.
    Overwrite,
}
