//! Files: reading a trial (by path, from the recent list, by drag and drop, or the embedded
//! sample), the file dialogs ([`FileDialogs`], over [`super::dialog`]), and the writers their
//! answers call (the labels as C3D events; a refusal to write over the trial's own inputs). The
//! app ([`super::app`]) does what each chosen path is for.

use std::path::{Path, PathBuf};

use eframe::egui;

use super::dialog::{Dialogs, Outcome, Request};
use super::labels::{self, LabelBook};
use super::state::{Loaded, Shared};
use crate::io::{self, OpenOptions};
use crate::session;

/// The file dialogs and what they remember between frames.
#[derive(Default)]
pub struct FileDialogs {
    /// The dialogs (system or built-in).
    pub dialogs: Dialogs,
    /// The file name proposed by the open save dialog.
    pub file_name: String,
    /// The last "system dialog unavailable" notice shown (said once).
    pub note_shown: Option<String>,
}

impl FileDialogs {
    /// Opens a file dialog for `request` (the system's, else the window's own); its answer
    /// comes from [`Self::ui`].
    pub fn ask(&mut self, ctx: &egui::Context, s: &Shared, request: Request, file_name: &str) {
        let dir = s.dialog_dir();
        self.file_name = file_name.to_string();
        self.dialogs.ask(ctx, request, &dir, file_name);
    }

    /// The dialogs' frame: waits for the system dialog, draws the built-in one; the paths
    /// chosen (a cancel is said in the notice).
    pub fn ui(&mut self, ctx: &egui::Context, s: &mut Shared) -> Vec<(Request, PathBuf)> {
        let dir = s.dialog_dir();
        let name = self.file_name.clone();
        let polled = self.dialogs.poll(&dir, &name);
        if polled.is_none() && self.dialogs.browser.is_some() {
            if let Some(why) = self.dialogs.system_unavailable.clone() {
                if self.note_shown.as_deref() != Some(why.as_str()) {
                    s.notice = Some(why.clone());
                    self.note_shown = Some(why);
                }
            }
        }
        let drawn = self.dialogs.dialogs_ui(ctx, &dir, &name);
        let mut chosen = Vec::new();
        for outcome in [polled, drawn].into_iter().flatten() {
            match outcome {
                Outcome::Chosen(r, p) => chosen.push((r, p)),
                Outcome::Cancelled(r) => s.notice = Some(format!("{}: cancelled", r.title())),
            }
        }
        chosen
    }
}

/// The embedded sample (its labels in the data directory), with the subject panel set for it.
pub fn load_sample(s: &mut Shared) -> Result<Loaded, String> {
    let trial =
        crate::samples::sample().map_err(|e| format!("cannot read the embedded sample: {e}"))?;
    let name = crate::samples::SAMPLE_TRC_NAME;
    let path = s.data_dir.as_deref().map(|d| session::path_in(d, name));
    let labels = LabelBook::open(path, name);
    // As `analyze` from the file on disk: the mass is not in the file, so the plates weigh the
    // subject (the same numbers everywhere; the panel takes 72.5).
    s.subject.mass_kg = None;
    s.subject.female = trial.subject.sex == Some(crate::trial::Sex::Female);
    Ok(Loaded::new(
        format!("{name} (embedded sample)"),
        None,
        trial,
        labels,
    ))
}

/// Reads a file (a marker file with a `NAME_grf.mot` beside it gets its forces), remembers it
/// and sets the subject panel from it; on failure the error to show.
pub fn load(s: &mut Shared, path: &Path) -> Result<Loaded, String> {
    let trial = io::open_capture(path, None, &OpenOptions::default())
        .map_err(|e| format!("cannot open {e}"))?;
    let file_name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into(),
    );
    // Where the trial's folder cannot be written, the session goes to the user data folder.
    let fallback = s
        .data_dir
        .as_deref()
        .map(|d| labels::fallback_path(d, path));
    let labels = LabelBook::with_fallback(session::path_beside(path), fallback, &file_name);
    s.settings.remember(path);
    s.subject.mass_kg = trial.subject.mass_kg;
    s.subject.female = trial.subject.sex == Some(crate::trial::Sex::Female);
    Ok(Loaded::new(
        path.display().to_string(),
        Some(path.to_path_buf()),
        trial,
        labels,
    ))
}

