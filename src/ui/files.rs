//! Files: opening a trial (by path, from the recent list, by drag and drop, or the embedded
//! sample), the file dialogs ([`super::dialog`]) and what their answers do (open, export the
//! plot, save or export the labels, save or use a marker set), and the recent-files list.

use std::path::{Path, PathBuf};

use eframe::egui;

use super::app::{App, Loaded, Settings};
use super::dialog::{Outcome, Request};
use super::labels::{self, LabelBook};
use super::MAX_RECENT;
use crate::io::{self, OpenOptions};
use crate::session;

impl Settings {
    pub fn remember(&mut self, path: &Path) {
        let path = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        self.recent.retain(|p| *p != path);
        self.recent.insert(0, path);
        self.recent.truncate(MAX_RECENT);
    }
}

impl App {
    /// Shows the embedded sample (its labels in the data directory).
    pub fn open_sample(&mut self) {
        match crate::samples::sample() {
            Ok(trial) => {
                let name = crate::samples::SAMPLE_TRC_NAME;
                let path = self.data_dir.as_deref().map(|d| session::path_in(d, name));
                let labels = LabelBook::open(path, name);
                // As `analyze` from the file on disk: the mass is not in the file, so the
                // plates weigh the subject (the same numbers everywhere; the panel takes 72.5).
                self.subject.mass_kg = None;
                self.subject.female = trial.subject.sex == Some(crate::trial::Sex::Female);
                self.show(Loaded::new(
                    format!("{name} (embedded sample)"),
                    None,
                    trial,
                    labels,
                ));
            }
            Err(e) => self.error = Some(format!("cannot read the embedded sample: {e}")),
        }
    }

    /// Opens a file; on failure the current trial stays and the error is shown.
    pub fn open(&mut self, path: &Path) {
        // A marker file with a `NAME_grf.mot` beside it gets its forces.
        match io::open_capture(path, None, &OpenOptions::default()) {
            Ok(trial) => {
                let file_name = path.file_name().map_or_else(
                    || path.display().to_string(),
                    |n| n.to_string_lossy().into(),
                );
                // Where the trial's folder cannot be written, the session goes to the user
                // data folder.
                let fallback = self
                    .data_dir
                    .as_deref()
                    .map(|d| labels::fallback_path(d, path));
                let labels =
                    LabelBook::with_fallback(session::path_beside(path), fallback, &file_name);
                self.settings.remember(path);
                self.subject.mass_kg = trial.subject.mass_kg;
                self.subject.female = trial.subject.sex == Some(crate::trial::Sex::Female);
                self.show(Loaded::new(
                    path.display().to_string(),
                    Some(path.to_path_buf()),
                    trial,
                    labels,
                ));
            }
            Err(e) => {
                let mut msg = format!("cannot open {e}");
                if let Some(l) = &self.loaded {
                    msg += &format!(" (still showing {})", l.name);
                }
                self.error = Some(msg);
            }
        }
    }

