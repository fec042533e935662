//! Hand labelling on the trial on screen: a label at the current frame, the nearest removed,
//! undo and redo, the file's events and a session file's labels imported (the keys, the menu
//! and the timeline call these); the labels panel ([`LabellingPanel`]: the list of labels with
//! the session's state, and the question asked before quitting with labels not saved). The
//! labels themselves and their saving are in [`super::labels`].

use std::path::{Path, PathBuf};

use eframe::egui;

use super::detectors::{self, UseMode};
use super::dialog::Request;
use super::state::Shared;
use super::timeline;
use crate::events::Events;
use crate::session::{self, Foot, GaitEvent, Label, PlateChoice};

/// The labels panel's own state: where the labels were last saved as a copy, and the quit
/// question.
#[derive(Debug, Default)]
pub struct LabellingPanel {
    /// Where the labels were last saved with Save labels as…, and which they were (those are
    /// not lost on quitting; a later edit is).
    pub copied_to: Option<(PathBuf, Vec<Label>)>,
    /// The quit question is open (labels not saved).
    pub asking_to_quit: bool,
    /// The user chose to quit: the next close is not stopped.
    pub quit_confirmed: bool,
    /// "Write events into this C3D" asks its question.
    pub confirm_write: bool,
}

/// Puts a label of `event` for `side` at the current frame.
pub fn add_label(s: &mut Shared, event: GaitEvent, side: Foot) {
    let label = Label {
        event,
        side,
        time_s: s.frame_time_s(),
    };
    let tolerance = s.same_label_s();
    let Some(l) = &mut s.loaded else { return };
    s.notice = Some(if l.labels.add(label, tolerance) {
        format!("added {}", label.describe())
    } else {
        format!("{} is already there", label.describe())
    });
    s.after_edit();
}

/// Removes the label nearest to the current time.
pub fn remove_nearest_label(s: &mut Shared) {
    let now = s.time_s;
    let Some(l) = &mut s.loaded else { return };
    s.notice = Some(match l.labels.remove_nearest(now) {
        Some(removed) => format!("removed {}", removed.describe()),
        None => "no label to remove".into(),
    });
    s.after_edit();
}

pub fn undo(s: &mut Shared) {
    let Some(l) = &mut s.loaded else { return };
    s.notice = Some(
        if l.labels.undo() {
            "undone"
        } else {
            "nothing to undo"
        }
        .into(),
    );
    s.after_edit();
}

pub fn redo(s: &mut Shared) {
    let Some(l) = &mut s.loaded else { return };
    s.notice = Some(
        if l.labels.redo() {
            "redone"
        } else {
            "nothing to redo"
        }
        .into(),
    );
    s.after_edit();
}

/// Takes `events` (a detector's, the plates', the file's: `source` names them) as the hand
/// labels: replacing every label, or added where no label of the same foot and event lies within
/// [`detectors::NEAR_S`]; one undoable change, saved like every change. The labels are then
/// corrected as any: dragged on the timeline, nudged by a frame (Alt+Left/Right), removed (Del),
/// added (Q W O P).
pub fn use_as_labels(s: &mut Shared, source: &str, events: &Events, mode: UseMode) {
    let Some(l) = &mut s.loaded else { return };
    let new = detectors::labels_of(events);
    let msg = match mode {
        UseMode::Replace => {
            let before = l.labels.labels().len();
            l.labels.replace_all(&new);
            format!(
                "the {} of {source} replace the {} (Ctrl+Z: undo)",
                super::count(new.len(), "event", None),
                super::count(before, "hand label", None)
            )
        }
        UseMode::AddWhereNone => {
            let added = l.labels.import(&new, detectors::NEAR_S);
            let mut m = format!(
                "added {} of the {} of {source} as labels",
                added,
                super::count(new.len(), "event", None)
            );
            if added < new.len() {
                m += &format!(
                    " ({} had a label within {:.0} ms)",
                    new.len() - added,
                    detectors::NEAR_S * 1e3
                );
            }
            m
        }
    };
    s.notice = Some(msg);
    s.after_edit();
}

