//! Files: opening a trial (by path, from the recent list, by drag and drop, or the embedded
//! sample), the file dialogs, and the recent-files list.

use std::path::{Path, PathBuf};

use eframe::egui;

use super::app::{App, Loaded, Settings};
use super::labels::LabelBook;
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
            Ok((trial, forces)) => {
                let name = crate::samples::SAMPLE_TRC_NAME;
                let path = self.data_dir.as_deref().map(|d| session::path_in(d, name));
                let labels = LabelBook::open(path, name);
                self.subject.mass_kg = crate::samples::SAMPLE_MASS_KG;
                self.show(Loaded {
                    name: format!("{name} (embedded sample)"),
                    path: None,
                    trial,
                    forces: Some(forces),
                    labels,
                    analysis: None,
                });
            }
            Err(e) => self.error = Some(format!("cannot read the embedded sample: {e}")),
        }
    }

    /// Opens a file; on failure the current trial stays and the error is shown.
    pub fn open(&mut self, path: &Path) {
        // A marker file with a `NAME_grf.mot` beside it gets its forces.
        match io::open_with_forces(path, None, &OpenOptions::default()) {
            Ok((trial, forces)) => {
                let file_name = path.file_name().map_or_else(
                    || path.display().to_string(),
                    |n| n.to_string_lossy().into(),
                );
                let labels = LabelBook::open(session::path_beside(path), &file_name);
                self.settings.remember(path);
                self.subject.mass_kg = trial.subject.mass_kg.unwrap_or(0.0);
                self.show(Loaded {
                    name: path.display().to_string(),
                    path: Some(path.to_path_buf()),
                    trial,
                    forces,
                    labels,
                    analysis: None,
                });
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

    /// File ▸ Open…: a trial chosen in the file dialog.
    pub(super) fn open_dialog(&mut self) {
        if let Some(p) = rfd::FileDialog::new()
            .add_filter("motion", &["c3d", "trc", "mot", "sto", "bvh"])
            .pick_file()
        {
            self.open(&p);
        }
    }

    /// Writes `bytes` to a file chosen in the save dialog (proposed name `file_name`).
    pub(super) fn save_dialog(&mut self, file_name: &str, bytes: &[u8]) {
        if let Some(path) = rfd::FileDialog::new().set_file_name(file_name).save_file() {
            match crate::io::write_atomic(&path, bytes) {
                Ok(()) => self.notice = Some(format!("wrote {}", path.display())),
                Err(e) => self.error = Some(format!("cannot write {}: {e:#}", path.display())),
            }
        }
    }
}