    /// Files dropped on the window: the first one is opened.
    pub(super) fn dropped_files(&mut self, ctx: &egui::Context) {
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect()
        });
        if let Some(first) = dropped.first() {
            self.open(first);
            if dropped.len() > 1 && self.error.is_none() {
                self.notice = Some(format!(
                    "opened {} (the first of {} dropped files)",
                    first.display(),
                    dropped.len()
                ));
            }
        }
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
    }

    /// The folder a file dialog starts in: the trial's, else the home folder.
    pub(super) fn dialog_dir(&self) -> PathBuf {
        self.loaded
            .as_ref()
            .and_then(|l| l.path.as_deref())
            .and_then(Path::parent)
            .filter(|p| !p.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .or_else(|| std::env::var_os("HOME").map(PathBuf::from))
            .unwrap_or_else(|| PathBuf::from("."))
    }

    /// Opens a file dialog for `request` (the system's, else the window's own); its answer is
    /// handled when it comes ([`Self::dialogs_ui`]).
    pub fn ask_file(&mut self, ctx: &egui::Context, request: Request, file_name: &str) {
        let dir = self.dialog_dir();
        self.dialog_file_name = file_name.to_string();
        self.dialogs.ask(ctx, request, &dir, file_name);
    }

    /// The dialogs' frame: waits for the system dialog, draws the built-in one, and does what
    /// a chosen path is for.
    pub(super) fn dialogs_ui(&mut self, ctx: &egui::Context) {
        let dir = self.dialog_dir();
        let name = self.dialog_file_name.clone();
        let polled = self.dialogs.poll(&dir, &name);
        if polled.is_none() && self.dialogs.browser.is_some() {
            if let Some(why) = self.dialogs.system_unavailable.clone() {
                if self.dialog_note_shown.as_deref() != Some(why.as_str()) {
                    self.notice = Some(why.clone());
                    self.dialog_note_shown = Some(why);
                }
            }
        }
        let drawn = self.dialogs.dialogs_ui(ctx, &dir, &name);
        for outcome in [polled, drawn].into_iter().flatten() {
            match outcome {
                Outcome::Chosen(r, p) => self.dialog_done(&r, &p),
                Outcome::Cancelled(r) => self.notice = Some(format!("{}: cancelled", r.title())),
            }
        }
    }

    /// Does what the path chosen for `request` is for; a failure is the window's error.
    pub fn dialog_done(&mut self, request: &Request, path: &Path) {
        // An export never replaces a file the trial on screen was read with (the trial, its
        // plates and their XML, its session, the static beside it, a glTF's buffers).
        if !request.opens() {
            if let Err(e) = self.refuse_trial_inputs(path) {
                self.error = Some(format!("{}: {e}", request.title()));
                return;
            }
        }
        let result: Result<String, String> = match request {
            Request::OpenTrial => {
                self.open(path);
                return;
            }
            Request::ExportPlotCsv | Request::ExportPlotImage { .. } => self
                .plot_export(request)
                .and_then(|b| write(path, &b))
                .map(|()| format!("wrote the plot to {}", path.display())),
            Request::SaveLabelsAs => match &self.loaded {
                Some(l) => l.labels.save_copy(path).map(|()| {
                    self.labels_copied_to = Some((path.to_path_buf(), l.labels.labels().to_vec()));
                    format!(
                        "saved {} in {}",
                        super::count(l.labels.labels().len(), "label", None),
                        path.display()
                    )
                }),
                None => Err("no trial".into()),
            },
            Request::ImportLabels => {
                self.import_labels_from(path);
                return;
            }
            Request::ExportLabelsCsv => match &self.loaded {
                Some(l) => write(path, l.labels.csv().as_bytes())
                    .map(|()| format!("wrote the labels to {}", path.display())),
                None => Err("no trial".into()),
            },
            Request::ExportLabelsC3d => self.export_labels_c3d(path),
            Request::SaveMarkerSet => self.save_marker_set(path),
            Request::OpenMarkerSet => {
                self.use_marker_set_file(path);
                return;
            }
        };
        match result {
            Ok(n) => self.notice = Some(n),
            Err(e) => self.error = Some(format!("{}: {e}", request.title())),
        }
    }

    /// Refuses `to` when it is one of the files the trial on screen was read with (the list
    /// every command checks its outputs against, `model::pipeline::files_read_with`).
    fn refuse_trial_inputs(&self, to: &Path) -> Result<(), String> {
        let Some(from) = self.loaded.as_ref().and_then(|l| l.path.as_deref()) else {
            return Ok(());
        };
        let inputs = crate::model::pipeline::files_read_with(from, None);
        crate::io::write::refuse_inputs([to], &inputs).map_err(|e| e.to_string())
    }

    /// A copy of the trial's C3D file with the hand labels as its EVENT group.
    fn export_labels_c3d(&mut self, to: &Path) -> Result<String, String> {
        let l = self.loaded.as_ref().ok_or("no trial")?;
        let from = l
            .path
            .as_deref()
            .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("c3d")))
            .ok_or("the trial is not a C3D file: export the labels as CSV")?;
        if crate::io::write::same_file(from, to) {
            return Err("choose another file than the trial itself".into());
        }
        let bytes =
            std::fs::read(from).map_err(|e| format!("cannot read {}: {e}", from.display()))?;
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

    /// Adds the labels of a session file to the trial's.
    pub fn import_labels_from(&mut self, path: &Path) {
        let tolerance = self.same_label_s();
        let Some(l) = &mut self.loaded else { return };
        match labels::load_accepting_bom(path) {
            Ok(Some(s)) => {
                let added = l.labels.import(&s.labels, tolerance);
                self.notice = Some(format!(
                    "imported {added} of the {} of {}",
                    super::count(s.labels.len(), "label", None),
                    path.display()
                ));
                self.after_edit();
            }
            Ok(None) => self.error = Some(format!("{}: no such file", path.display())),
            Err(e) => self.error = Some(e.to_string()),
        }
    }
}

/// [`crate::io::write_atomic`] with its error as text.
fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    crate::io::write_atomic(path, bytes).map_err(|e| e.to_string())
}