/// Moves the label nearest to the current time by `frames` point frames (one undoable change,
/// saved) and goes to it.
pub fn nudge_nearest(s: &mut Shared, frames: i64) {
    let now = s.time_s;
    let Some(l) = &mut s.loaded else { return };
    let rate = l.trial.point_rate_hz;
    let Some(i) = l.labels.nearest(now).filter(|_| rate > 0.0) else {
        s.notice = Some("no label to move".into());
        return;
    };
    let label = l.labels.labels()[i];
    let t = label.time_s + frames as f64 / rate;
    l.labels.move_label(i, t);
    s.notice = Some(format!(
        "moved the {} {} to {t:.3} s",
        label.side.name(),
        label.event.name()
    ));
    s.seek(t);
    s.after_edit();
}

/// Gives plate contact `index` (of the trial's facts) the user's `choice` (`None`: Auto),
/// saved in the session, and analyses again (the analysis takes the choices).
pub fn set_plate_choice(s: &mut Shared, index: usize, choice: Option<PlateChoice>) {
    let Some(l) = &mut s.loaded else { return };
    let Some(c) = l.facts.plate_contacts.get(index).cloned() else {
        return;
    };
    l.labels
        .set_plate_choice(&c.plate, c.on_s, c.last_s, choice);
    s.notice = Some(format!(
        "the contact on {} at {:.3} s: {}",
        c.plate,
        c.on_s,
        choice.map_or("automatic", PlateChoice::name)
    ));
    s.after_edit();
    s.analyse();
}

/// Adds the heel strikes and toe offs among the file's own events (C3D EVENT group).
pub fn import_file_events(s: &mut Shared) {
    let tolerance = s.same_label_s();
    let Some(l) = &mut s.loaded else { return };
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
    s.notice = Some(msg);
    s.after_edit();
}

/// Adds the labels of a session file to the trial's.
pub fn import_labels_from(s: &mut Shared, path: &Path) {
    let tolerance = s.same_label_s();
    let Some(l) = &mut s.loaded else { return };
    match super::labels::load_accepting_bom(path) {
        Ok(Some(file)) => {
            let added = l.labels.import(&file.labels, tolerance);
            s.notice = Some(format!(
                "imported {added} of the {} of {}",
                super::count(file.labels.len(), "label", None),
                path.display()
            ));
            s.after_edit();
        }
        Ok(None) => s.error = Some(format!("{}: no such file", path.display())),
        Err(e) => s.error = Some(e.to_string()),
    }
}

/// What the user chose for a session changed by another window: reload theirs, keep mine
/// beside it, or overwrite.
pub fn resolve_conflict(s: &mut Shared, choice: Resolve) {
    let Some(l) = &mut s.loaded else { return };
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
            Ok(
                "the session was overwritten with these labels (its previous content is in .bak)"
                    .into(),
            )
        }
    };
    match result {
        Ok(msg) => {
            s.notice = Some(msg);
            s.error = None;
            s.after_edit();
        }
        Err(e) => s.error = Some(format!("labels not saved: {e}")),
    }
}

/// What the labels panel's buttons asked for in one frame.
#[derive(Default)]
struct Asked {
    retry: bool,
    aside: bool,
    import: bool,
    resolve: Option<Resolve>,
    seek: Option<f64>,
}

