//! File dialogs that always open: the desktop's own dialog (the XDG portal, through `rfd`) when
//! there is one, else a file browser drawn by the window itself, which needs no desktop service.
//!
//! How the choice is made: the system dialog runs on a thread of its own (the window keeps
//! drawing meanwhile). `rfd` answers "no file" both when the user cancels and when there is no
//! dialog at all (no D-Bus, no portal, no zenity); the two are told apart by what `rfd` logs
//! (an error-level record during the call means that no dialog could be shown), captured by a
//! small logger installed with the first dialog ([`install_log_capture`]). Where that logger
//! cannot be installed (another one was), an answer of "no file" in under 0.3 s counts as "no
//! dialog appeared". Either way the built-in browser opens at once, with a line saying why.
//! Setting [`Dialogs::builtin_only`] skips the system dialog.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

use eframe::egui;

/// What a chosen path is for.
#[derive(Clone, Debug, PartialEq)]
pub enum Request {
    /// A trial to open (C3D, TRC, MOT/STO, BVH).
    OpenTrial,
    /// Where to write the plot's data as CSV.
    ExportPlotCsv,
    /// Where to write the plot as an image (PNG or SVG by the extension).
    ExportPlotImage { png: bool },
    /// Where to write a copy of the hand labels' session file.
    SaveLabelsAs,
    /// A session file whose labels to add to the trial's.
    ImportLabels,
    /// Where to write the hand labels as CSV.
    ExportLabelsCsv,
    /// Where to write a copy of the trial's C3D with the hand labels as its EVENT group.
    ExportLabelsC3d,
    /// Where to write the marker-set panel's marker set (JSON, `model --markerset`).
    SaveMarkerSet,
    /// A marker-set JSON file to use for the trial.
    OpenMarkerSet,
    /// The static trial of the trial on screen (its landmarks carried by the clusters: CAST).
    OpenStatic,
}

impl Request {
    /// Whether the dialog picks an existing file (else it names a file to write).
    pub fn opens(&self) -> bool {
        matches!(
            self,
            Request::OpenTrial
                | Request::ImportLabels
                | Request::OpenMarkerSet
                | Request::OpenStatic
        )
    }

    /// The dialog's title.
    pub fn title(&self) -> &'static str {
        match self {
            Request::OpenTrial => "Open a trial",
            Request::ExportPlotCsv => "Export the plot's data (CSV)",
            Request::ExportPlotImage { png: true } => "Export the plot (PNG)",
            Request::ExportPlotImage { png: false } => "Export the plot (SVG)",
            Request::SaveLabelsAs => "Save the labels as",
            Request::ImportLabels => "Import labels from a session file",
            Request::ExportLabelsCsv => "Export the labels (CSV)",
            Request::ExportLabelsC3d => "Export the labels as C3D events",
            Request::SaveMarkerSet => "Save the marker set",
            Request::OpenMarkerSet => "Use a marker-set file",
            Request::OpenStatic => "Choose the static trial",
        }
    }

    /// The file types shown: (name, extensions).
    pub fn filter(&self) -> (&'static str, &'static [&'static str]) {
        match self {
            Request::OpenTrial => ("motion", &["c3d", "trc", "mot", "sto", "bvh"]),
            Request::ExportPlotCsv | Request::ExportLabelsCsv => ("CSV", &["csv"]),
            Request::ExportPlotImage { png: true } => ("PNG image", &["png"]),
            Request::ExportPlotImage { png: false } => ("SVG image", &["svg"]),
            Request::SaveLabelsAs | Request::ImportLabels => ("session", &["json"]),
            Request::ExportLabelsC3d => ("C3D", &["c3d"]),
            Request::SaveMarkerSet | Request::OpenMarkerSet => ("marker set", &["json"]),
            Request::OpenStatic => ("static trial", &["c3d", "trc"]),
        }
    }
}

/// What a dialog gave.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    Chosen(Request, PathBuf),
    Cancelled(Request),
}

/// rfd's error-level log records, numbered.
static RFD_ERRORS: Mutex<(u64, Vec<String>)> = Mutex::new((0, Vec::new()));
static CAPTURING: OnceLock<bool> = OnceLock::new();