/// The files dropped on the window in this frame; while files hover over it, an overlay says
/// what a drop does.
pub fn dropped_files(ctx: &egui::Context) -> Vec<PathBuf> {
    let dropped: Vec<PathBuf> = ctx.input(|i| {
        i.raw
            .dropped_files
            .iter()
            .map(|f| f.path().to_path_buf())
            .collect()
    });
    let hovering = ctx.input(|i| !i.raw.hovered_files.is_empty());
    if hovering {
        let painter = ctx.layer_painter(egui::LayerId::new(
            egui::Order::Foreground,
            egui::Id::unique("drop_overlay"),
        ));
        let rect = ctx.content_rect();
        painter.rect_filled(rect, 0.0, egui::Color32::from_black_alpha(170));
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "Drop a trial (C3D, TRC, MOT/STO, BVH) to open it",
            egui::FontId::proportional(22.0),
            egui::Color32::WHITE,
        );
    }
    dropped
}

/// Refuses `to` when it is one of the files the trial on screen was read with (the list
/// every command checks its outputs against, `model::pipeline::files_read_with`).
pub fn refuse_trial_inputs(s: &Shared, to: &Path) -> Result<(), String> {
    let Some(from) = s.loaded.as_ref().and_then(|l| l.path.as_deref()) else {
        return Ok(());
    };
    let inputs = crate::model::pipeline::files_read_with(from, None);
    crate::io::write::refuse_inputs([to], &inputs).map_err(|e| e.to_string())
}

/// A copy of the trial's C3D file with the hand labels as its EVENT group.
pub fn export_labels_c3d(l: &Loaded, to: &Path) -> Result<String, String> {
    let from = trial_c3d(l).ok_or("the trial is not a C3D file: export the labels as CSV")?;
    if crate::io::write::same_file(from, to) {
        return Err("choose another file than the trial itself".into());
    }
    let bytes = std::fs::read(from).map_err(|e| format!("cannot read {}: {e}", from.display()))?;
    let (events, replaced) =
        super::c3d_events::events_for_export(l.labels.labels(), &l.trial.events);
    let out = super::c3d_events::with_events(&bytes, &events)?;
    write(to, &out)?;
    let mut msg = format!(
        "wrote {} with {} ({})",
        to.display(),
        super::count(events.len(), "event", None),
        super::count(l.labels.labels().len(), "hand label", None)
    );
    if replaced > 0 {
        msg += &format!("; the file's {replaced} foot strike/off events were replaced by them");
    }
    Ok(msg)
}

/// The trial's own C3D file, when it is one.
pub fn trial_c3d(l: &Loaded) -> Option<&Path> {
    l.path
        .as_deref()
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("c3d")))
}

/// Writes the hand labels into the trial's own C3D file as its EVENT group (the file's events
/// that are not a foot strike or foot off kept), after the user confirmed it: only the EVENT
/// group changes ([`super::c3d_events::with_events`]), the file as it was is kept as
/// `NAME.c3d.locoproof.bak` (or the next free numbered name), and the new file replaces it
/// atomically ([`crate::io::write::replace_input_keeping_backup`], the one write onto an input).
/// The trial on screen then has the written events.
pub fn write_events_into_trial(l: &mut Loaded) -> Result<String, String> {
    let from = trial_c3d(l)
        .ok_or("the trial is not a C3D file: export the labels as CSV")?
        .to_path_buf();
    let bytes = std::fs::read(&from).map_err(|e| format!("cannot read {}: {e}", from.display()))?;
    let (events, replaced) =
        super::c3d_events::events_for_export(l.labels.labels(), &l.trial.events);
    let out = super::c3d_events::with_events(&bytes, &events)?;
    let backup =
        crate::io::write::replace_input_keeping_backup(&from, &out).map_err(|e| e.to_string())?;
    l.trial.events = events
        .iter()
        .map(|e| crate::trial::Event {
            label: e.label.clone(),
            context: e.context,
            time_s: e.time_s,
            frame: l.trial.frame_at(e.time_s),
        })
        .collect();
    let mut msg = format!(
        "wrote {} into {} (the file as it was: {})",
        super::count(events.len(), "event", None),
        from.display(),
        backup.display()
    );
    if replaced > 0 {
        msg += &format!("; its {replaced} foot strike/off events were replaced by the labels");
    }
    Ok(msg)
}

/// [`crate::io::write_atomic`] with its error as text.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    crate::io::write_atomic(path, bytes).map_err(|e| e.to_string())
}