impl LabellingPanel {
    /// The labels panel: the counts and the session's state, the choices when the session
    /// cannot be saved, the file's events to import, and the list of labels (a click goes to
    /// one).
    pub fn ui(&mut self, ui: &mut egui::Ui, s: &mut Shared) {
        let Some(l) = &mut s.loaded else { return };
        let book = &l.labels;
        counts_ui(ui, book);
        let mut asked = Asked::default();
        if let Some(c) = &book.conflict {
            asked.resolve = conflict_ui(ui, c, book.path.as_deref());
        }
        if book.unreadable.is_some() {
            ui.horizontal_wrapped(|ui| {
                asked.aside = ui
                    .button("Set the unreadable file aside and save these labels")
                    .on_hover_text("renames it to ….unreadable-SECONDS; nothing is deleted")
                    .clicked();
                asked.retry = ui.button("Read it again").clicked();
            });
        }
        let events = l.trial.events.len();
        if events > 0 {
            asked.import = ui
                .button(format!("Import the file's events ({events})"))
                .on_hover_text("heel strikes / foot strikes and toe offs / foot offs with a foot")
                .clicked();
        }
        if l.path.as_deref().is_some_and(|p| {
            p.extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("c3d"))
        }) && ui
            .button("Write events into this C3D…")
            .on_hover_text(
                "the hand labels become the trial file's own EVENT group (asks first; a backup is kept)",
            )
            .clicked()
        {
            self.confirm_write = true;
        }
        if !book.labels().is_empty() {
            asked.seek = list_ui(ui, book);
        }
        do_asked(s, asked);
    }

    /// Writes the hand labels into the trial's own C3D file now (what the question's "Write"
    /// does): the notice or the error says what happened.
    pub fn write_into_trial(&mut self, s: &mut Shared) {
        self.confirm_write = false;
        let Some(l) = &mut s.loaded else { return };
        match super::files::write_events_into_trial(l) {
            Ok(msg) => {
                s.notice = Some(msg);
                s.error = None;
            }
            Err(e) => s.error = Some(format!("events not written into the C3D: {e}")),
        }
    }

    /// The question before writing events into the trial's own C3D: what changes, where the
    /// file as it is goes, Write or Cancel.
    pub fn write_ui(&mut self, ctx: &egui::Context, s: &mut Shared) {
        if !self.confirm_write {
            return;
        }
        let Some(l) = &s.loaded else {
            self.confirm_write = false;
            return;
        };
        let Some(path) = super::files::trial_c3d(l) else {
            self.confirm_write = false;
            return;
        };
        let labels = l.labels.labels().len();
        let (events, replaced) =
            super::c3d_events::events_for_export(l.labels.labels(), &l.trial.events);
        let backup = crate::io::write::backup_for(path).map_or_else(
            || "(no free backup name)".into(),
            |b| b.display().to_string(),
        );
        let mut write = false;
        egui::Window::new("Write events into this C3D?")
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
            .show(ctx, |ui| {
                ui.label(format!(
                    "{} becomes the EVENT group of {}: {} ({} of the file's kept: not a foot strike or foot off).",
                    super::count(labels, "hand label", None),
                    path.display(),
                    super::count(events.len(), "event", None),
                    events.len() - labels
                ));
                if replaced > 0 {
                    ui.label(format!(
                        "The file's {} are replaced by the labels.",
                        super::count(replaced, "foot strike/off event", None)
                    ));
                }
                ui.label("Only the EVENT group changes; the points and analog samples are copied unchanged.");
                ui.label(format!("The file as it is now is kept as {backup}."));
                ui.horizontal(|ui| {
                    write = ui.button("Write").clicked();
                    if ui.button("Cancel").clicked() {
                        self.confirm_write = false;
                    }
                });
            });
        if write {
            self.write_into_trial(s);
        }
    }

    /// Saved a copy of the labels in `to` (those are not lost on quitting).
    pub fn copied(&mut self, to: &Path, labels: &[Label]) {
        self.copied_to = Some((to.to_path_buf(), labels.to_vec()));
    }

    /// How many labels would be lost on quitting now (none when they are saved, or a copy
    /// was saved with Save labels as… since the last change).
    pub fn unsaved(&self, s: &Shared) -> usize {
        match &s.loaded {
            Some(l) if l.labels.unsaved => {
                let copied = self
                    .copied_to
                    .as_ref()
                    .is_some_and(|(_, kept)| kept.as_slice() == l.labels.labels());
                if copied {
                    0
                } else {
                    l.labels.labels().len()
                }
            }
            _ => 0,
        }
    }

    /// A close of the window (Ctrl+Q, the menu, the window manager) with unsaved labels is
    /// stopped and asks first.
    pub fn quit_check(&mut self, ctx: &egui::Context, s: &Shared) {
        let closing = ctx.input(|i| i.viewport().close_requested());
        if closing && !self.quit_confirmed && self.unsaved(s) > 0 {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.asking_to_quit = true;
        }
    }

    /// The quit question: save the labels as…, write them beside the session, quit without
    /// saving, or stay.
    pub fn quit_ui(&mut self, ctx: &egui::Context, s: &mut Shared) {
        if !self.asking_to_quit {
            return;
        }
        let n = self.unsaved(s);
        if n == 0 {
            // Saved meanwhile (Save labels as…): quit as asked.
            self.asking_to_quit = false;
            self.quit_confirmed = true;
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            return;
        }
        let why = s
            .loaded
            .as_ref()
            .map(|l| l.labels.status())
            .unwrap_or_default();
        let stem = s.trial_stem();
        egui::Window::new("Quit with unsaved labels?")
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
            .show(ctx, |ui| {
                ui.label(if n == 1 {
                    "1 hand label is not saved.".to_string()
                } else {
                    format!("{n} hand labels are not saved.")
                });
                ui.label(egui::RichText::new(why).small().weak());
                ui.horizontal(|ui| {
                    if ui.button("Save labels as…").clicked() {
                        s.ask_file(Request::SaveLabelsAs, &format!("{stem}.locoproof.json"));
                    }
                    if ui.button("Quit without saving").clicked() {
                        self.asking_to_quit = false;
                        self.quit_confirmed = true;
                        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                    }
                    if ui.button("Stay").clicked() {
                        self.asking_to_quit = false;
                    }
                });
            });
    }
}