struct RfdLog;

impl log::Log for RfdLog {
    fn enabled(&self, m: &log::Metadata<'_>) -> bool {
        m.target().starts_with("rfd") && m.level() <= log::Level::Error
    }
    fn log(&self, record: &log::Record<'_>) {
        if self.enabled(record.metadata()) {
            if let Ok(mut e) = RFD_ERRORS.lock() {
                e.0 += 1;
                e.1.push(record.args().to_string());
                // Keep the last few only.
                if e.1.len() > 16 {
                    e.1.remove(0);
                }
            }
        }
    }
    fn flush(&self) {}
}

/// Installs the logger that sees rfd's errors (once); `false` when another logger was there
/// first (then the timing tells a failed dialog from a cancel).
pub fn install_log_capture() -> bool {
    *CAPTURING.get_or_init(|| {
        let ok = log::set_logger(&RfdLog).is_ok();
        if ok {
            log::set_max_level(log::LevelFilter::Error);
        }
        ok
    })
}

fn rfd_error_count() -> u64 {
    RFD_ERRORS.lock().map_or(0, |e| e.0)
}

/// The errors rfd logged since `since` (count), joined.
fn rfd_errors_since(since: u64) -> Option<String> {
    let e = RFD_ERRORS.lock().ok()?;
    let new = e.0.saturating_sub(since) as usize;
    if new == 0 {
        return None;
    }
    let start = e.1.len().saturating_sub(new);
    Some(e.1[start..].join("; "))
}

/// A system dialog running on its thread.
struct Running {
    request: Request,
    started: Instant,
    errors_before: u64,
    answer: mpsc::Receiver<Option<PathBuf>>,
}

/// The window's file dialogs.
#[derive(Default)]
pub struct Dialogs {
    /// Never try the desktop's dialog (always the built-in browser).
    pub builtin_only: bool,
    /// Why the desktop's dialog is not used (set after it failed once: later dialogs go to
    /// the built-in browser at once).
    pub system_unavailable: Option<String>,
    running: Option<Running>,
    /// The built-in browser, when open.
    pub browser: Option<Browser>,
}

/// An answer of "no file" faster than this counts as "no dialog appeared" when rfd's log
/// cannot be seen.
const TOO_FAST_FOR_A_PERSON: Duration = Duration::from_millis(300);

impl Dialogs {
    /// Whether a dialog (system or built-in) is open.
    pub fn is_open(&self) -> bool {
        self.running.is_some() || self.browser.is_some()
    }

    /// The request of the dialog open now.
    pub fn open_request(&self) -> Option<&Request> {
        self.running
            .as_ref()
            .map(|r| &r.request)
            .or(self.browser.as_ref().map(|b| &b.request))
    }

    /// Opens a dialog for `request`, starting in `dir` with the proposed `file_name` (save).
    pub fn ask(&mut self, ctx: &egui::Context, request: Request, dir: &Path, file_name: &str) {
        if self.is_open() {
            return;
        }
        if self.builtin_only || self.system_unavailable.is_some() {
            let note = self.system_unavailable.clone();
            self.browser = Some(Browser::new(request, dir, file_name, note));
            return;
        }
        install_log_capture();
        let (tx, rx) = mpsc::channel();
        let (name, exts) = request.filter();
        let mut d = rfd::FileDialog::new()
            .set_title(request.title())
            .add_filter(name, exts)
            .set_directory(dir);
        if !request.opens() {
            d = d.set_file_name(file_name);
        }
        let opens = request.opens();
        let repaint = ctx.clone();
        let spawned = std::thread::Builder::new()
            .name("file dialog".into())
            .spawn(move || {
                let answer = if opens { d.pick_file() } else { d.save_file() };
                let _ = tx.send(answer);
                repaint.request_repaint();
            });
        match spawned {
            Ok(_) => {
                self.running = Some(Running {
                    request,
                    started: Instant::now(),
                    errors_before: rfd_error_count(),
                    answer: rx,
                });
            }
            Err(e) => {
                let why = format!("cannot start the system file dialog: {e}");
                self.system_unavailable = Some(why.clone());
                self.browser = Some(Browser::new(request, dir, file_name, Some(why)));
            }
        }
    }

    /// Gives up waiting for the system dialog and opens the built-in browser (the system
    /// dialog's answer, if it comes, is ignored).
    pub fn use_builtin_now(&mut self, dir: &Path, file_name: &str) {
        if let Some(r) = self.running.take() {
            self.browser = Some(Browser::new(
                r.request,
                dir,
                file_name,
                Some("the system file dialog did not answer".into()),
            ));
        }
    }

    /// The system dialog's answer, once it came: a path, a cancel, or (when no dialog could
    /// be shown) the built-in browser opened in its place, with the reason kept in
    /// [`Self::system_unavailable`].
    pub fn poll(&mut self, dir: &Path, file_name: &str) -> Option<Outcome> {
        let r = self.running.as_ref()?;
        let answer = match r.answer.try_recv() {
            Ok(a) => a,
            Err(mpsc::TryRecvError::Empty) => return None,
            Err(mpsc::TryRecvError::Disconnected) => None,
        };
        let r = self.running.take()?;
        if let Some(p) = answer {
            return Some(Outcome::Chosen(r.request, p));
        }
        let failed = match rfd_errors_since(r.errors_before) {
            Some(e) => Some(e),
            None if !CAPTURING.get().copied().unwrap_or(false)
                && r.started.elapsed() < TOO_FAST_FOR_A_PERSON =>
            {
                Some("no system file dialog appeared".into())
            }
            None => None,
        };
        match failed {
            Some(why) => {
                let why = format!(
                    "the system file dialog is not available ({why}); this is the window's own"
                );
                self.system_unavailable = Some(why.clone());
                self.browser = Some(Browser::new(r.request, dir, file_name, Some(why)));
                None
            }
            None => Some(Outcome::Cancelled(r.request)),
        }
    }

    /// Draws what is open: a line while the system dialog is up, or the built-in browser.
    pub fn dialogs_ui(
        &mut self,
        ctx: &egui::Context,
        dir: &Path,
        file_name: &str,
    ) -> Option<Outcome> {
        let mut out = None;
        if self.running.is_some() {
            let mut builtin = false;
            egui::Window::new("File dialog")
                .collapsible(false)
                .resizable(false)
                .anchor(egui::Align2::CENTER_TOP, [0.0, 40.0])
                .show(ctx, |ui| {
                    ui.label("Waiting for the system file dialog…");
                    builtin = ui.button("Use the window's own dialog instead").clicked();
                });
            if builtin {
                self.use_builtin_now(dir, file_name);
            }
        }
        if let Some(b) = &mut self.browser {
            match b.browser_ui(ctx) {
                BrowserAnswer::Open => {}
                BrowserAnswer::Cancel => {
                    out = self.browser.take().map(|b| Outcome::Cancelled(b.request));
                }
                BrowserAnswer::Chosen(p) => {
                    out = self.browser.take().map(|b| Outcome::Chosen(b.request, p));
                }
            }
        }
        out
    }
}

/// One entry of a folder.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    pub name: String,
    pub is_dir: bool,
}

/// The built-in file browser: a folder's entries (folders first), a filter by the request's
/// extensions, and for a save a file name.
pub struct Browser {
    pub request: Request,
    pub dir: PathBuf,
    /// The folder's path as typed.
    pub dir_text: String,
    /// The chosen file (open) or the name to write (save).
    pub file_name: String,
    /// Every file, not only the request's types.
    pub all_files: bool,
    pub entries: Result<Vec<Entry>, String>,
    /// Why the built-in browser is shown instead of the system's.
    pub note: Option<String>,
    /// A problem with the choice (no such file, a folder…).
    pub problem: Option<String>,
}

/// What the browser's frame gave.
#[derive(Clone, Debug, PartialEq)]
pub enum BrowserAnswer {
    Open,
    Cancel,
    Chosen(PathBuf),
}