/// The labels' counts per foot and event, and the session's state (red when not saved).
fn counts_ui(ui: &mut egui::Ui, book: &super::labels::LabelBook) {
    let count = |e: GaitEvent, f: Foot| {
        book.labels()
            .iter()
            .filter(|x| x.event == e && x.side == f)
            .count()
    };
    ui.strong(format!(
        "Hand labels: {} (left {} HS / {} TO, right {} HS / {} TO)",
        book.labels().len(),
        count(GaitEvent::HeelStrike, Foot::Left),
        count(GaitEvent::ToeOff, Foot::Left),
        count(GaitEvent::HeelStrike, Foot::Right),
        count(GaitEvent::ToeOff, Foot::Right),
    ));
    let status = book.status();
    let bad = status.starts_with("NOT SAVED");
    let text = egui::RichText::new(status).small();
    ui.label(if bad {
        text.color(egui::Color32::LIGHT_RED)
    } else {
        text.weak()
    });
}

/// A session another window changed: what happened and the three ways out.
fn conflict_ui(ui: &mut egui::Ui, conflict: &str, session: Option<&Path>) -> Option<Resolve> {
    ui.label(
        egui::RichText::new(conflict)
            .small()
            .color(egui::Color32::LIGHT_RED),
    );
    let mine = session.map(session::mine_path);
    let mine_name = mine
        .as_deref()
        .and_then(|p| p.file_name())
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let mut resolve = None;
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
            .on_hover_text(
                "these labels go to that file beside the session, then the file's labels are read",
            )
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
    resolve
}

/// The labels in time order, a button each that goes to its time.
fn list_ui(ui: &mut egui::Ui, book: &super::labels::LabelBook) -> Option<f64> {
    let sorted = book.session.sorted_labels();
    let row_height = ui.text_style_height(&egui::TextStyle::Monospace) + 2.0;
    let mut seek = None;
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
    seek
}

/// Does what the labels panel's buttons asked for.
fn do_asked(s: &mut Shared, asked: Asked) {
    if let Some(l) = &mut s.loaded {
        if asked.retry {
            l.labels.retry_read();
            s.error = l.labels.unreadable.clone();
        }
        if asked.aside {
            match l.labels.set_aside_unreadable() {
                Ok(to) => {
                    s.notice = Some(format!("the unreadable session is now {}", to.display()));
                    s.error = None;
                }
                Err(e) => s.error = Some(e),
            }
            s.after_edit();
        }
    }
    if let Some(r) = asked.resolve {
        resolve_conflict(s, r);
    }
    if asked.import {
        import_file_events(s);
    }
    if let Some(t) = asked.seek {
        s.seek(t);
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