impl Browser {
    pub fn new(request: Request, dir: &Path, file_name: &str, note: Option<String>) -> Browser {
        let dir = if dir.is_dir() {
            dir.to_path_buf()
        } else {
            std::env::current_dir().unwrap_or_else(|_| PathBuf::from("/"))
        };
        let mut b = Browser {
            file_name: if request.opens() {
                String::new()
            } else {
                file_name.to_string()
            },
            request,
            dir_text: dir.display().to_string(),
            dir,
            all_files: false,
            entries: Ok(Vec::new()),
            note,
            problem: None,
        };
        b.read_dir();
        b
    }

    /// Lists the folder: folders first, then files, each by name (hidden ones left out).
    pub fn read_dir(&mut self) {
        self.dir_text = self.dir.display().to_string();
        self.entries = std::fs::read_dir(&self.dir)
            .map_err(|e| format!("cannot read {}: {e}", self.dir.display()))
            .map(|rd| {
                let mut v: Vec<Entry> = rd
                    .filter_map(Result::ok)
                    .filter_map(|e| {
                        let name = e.file_name().to_string_lossy().into_owned();
                        if name.starts_with('.') {
                            return None;
                        }
                        let is_dir = e.path().is_dir();
                        Some(Entry { name, is_dir })
                    })
                    .collect();
                v.sort_by(|a, b| {
                    b.is_dir
                        .cmp(&a.is_dir)
                        .then_with(|| a.name.to_lowercase().cmp(&b.name.to_lowercase()))
                });
                v
            });
    }

    /// Whether a file is of the request's types (or every file is shown).
    pub fn shown(&self, e: &Entry) -> bool {
        if e.is_dir || self.all_files {
            return true;
        }
        let (_, exts) = self.request.filter();
        let lower = e.name.to_lowercase();
        exts.iter().any(|x| lower.ends_with(&format!(".{x}")))
    }

    /// Goes into a folder.
    pub fn enter(&mut self, dir: PathBuf) {
        self.dir = dir;
        self.problem = None;
        self.read_dir();
    }

    /// The path the current choice names, checked: an existing file to open, or a name in an
    /// existing folder to write.
    pub fn choice(&self) -> Result<PathBuf, String> {
        let name = self.file_name.trim();
        if name.is_empty() {
            return Err(if self.request.opens() {
                "choose a file".into()
            } else {
                "type a file name".into()
            });
        }
        let p = self.dir.join(name);
        if self.request.opens() {
            if p.is_file() {
                Ok(p)
            } else {
                Err(format!("{} is not a file", p.display()))
            }
        } else if p.is_dir() {
            Err(format!("{} is a folder", p.display()))
        } else if p.parent().is_some_and(Path::is_dir) {
            Ok(p)
        } else {
            Err(format!("no folder {}", p.parent().unwrap_or(&p).display()))
        }
    }

    /// The browser as a window over the app.
    pub fn browser_ui(&mut self, ctx: &egui::Context) -> BrowserAnswer {
        let mut answer = BrowserAnswer::Open;
        let mut open = true;
        egui::Window::new(self.request.title())
            .id(egui::Id::unique("builtin_file_dialog"))
            .open(&mut open)
            .collapsible(false)
            .default_size([620.0, 440.0])
            .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
            .show(ctx, |ui| answer = self.contents_ui(ui));
        if !open || ctx.input(|i| i.key_pressed(egui::Key::Escape)) {
            return BrowserAnswer::Cancel;
        }
        answer
    }

    fn contents_ui(&mut self, ui: &mut egui::Ui) -> BrowserAnswer {
        let mut answer = BrowserAnswer::Open;
        if let Some(n) = &self.note {
            ui.label(egui::RichText::new(n).small().weak());
        }
        let mut go: Option<PathBuf> = None;
        ui.horizontal(|ui| {
            if ui.button("Up").on_hover_text("the parent folder").clicked() {
                go = self.dir.parent().map(Path::to_path_buf);
            }
            if let Some(home) = std::env::var_os("HOME").map(PathBuf::from) {
                if ui.button("Home").clicked() {
                    go = Some(home);
                }
            }
            let label = ui.label("folder");
            let r = ui
                .add(egui::TextEdit::singleline(&mut self.dir_text).desired_width(f32::INFINITY))
                .labelled_by(label.id);
            if r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                go = Some(PathBuf::from(self.dir_text.trim()));
            }
        });
        let mut chosen_now = false;
        let list_height = (ui.available_height() - 70.0).max(120.0);
        egui::ScrollArea::vertical()
            .id_salt("builtin_file_dialog_list")
            .max_height(list_height)
            .auto_shrink([false, false])
            .show(ui, |ui| match &self.entries {
                Err(e) => {
                    ui.colored_label(egui::Color32::LIGHT_RED, e);
                }
                Ok(entries) => {
                    let shown: Vec<Entry> =
                        entries.iter().filter(|e| self.shown(e)).cloned().collect();
                    if shown.is_empty() {
                        ui.label(egui::RichText::new("(no files of this type here)").weak());
                    }
                    for e in shown {
                        let text = if e.is_dir {
                            format!("{}/", e.name)
                        } else {
                            e.name.clone()
                        };
                        let selected = !e.is_dir && self.file_name == e.name;
                        let r = ui.selectable_label(selected, text);
                        if r.clicked() {
                            if e.is_dir {
                                go = Some(self.dir.join(&e.name));
                            } else {
                                self.file_name = e.name.clone();
                                self.problem = None;
                            }
                        }
                        if r.double_clicked() && !e.is_dir {
                            chosen_now = true;
                        }
                    }
                }
            });
        if let Some(d) = go {
            self.enter(d);
        }
        ui.horizontal(|ui| {
            let label = ui.label("file name");
            let r = ui
                .add(egui::TextEdit::singleline(&mut self.file_name).desired_width(280.0))
                .labelled_by(label.id);
            if r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                chosen_now = true;
            }
            ui.checkbox(&mut self.all_files, "all files");
        });
        if !self.request.opens() && self.dir.join(self.file_name.trim()).is_file() {
            ui.label(
                egui::RichText::new("a file of that name is there: it will be replaced")
                    .small()
                    .color(egui::Color32::from_rgb(255, 170, 90)),
            );
        }
        if let Some(p) = &self.problem {
            ui.colored_label(egui::Color32::LIGHT_RED, p);
        }
        ui.horizontal(|ui| {
            let verb = if self.request.opens() { "Open" } else { "Save" };
            if ui.button(verb).clicked() {
                chosen_now = true;
            }
            if ui.button("Cancel").clicked() {
                answer = BrowserAnswer::Cancel;
            }
        });
        if chosen_now {
            match self.choice() {
                Ok(p) => answer = BrowserAnswer::Chosen(p),
                Err(e) => self.problem = Some(e),
            }
        }
        answer
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The browser lists folders first, filters by the request's types, and checks the
    /// choice: an existing file to open, a name in an existing folder to save.
    #[test]
    fn the_browser_lists_filters_and_checks_the_choice() {
        let dir = std::env::temp_dir().join(format!("locoproof-browser-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        std::fs::write(dir.join("b.c3d"), b"x").unwrap();
        std::fs::write(dir.join("a.TRC"), b"x").unwrap();
        std::fs::write(dir.join("notes.txt"), b"x").unwrap();
        let mut b = Browser::new(Request::OpenTrial, &dir, "", None);
        let entries = b.entries.clone().unwrap();
        assert_eq!(entries[0].name, "sub");
        let shown: Vec<&str> = entries
            .iter()
            .filter(|e| b.shown(e))
            .map(|e| e.name.as_str())
            .collect();
        assert_eq!(shown, ["sub", "a.TRC", "b.c3d"]);
        assert!(b.choice().is_err());
        b.file_name = "b.c3d".into();
        assert_eq!(b.choice().unwrap(), dir.join("b.c3d"));
        b.file_name = "missing.c3d".into();
        assert!(b.choice().is_err());
        let mut s = Browser::new(Request::ExportPlotCsv, &dir, "plot.csv", None);
        assert_eq!(s.choice().unwrap(), dir.join("plot.csv"));
        s.file_name = "sub".into();
        assert!(s.choice().is_err(), "a folder is not a file to write");
        s.enter(dir.join("sub"));
        assert_eq!(s.entries.as_ref().unwrap().len(), 0);
        s.enter(dir.join("no-such-folder"));
        assert!(s.entries.is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
