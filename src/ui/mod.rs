//! The desktop application (feature `gui`): eframe with the wgpu renderer.
//!
//! The window always calls the real core: it opens trials with [`crate::io`], and shows what the
//! readers produced. Errors are shown in the window; nothing here panics on user data.
//!
//! Hand labelling: the keys in [`KEY_HELP`] put a heel strike or a toe off of one foot at the
//! current frame; the labels are drawn on the label track under the time slider (one row per
//! foot, drag a mark to move it) and as lines on the GRF plot. Every change is saved at once in
//! the trial's session file ([`crate::session`]); the session is read again with the trial.
//!
//! Persisted through eframe's storage: the recent files and the view settings ([`Settings`]).

pub mod adaptation;
pub mod detectors;
pub mod labels;
pub mod scene;
pub mod timeline;
pub mod viewport;

use std::path::{Path, PathBuf};

use eframe::egui;
use egui::{Key, Modifiers};
use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints, VLine};
use serde::{Deserialize, Serialize};

use crate::io::{self, OpenOptions};
use crate::session::{self, Foot, GaitEvent, Label};
use crate::trial::Trial;
use labels::LabelBook;

/// eframe's application id: names the storage directory (`~/.local/share/locoproof/`).
pub const APP_ID: &str = "locoproof";
/// How many files File ▸ Open Recent remembers.
pub const MAX_RECENT: usize = 10;
/// The labelling keys, as the window shows them.
pub const KEY_HELP: &str = "Q left heel strike · W left toe off · O right heel strike · P right toe off · \
Del remove nearest · Ctrl+Z undo · Ctrl+Shift+Z / Ctrl+Y redo · Left/Right arrow step a frame (Shift: 10) · Space play/pause · Ctrl+Q quit · \
drag a mark to move it (solid mark: heel strike, dashed: toe off)";

/// The labelling keys: key → (event, foot).
pub const LABEL_KEYS: [(Key, GaitEvent, Foot); 4] = [
    (Key::Q, GaitEvent::HeelStrike, Foot::Left),
    (Key::W, GaitEvent::ToeOff, Foot::Left),
    (Key::O, GaitEvent::HeelStrike, Foot::Right),
    (Key::P, GaitEvent::ToeOff, Foot::Right),
];

/// What the window remembers between runs (eframe storage).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// Most recent first.
    pub recent: Vec<PathBuf>,
    /// The camera follows the subject's marker centroid.
    pub follow: bool,
    /// Playback speed (1 = real time).
    pub speed: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            recent: Vec::new(),
            follow: true,
            speed: 1.0,
        }
    }
}

impl Settings {
    pub fn remember(&mut self, path: &Path) {
        let path = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        self.recent.retain(|p| *p != path);
        self.recent.insert(0, path);
        self.recent.truncate(MAX_RECENT);
    }
}

/// What is on screen: the trial and, for a marker file with a separate GRF file, its forces.
pub struct Loaded {
    pub name: String,
    /// The trial's file; `None` for the embedded sample.
    pub path: Option<PathBuf>,
    pub trial: Trial,
    pub forces: Option<Trial>,
    /// The hand labels of this trial and their session file.
    pub labels: LabelBook,
    /// The dynamics of the trial (model, events, GRF, moments, verdict), or why it failed.
    pub analysis: Option<Result<crate::dynamics::analysis::Analysis, String>>,
}

/// What the subject panel sets for the analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct SubjectPanel {
    /// 0: unknown (from the file, the plates, or estimated).
    pub mass_kg: f64,
    pub female: bool,
    pub cutoff_hz: f64,
    /// Vaughan et al. 1999 legs (circumferences estimated; feet de Leva without the malleolus
    /// measurements, which only the command line takes).
    pub vaughan_legs: bool,
}

impl Default for SubjectPanel {
    fn default() -> Self {
        SubjectPanel {
            mass_kg: 0.0,
            female: false,
            cutoff_hz: 6.0,
            vaughan_legs: false,
        }
    }
}

/// What the side panel shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    /// The subject, the verdict, the hand labels and the file summary.
    Trial,
    /// The detector comparison ([`detectors`]).
    Detectors,
    /// The adaptation sliders ([`adaptation`]).
    Adaptation,
}

impl Tool {
    pub fn parse(s: &str) -> Option<Tool> {
        match s {
            "trial" => Some(Tool::Trial),
            "detectors" => Some(Tool::Detectors),
            "adaptation" => Some(Tool::Adaptation),
            _ => None,
        }
    }
}

/// How the window starts (`locoproof [--panel P] [--frame-stats N] [--msaa 1|4]`).
#[derive(Clone, Debug)]
pub struct WindowOptions {
    pub panel: Tool,
    /// After this many frames, print the frame-time statistics and close the window.
    pub frame_stats: Option<usize>,
    /// Multisampling of the 3D view: 1 or 4; `None`: 4, or 1 on a software renderer.
    pub msaa: Option<u32>,
    /// Adaptation values set at start (the adaptation panel's sliders).
    pub adapt: Vec<(crate::adapt::Param, f64)>,
}

impl Default for WindowOptions {
    fn default() -> Self {
        WindowOptions {
            panel: Tool::Trial,
            frame_stats: None,
            msaa: None,
            adapt: Vec::new(),
        }
    }
}

/// Frame-time measurement of the running window (`--frame-stats N`): the window repaints
/// continuously while playing the trial; after `target` frames it prints the statistics.
pub struct FrameStats {
    pub target: usize,
    last: Option<std::time::Instant>,
    /// Wall time between consecutive frames, ms.
    pub intervals_ms: Vec<f64>,
    /// egui's CPU time of each frame's update (layout, our code, tessellation), ms.
    pub cpu_ms: Vec<f64>,
    /// The 3D view's prepare + record + submit, ms.
    pub viewport_ms: Vec<f64>,
    /// The scene building (instances, arrows), ms.
    pub scene_ms: Vec<f64>,
    /// The 3D pass on the device (a wait after its submit), ms.
    pub gpu_ms: Vec<f64>,
    /// Wait for the 3D pass after its submit, to time it (`LOCOPROOF_WAIT_GPU=1`); this
    /// serialises the frame, so the intervals are measured without it by default.
    pub wait_for_gpu: bool,
    /// The process's CPU time (all threads: ours, egui's, the software rasteriser's) at the
    /// first measured frame, s.
    cpu_start_s: Option<f64>,
    /// The process's CPU time per frame over the measurement, ms (Linux only).
    pub process_cpu_ms_per_frame: Option<f64>,
}

/// The CPU time (user + system, all threads) of this process so far, s: `/proc/self/stat`
/// fields 14–15 in USER_HZ (100 per second on Linux). `None` elsewhere.
pub fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) is in parentheses and may hold spaces.
    let rest = stat.get(stat.rfind(')')? + 1..)?;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |k: usize| fields.get(k)?.parse::<f64>().ok();
    // rest starts at field 3 (state): utime is field 14, stime 15.
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

impl FrameStats {
    pub fn new(target: usize) -> FrameStats {
        FrameStats {
            target: target.max(2),
            last: None,
            intervals_ms: Vec::new(),
            cpu_ms: Vec::new(),
            viewport_ms: Vec::new(),
            scene_ms: Vec::new(),
            gpu_ms: Vec::new(),
            wait_for_gpu: std::env::var_os("LOCOPROOF_WAIT_GPU").is_some_and(|v| v == "1"),
            cpu_start_s: None,
            process_cpu_ms_per_frame: None,
        }
    }

    /// The summary line.
    pub fn report(&self) -> String {
        let stat = |v: &[f64]| {
            let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
            if s.is_empty() {
                return "–".to_string();
            }
            s.sort_by(f64::total_cmp);
            let mean = s.iter().sum::<f64>() / s.len() as f64;
            let p95 = s[((s.len() as f64 * 0.95) as usize).min(s.len() - 1)];
            format!(
                "mean {mean:.2} ms, median {:.2} ms, p95 {p95:.2} ms",
                s[s.len() / 2]
            )
        };
        format!(
            "frame stats over {} frames: interval {}; process CPU (all threads) {} per frame; egui CPU {}; scene build {}; 3D prepare+submit {}; 3D pass on the device {}",
            self.intervals_ms.len(),
            stat(&self.intervals_ms),
            self.process_cpu_ms_per_frame
                .map_or("–".to_string(), |v| format!("{v:.1} ms")),
            stat(&self.cpu_ms),
            stat(&self.scene_ms),
            stat(&self.viewport_ms),
            stat(&self.gpu_ms)
        )
    }
}

/// Which curves the plot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlotChoice {
    Grf,
    Knee,
}

pub struct App {
    pub loaded: Option<Loaded>,
    pub viewport: Option<viewport::Viewport3d>,
    pub scene: crate::render::Scene,
    pub settings: Settings,
    /// The last error (a file that did not open, a session that cannot be read or written).
    pub error: Option<String>,
    /// The last thing done (label added, undone, file opened…).
    pub notice: Option<String>,
    pub time_s: f64,
    pub playing: bool,
    /// Where the embedded sample's session is kept (eframe's storage directory by default);
    /// `None`: the sample's labels are not saved. Trials from files keep their session beside
    /// the file.
    pub data_dir: Option<PathBuf>,
    pub subject: SubjectPanel,
    pub plot: PlotChoice,
    /// What the side panel shows.
    pub tool: Tool,
    pub detectors: detectors::DetectorPanel,
    pub adaptation: adaptation::AdaptPanel,
    /// Changes at every analysis (the panels recompute what depends on it).
    pub analysis_generation: u64,
    pub frame_stats: Option<FrameStats>,
    /// Multisampling of the 3D view (1 or 4); `None`: 4, or 1 on a software renderer (a CPU
    /// adapter such as llvmpipe, where 4× costs about twice the 3D pass).
    pub msaa: Option<u32>,
    /// The depth format of egui's own pass when the window gave it one: a single-sampled 3D
    /// view is then drawn straight into that pass. `None` (egui_kittest's pass has no depth):
    /// the view draws into a texture of its own.
    pub host_depth: Option<eframe::wgpu::TextureFormat>,
}

/// Depth bits eframe gives egui's pass, so that the 3D view can draw into it.
const HOST_DEPTH_BITS: u8 = 24;

/// One curve of the plot.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub colour: egui::Color32,
    pub points: Vec<[f64; 2]>,
    pub kind: SeriesKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeriesKind {
    Measured,
    Estimated,
    /// The adapted motion's estimate, frame by frame with the original.
    Adapted,
}

impl App {
    /// The window on `file`, or on the embedded sample; the sample's session goes to the
    /// default data directory.
    pub fn new(file: Option<PathBuf>) -> App {
        App::with_data_dir(file, eframe::storage_dir(APP_ID))
    }

    /// [`App::new`] with the embedded sample's session kept in `data_dir` (tests use a
    /// temporary directory).
    pub fn with_data_dir(file: Option<PathBuf>, data_dir: Option<PathBuf>) -> App {
        App::with_settings(file, data_dir, Settings::default())
    }

    /// The app with remembered settings, as the window starts it.
    pub fn from_storage(
        storage: Option<&dyn eframe::Storage>,
        file: Option<PathBuf>,
        data_dir: Option<PathBuf>,
    ) -> App {
        let settings = storage
            .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
            .unwrap_or_default();
        App::with_settings(file, data_dir, settings)
    }

    fn with_settings(file: Option<PathBuf>, data_dir: Option<PathBuf>, settings: Settings) -> App {
        let mut app = App {
            loaded: None,
            viewport: None,
            scene: crate::render::Scene::default(),
            settings,
            error: None,
            notice: None,
            time_s: 0.0,
            playing: false,
            data_dir,
            subject: SubjectPanel::default(),
            plot: PlotChoice::Grf,
            tool: Tool::Trial,
            detectors: detectors::DetectorPanel::default(),
            adaptation: adaptation::AdaptPanel::default(),
            analysis_generation: 0,
            frame_stats: None,
            msaa: None,
            host_depth: None,
        };
        match file {
            Some(p) => app.open(&p),
            None => app.open_sample(),
        }
        app
    }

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

    /// The analysis options the subject panel sets.
    pub fn analysis_options(&self) -> crate::dynamics::analysis::AnalysisOptions {
        let mut opts = crate::dynamics::analysis::AnalysisOptions::default();
        opts.model.subject.mass_kg = (self.subject.mass_kg > 0.0).then_some(self.subject.mass_kg);
        opts.model.subject.sex = Some(if self.subject.female {
            crate::trial::Sex::Female
        } else {
            crate::trial::Sex::Male
        });
        opts.model.cutoff_hz = Some(self.subject.cutoff_hz);
        opts.model.subject.tables = if self.subject.vaughan_legs {
            crate::model::body::Tables::Vaughan
        } else {
            crate::model::body::Tables::DeLeva
        };
        opts
    }

    /// Runs (again) the whole analysis of the trial on screen with the subject panel's values.
    pub fn analyse(&mut self) {
        let opts = self.analysis_options();
        let Some(l) = self.loaded.as_mut() else {
            return;
        };
        self.analysis_generation += 1;
        l.analysis = Some(
            crate::dynamics::analysis::analyze(&l.trial, l.forces.as_ref(), &opts)
                .map_err(|e| e.to_string()),
        );
    }

    fn show(&mut self, loaded: Loaded) {
        self.time_s = loaded.trial.first_frame_time_s;
        self.playing = false;
        self.error = loaded.labels.unreadable.clone();
        // Labels of the previous trial that only lived in memory are written aside.
        if let Some(rescued) = self.loaded.as_ref().and_then(|old| old.labels.rescue()) {
            let msg = match rescued {
                Ok(p) => format!(
                    "the unsaved labels of the previous trial are in {}",
                    p.display()
                ),
                Err(e) => format!("the unsaved labels of the previous trial are lost: {e}"),
            };
            self.error = Some(match self.error.take() {
                Some(e) => format!("{e}. Also: {msg}"),
                None => msg,
            });
        }
        let n = loaded.labels.labels().len();
        self.notice = Some(if loaded.labels.unreadable.is_some() {
            format!("opened {}; its session file is unreadable", loaded.name)
        } else if n > 0 {
            format!("opened {} with {n} labels from its session", loaded.name)
        } else {
            format!("opened {}", loaded.name)
        });
        // Score the detectors against the hand labels (or the file's events) when there are
        // any, else against the plates.
        let has_visual =
            crate::events::visual_reference(loaded.labels.labels(), &loaded.trial.events).is_some();
        let has_plates = !loaded.trial.ground_reactions.is_empty()
            || loaded
                .forces
                .as_ref()
                .is_some_and(|f| !f.ground_reactions.is_empty());
        self.detectors.reference = if !has_visual && has_plates {
            detectors::Reference::ForcePlates
        } else {
            detectors::Reference::Visual
        };
        self.detectors.invalidate();
        self.loaded = Some(loaded);
        self.analyse();
    }

    fn duration(&self) -> (f64, f64) {
        match &self.loaded {
            Some(l) => {
                let t0 = l.trial.first_frame_time_s;
                (
                    t0,
                    t0 + l.trial.frames().saturating_sub(1) as f64
                        / l.trial.point_rate_hz.max(1e-9),
                )
            }
            None => (0.0, 0.0),
        }
    }

    pub fn frame(&self) -> usize {
        match &self.loaded {
            Some(l) => (l.trial.frame_at(self.time_s).max(0) as usize)
                .min(l.trial.frames().saturating_sub(1)),
            None => 0,
        }
    }

    /// The time of the current frame on the file's clock (where a key puts a label).
    pub fn frame_time_s(&self) -> f64 {
        match &self.loaded {
            Some(l) if l.trial.point_rate_hz > 0.0 => l.trial.frame_time_s(self.frame()),
            _ => self.time_s,
        }
    }

    /// Half a frame: labels closer than this are the same label.
    fn same_label_s(&self) -> f64 {
        match &self.loaded {
            Some(l) if l.trial.point_rate_hz > 0.0 => 0.5 / l.trial.point_rate_hz,
            _ => 1e-3,
        }
    }

    /// Moves the current time by `delta` frames (and pauses).
    pub fn step_frames(&mut self, delta: i64) {
        let Some(l) = &self.loaded else { return };
        let last = l.trial.frames().saturating_sub(1) as i64;
        let frame = (self.frame() as i64 + delta).clamp(0, last.max(0));
        if l.trial.point_rate_hz > 0.0 {
            self.time_s = l.trial.frame_time_s(frame as usize);
        }
        self.playing = false;
    }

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
            "imported {added} of the file's {} events as labels",
            l.trial.events.len()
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

    /// Shows a failed save as the window's error.
    fn after_edit(&mut self) {
        if let Some(e) = self
            .loaded
            .as_ref()
            .and_then(|l| l.labels.save_error.clone())
        {
            self.error = Some(format!("labels not saved: {e}"));
        }
    }

    /// The window's keyboard: labelling, undo/redo, frame steps, play/pause, in the order the
    /// keys were pressed (a slow frame can carry several). The keys are taken out of the
    /// frame's input before any widget sees them (so a focused slider does not also move).
    fn keys(&mut self, ctx: &egui::Context) {
        if ctx.text_edit_focused() {
            return;
        }
        let actions = ctx.input_mut(|i| {
            let mut actions = Vec::new();
            i.events.retain(|e| match e {
                egui::Event::Key {
                    key,
                    pressed: true,
                    modifiers,
                    ..
                } => match KeyAction::of(*key, *modifiers) {
                    Some(a) => {
                        actions.push(a);
                        false
                    }
                    None => true,
                },
                _ => true,
            });
            actions
        });
        for a in actions {
            match a {
                KeyAction::Label(event, side) => self.add_label(event, side),
                KeyAction::RemoveNearest => self.remove_nearest_label(),
                KeyAction::Undo => self.undo(),
                KeyAction::Redo => self.redo(),
                KeyAction::Step(frames) => self.step_frames(frames),
                KeyAction::PlayPause => self.playing = !self.playing,
                KeyAction::Quit => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
            }
        }
    }

    /// Files dropped on the window: the first one is opened.
    fn dropped_files(&mut self, ctx: &egui::Context) {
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

    fn menu_ui(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open…").clicked() {
                    ui.close();
                    if let Some(p) = rfd::FileDialog::new()
                        .add_filter("motion", &["c3d", "trc", "mot", "sto", "bvh"])
                        .pick_file()
                    {
                        self.open(&p);
                    }
                }
                let recent = self.settings.recent.clone();
                ui.add_enabled_ui(!recent.is_empty(), |ui| {
                    ui.menu_button("Open Recent", |ui| {
                        for p in &recent {
                            let text = p.display().to_string();
                            if ui
                                .add_enabled(p.exists(), egui::Button::new(&text))
                                .on_disabled_hover_text("the file is no longer there")
                                .clicked()
                            {
                                ui.close();
                                self.open(p);
                            }
                        }
                        ui.separator();
                        if ui.button("Clear the list").clicked() {
                            ui.close();
                            self.settings.recent.clear();
                        }
                    });
                });
                if ui.button("Open the embedded sample").clicked() {
                    ui.close();
                    self.open_sample();
                }
                ui.separator();
                if ui
                    .add(egui::Button::new("Quit").shortcut_text("Ctrl+Q"))
                    .clicked()
                {
                    ui.close();
                    ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
                }
            });
            ui.menu_button("Labels", |ui| {
                let (can_undo, can_redo, events) = match &self.loaded {
                    Some(l) => (
                        l.labels.can_undo(),
                        l.labels.can_redo(),
                        l.trial.events.len(),
                    ),
                    None => (false, false, 0),
                };
                if ui
                    .add_enabled(can_undo, egui::Button::new("Undo").shortcut_text("Ctrl+Z"))
                    .clicked()
                {
                    ui.close();
                    self.undo();
                }
                if ui
                    .add_enabled(
                        can_redo,
                        egui::Button::new("Redo").shortcut_text("Ctrl+Shift+Z"),
                    )
                    .clicked()
                {
                    ui.close();
                    self.redo();
                }
                ui.separator();
                if ui
                    .add_enabled(
                        events > 0,
                        egui::Button::new(format!("Import the file's events ({events})")),
                    )
                    .clicked()
                {
                    ui.close();
                    self.import_file_events();
                }
            });
        });
    }

    fn timeline_ui(&mut self, ui: &mut egui::Ui) {
        let (t0, t1) = self.duration();
        ui.horizontal(|ui| {
            let label = if self.playing { "Pause" } else { "Play" };
            if ui
                .add_sized([56.0, 20.0], egui::Button::new(label))
                .on_hover_text("Space")
                .clicked()
            {
                self.playing = !self.playing;
            }
            ui.add(egui::Slider::new(&mut self.settings.speed, 0.1..=2.0).text("speed"));
            ui.separator();
            ui.label("time");
            ui.add(
                egui::DragValue::new(&mut self.time_s)
                    .range(t0..=t1.max(t0))
                    .speed(0.01)
                    .max_decimals(3)
                    .suffix(" s"),
            );
            ui.label(format!(
                "frame {} of {}",
                self.frame(),
                self.loaded.as_ref().map_or(0, |l| l.trial.frames())
            ));
            ui.separator();
            ui.label(egui::RichText::new("click or drag on the track to move in time").weak());
        });
        let now = self.time_s;
        if let Some(l) = &mut self.loaded {
            let trial = &l.trial;
            let snap = |t: f64| {
                if trial.point_rate_hz > 0.0 && trial.frames() > 0 {
                    let f = trial.frame_at(t).clamp(0, trial.frames() as i64 - 1);
                    trial.frame_time_s(f as usize)
                } else {
                    t
                }
            };
            let before = l.labels.save_error.clone();
            let out = timeline::label_track_ui(ui, &mut l.labels, (t0, t1), now, &snap);
            if let Some(t) = out.seek_s {
                self.time_s = t;
                self.playing = false;
            }
            if let Some(m) = out.moved {
                self.notice = Some(format!(
                    "moved the {} {} to {:.3} s",
                    m.side.name(),
                    m.event.name(),
                    m.time_s
                ));
            }
            if l.labels.save_error != before {
                self.after_edit();
            }
        }
        if self.tool == Tool::Detectors {
            let rows: Vec<timeline::DetectorRow<'_>> = self
                .detectors
                .results
                .iter()
                .filter(|r| self.detectors.is_shown(r.method))
                .map(|r| timeline::DetectorRow {
                    method: r.method,
                    events: &r.events,
                })
                .collect();
            let reference = self.detectors.reference_events();
            if let Some(t) = timeline::detector_track_ui(ui, &rows, reference, (t0, t1), now) {
                self.time_s = t;
                self.playing = false;
            }
        }
        ui.horizontal_wrapped(|ui| {
            ui.label(
                egui::RichText::new(format!("Labels at the current frame: {KEY_HELP}"))
                    .small()
                    .weak(),
            );
        });
        if let Some(n) = &self.notice {
            ui.label(egui::RichText::new(n).small());
        }
    }

    fn labels_ui(&mut self, ui: &mut egui::Ui) {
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
            egui::ScrollArea::vertical()
                .id_salt("labels_list")
                .max_height(150.0)
                .show(ui, |ui| {
                    for label in l.labels.session.sorted_labels() {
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
        if import {
            self.import_file_events();
        }
        if let Some(t) = seek {
            self.time_s = t;
            self.playing = false;
        }
    }

    fn summary_ui(&mut self, ui: &mut egui::Ui) {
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

    fn viewport_ui(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) {
        let Some(rs) = frame.wgpu_render_state() else {
            ui.label("3D view unavailable: no wgpu render state");
            return;
        };
        let current = self.frame();
        let Some(l) = &self.loaded else {
            ui.label(
                "Open a trial: File > Open…, File > Open Recent, or drop a file on the window.",
            );
            return;
        };
        let up = scene::up_axis(l.trial.vertical_axis);
        let host_depth = self.host_depth;
        let vp = self.viewport.get_or_insert_with(|| {
            let mut cam = crate::render::OrbitCamera::new(up);
            cam.distance = 3.5;
            let software = rs.adapter.get_info().device_type == eframe::wgpu::DeviceType::Cpu;
            let samples = self.msaa.unwrap_or(if software {
                1
            } else {
                crate::render::DEFAULT_SAMPLE_COUNT
            });
            match host_depth {
                Some(depth) if samples == 1 => viewport::Viewport3d::in_host_pass(rs, cam, depth),
                _ => viewport::Viewport3d::with_sample_count(rs, cam, samples),
            }
        });
        if vp.camera.up != up {
            vp.camera = crate::render::OrbitCamera::new(up);
        }
        let started = std::time::Instant::now();
        scene::build(&mut self.scene, &l.trial, l.forces.as_ref(), self.time_s);
        if let Some(Ok(a)) = &l.analysis {
            scene::add_model(&mut self.scene, a, current);
        }
        // Nothing changed: the ghost would coincide with the original.
        let ghost = self
            .adaptation
            .adapted()
            .filter(|_| self.tool == Tool::Adaptation && self.adaptation.ghost)
            .filter(|a| !a.applied.is_empty());
        if let Some(a) = ghost {
            scene::add_ghost(&mut self.scene, &a.analysis, current);
        }
        let scene_ms = started.elapsed().as_secs_f64() * 1e3;
        // Following with a ghost: aim at the box around both motions and stand back by as much
        // as it is larger than the original's (the user's own zoom is kept apart).
        let mut zoom_out = 1.0f32;
        if self.settings.follow {
            if let Some(mut c) = scene::centroid(&l.trial, current) {
                let original = l.analysis.as_ref().and_then(|a| a.as_ref().ok());
                if let (Some(g), Some(o)) = (ghost, original) {
                    if let (Some((olo, ohi)), Some((glo, ghi))) = (
                        scene::centres_bounds(&o.model.centres, current),
                        scene::centres_bounds(&g.analysis.model.centres, current),
                    ) {
                        let (lo, hi) = (olo.min(glo), ohi.max(ghi));
                        c += (lo + hi) / 2.0 - (olo + ohi) / 2.0;
                        let ratio = (hi - lo).length() / (ohi - olo).length().max(1e-6);
                        zoom_out = (ratio as f32).clamp(1.0, 4.0);
                    }
                }
                vp.camera.target = glam::Vec3::new(c.x as f32, c.y as f32, c.z as f32);
            }
        }
        vp.wait_for_gpu = self.frame_stats.as_ref().is_some_and(|s| s.wait_for_gpu);
        vp.zoom_out = zoom_out;
        vp.viewport_ui(ui, rs, &self.scene);
        if let Some(st) = &mut self.frame_stats {
            st.scene_ms.push(scene_ms);
            st.viewport_ms.push(vp.last_frame_cpu_secs * 1e3);
            if vp.wait_for_gpu {
                st.gpu_ms.push(vp.last_gpu_wait_secs * 1e3);
            }
        }
    }

    /// Brings the open panel's results up to date (the detections, the adapted analysis);
    /// `true` when something was recomputed.
    pub fn refresh_tools(&mut self) -> bool {
        let opts = self.analysis_options();
        let generation = self.analysis_generation;
        let Some(l) = &self.loaded else { return false };
        let analysis = l.analysis.as_ref().and_then(|a| a.as_ref().ok());
        match self.tool {
            Tool::Detectors => self.detectors.refresh(
                &l.trial,
                l.forces.as_ref(),
                analysis,
                generation,
                l.labels.labels(),
            ),
            Tool::Adaptation => self
                .adaptation
                .refresh(&l.trial, analysis, &opts, generation),
            Tool::Trial => false,
        }
    }

    fn detectors_ui(&mut self, ui: &mut egui::Ui) {
        let has_plates = self.loaded.as_ref().is_some_and(|l| {
            !l.trial.ground_reactions.is_empty()
                || l.forces
                    .as_ref()
                    .is_some_and(|f| !f.ground_reactions.is_empty())
        });
        if let Some(t) = self.detectors.ui(ui, has_plates) {
            self.time_s = t;
            self.playing = false;
        }
    }

    fn adaptation_ui(&mut self, ui: &mut egui::Ui) {
        let original = self
            .loaded
            .as_ref()
            .and_then(|l| l.analysis.as_ref())
            .and_then(|a| a.as_ref().ok());
        self.adaptation.ui(ui, original);
    }

    /// The subject panel (mass, sex, filter cut-off) and the validation verdict.
    fn analysis_ui(&mut self, ui: &mut egui::Ui) {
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

    /// The plotted curves: measured (plates), estimated, and the adapted motion's estimate when
    /// the adaptation panel is open.
    pub fn plot_series(&self) -> Vec<Series> {
        let mut out = Vec::new();
        let Some(l) = &self.loaded else { return out };
        let mut push = |name: String, colour, points, kind| {
            out.push(Series {
                name,
                colour,
                points,
                kind,
            })
        };
        let colour = timeline::foot_colour;
        let side_name = |side: Foot| side.name();
        let analysed = l.analysis.as_ref().and_then(|a| a.as_ref().ok());
        let adapted = self
            .adaptation
            .adapted()
            .filter(|_| self.tool == Tool::Adaptation && self.adaptation.curves);
        // The adapted motion frame by frame with the original (its clock differs with speed).
        let frame_aligned = |a: &crate::dynamics::analysis::Analysis, v: &[f64]| -> Vec<[f64; 2]> {
            a.time_s.iter().zip(v).map(|(t, y)| [*t, *y]).collect()
        };
        match self.plot {
            PlotChoice::Grf => {
                let source = if l.trial.ground_reactions.is_empty() {
                    l.forces.as_ref()
                } else {
                    Some(&l.trial)
                };
                let plates_without_feet =
                    source.is_some_and(|s| s.ground_reactions.iter().any(|g| g.side.is_none()));
                if let (true, Some(a), Some(m)) = (
                    plates_without_feet,
                    analysed,
                    analysed.and_then(|a| a.measured.as_ref()),
                ) {
                    // Plates: the reactions as the analysis assigned them to the feet.
                    for (side, f) in [(Foot::Left, &m.left), (Foot::Right, &m.right)] {
                        let pts = a
                            .time_s
                            .iter()
                            .zip(f.iter())
                            .map(|(t, v)| [*t, v.dot(a.up)])
                            .collect();
                        push(
                            format!("measured {} (plates)", side_name(side)),
                            colour(side),
                            pts,
                            SeriesKind::Measured,
                        );
                    }
                } else if let Some(src) = source {
                    let up = src.vertical_axis.unit();
                    for g in &src.ground_reactions {
                        let step = (g.rate_hz / 200.0).max(1.0) as usize;
                        let pts = (0..g.len())
                            .step_by(step)
                            .map(|i| [g.time_s(i), g.force_n[i].dot(up)])
                            .collect();
                        let (name, c) = match g.side {
                            Some(crate::trial::Side::Left) => {
                                (format!("measured left ({})", g.name), colour(Foot::Left))
                            }
                            Some(crate::trial::Side::Right) => {
                                (format!("measured right ({})", g.name), colour(Foot::Right))
                            }
                            _ => (format!("measured {}", g.name), egui::Color32::LIGHT_GRAY),
                        };
                        push(name, c, pts, SeriesKind::Measured);
                    }
                }
                if let Some(a) = analysed {
                    for (side, f) in [
                        (Foot::Left, &a.estimate.left_n),
                        (Foot::Right, &a.estimate.right_n),
                    ] {
                        let v: Vec<f64> = f.iter().map(|v| v.dot(a.up)).collect();
                        push(
                            format!("estimated {}", side_name(side)),
                            colour(side),
                            frame_aligned(a, &v),
                            SeriesKind::Estimated,
                        );
                    }
                    if let Some(ad) = adapted {
                        let r = &ad.analysis;
                        for (side, f) in [
                            (Foot::Left, &r.estimate.left_n),
                            (Foot::Right, &r.estimate.right_n),
                        ] {
                            let v: Vec<f64> = f.iter().map(|v| v.dot(r.up)).collect();
                            push(
                                format!("adapted {}", side_name(side)),
                                adapted_colour(side),
                                frame_aligned(a, &v),
                                SeriesKind::Adapted,
                            );
                        }
                    }
                }
            }
            PlotChoice::Knee => {
                if let Some(a) = analysed {
                    let (el, er) = &a.moments_estimated;
                    for (side, m) in [(Foot::Left, el), (Foot::Right, er)] {
                        push(
                            format!("knee, estimated GRF, {}", side_name(side)),
                            colour(side),
                            frame_aligned(a, &m.knee),
                            SeriesKind::Estimated,
                        );
                    }
                    if let Some((ml, mr)) = &a.moments_measured {
                        for (side, m) in [(Foot::Left, ml), (Foot::Right, mr)] {
                            push(
                                format!("knee, measured GRF, {}", side_name(side)),
                                colour(side),
                                frame_aligned(a, &m.knee),
                                SeriesKind::Measured,
                            );
                        }
                    }
                    if let Some(ad) = adapted {
                        let (al, ar) = &ad.analysis.moments_estimated;
                        for (side, m) in [(Foot::Left, al), (Foot::Right, ar)] {
                            push(
                                format!("knee, adapted, {}", side_name(side)),
                                adapted_colour(side),
                                frame_aligned(a, &m.knee),
                                SeriesKind::Adapted,
                            );
                        }
                    }
                }
            }
        }
        out
    }

    fn export_csv(&mut self) {
        let series = self.plot_series();
        let mut text = String::from("series,time_s,value\n");
        for c in &series {
            for p in &c.points {
                text += &format!("{},{},{}\n", c.name, p[0], p[1]);
            }
        }
        if let Some(path) = rfd::FileDialog::new()
            .set_file_name("locoproof-plot.csv")
            .save_file()
        {
            match crate::io::write_atomic(&path, text.as_bytes()) {
                Ok(()) => self.notice = Some(format!("wrote {}", path.display())),
                Err(e) => self.error = Some(format!("cannot write {}: {e:#}", path.display())),
            }
        }
    }

    fn grf_plot_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.plot, PlotChoice::Grf, "vertical GRF");
            ui.selectable_value(
                &mut self.plot,
                PlotChoice::Knee,
                "knee moment (extension +)",
            );
            if ui.button("Export CSV…").clicked() {
                self.export_csv();
            }
        });
        let series = self.plot_series();
        let Some(l) = &self.loaded else { return };
        let ui_text_colour = ui.visuals().strong_text_color();
        let y_label = if self.plot == PlotChoice::Grf {
            "vertical GRF (N)"
        } else {
            "knee moment (N·m)"
        };
        // On a software renderer the plot is the costliest part of the frame, and what it costs is
        // layers drawn over each other: its background, the grid lines and the legend's
        // translucent box over the curves. Measured on llvmpipe at 1280×800: no background −9 ms,
        // a 1-2-5 grid 40 px apart instead of egui_plot's decades 20 px apart −5 ms, an opaque
        // legend −2 ms.
        Plot::new("grf")
            .legend(Legend::default().background_alpha(1.0))
            .show_background(false)
            .grid_spacing(40.0..=300.0)
            .x_grid_spacer(nice_grid)
            .y_grid_spacer(nice_grid)
            .x_axis_label("time (s)")
            .y_axis_label(y_label)
            .show(ui, |plot| {
                for c in series {
                    // Estimated: thick, in the foot's colour; measured: thin and lighter;
                    // adapted: thick, in the ghost's colours.
                    let line = Line::new(c.name, PlotPoints::from(c.points));
                    plot.line(match c.kind {
                        SeriesKind::Estimated => line.color(c.colour).width(2.5),
                        // Thinner than the estimate, so both show where they coincide.
                        SeriesKind::Adapted => line.color(c.colour).width(1.5),
                        SeriesKind::Measured => line
                            .color(c.colour.lerp_to_gamma(egui::Color32::WHITE, 0.55))
                            .width(1.2),
                    });
                }
                // The hand labels in the feet's colours: solid for heel strikes, dashed for toe
                // offs (unnamed, so that they stay out of the legend).
                for label in l.labels.labels() {
                    let style = match label.event {
                        GaitEvent::HeelStrike => LineStyle::Solid,
                        GaitEvent::ToeOff => LineStyle::dashed_loose(),
                    };
                    plot.vline(
                        VLine::new("", label.time_s)
                            .color(timeline::foot_colour(label.side))
                            .style(style),
                    );
                }
                plot.vline(VLine::new("", self.time_s).color(ui_text_colour));
            });
    }
}

/// Grid marks at the smallest 1-2-5 step (…, 0.2, 0.5, 1, 2, 5, …) at least the plot's minimum
/// spacing apart, with thicker lines on the next power of ten.
fn nice_grid(input: egui_plot::GridInput) -> Vec<egui_plot::GridMark> {
    let base = input.base_step_size;
    if !(base.is_finite() && base > 0.0) {
        return Vec::new();
    }
    let decade = 10f64.powf(base.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * decade)
        .find(|s| *s >= base)
        .unwrap_or(10.0 * decade);
    // Thick lines on the next power of ten (every 10, 5 or 2 steps).
    let major = decade * 10.0;
    let (lo, hi) = input.bounds;
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    if last < first || last - first > 10_000 {
        return Vec::new();
    }
    (first..=last)
        .map(|i| {
            let value = i as f64 * step;
            let on_major = (value / major - (value / major).round()).abs() < 1e-9;
            egui_plot::GridMark {
                value,
                step_size: if on_major { major } else { step },
            }
        })
        .collect()
}

impl eframe::App for App {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.dropped_files(&ctx);
        self.keys(&ctx);
        self.refresh_tools();
        if let Some(st) = &mut self.frame_stats {
            let now = std::time::Instant::now();
            if let Some(last) = st.last {
                st.intervals_ms.push((now - last).as_secs_f64() * 1e3);
                // egui's CPU time of the previous frame's update.
                if let Some(cpu) = frame.info().cpu_usage {
                    st.cpu_ms.push(f64::from(cpu) * 1e3);
                }
            }
            st.last = Some(now);
            if st.cpu_start_s.is_none() {
                st.cpu_start_s = process_cpu_s();
            }
            self.playing = true;
            ctx.request_repaint();
            if st.intervals_ms.len() >= st.target {
                st.process_cpu_ms_per_frame = st
                    .cpu_start_s
                    .zip(process_cpu_s())
                    .map(|(a, b)| (b - a) * 1e3 / st.intervals_ms.len() as f64);
                let size = ctx.content_rect().size() * ctx.pixels_per_point();
                let adapter = frame
                    .wgpu_render_state()
                    .map(|rs| {
                        let i = rs.adapter.get_info();
                        format!("{} ({:?})", i.name, i.backend)
                    })
                    .unwrap_or_else(|| "no wgpu".into());
                let msaa = self.viewport.as_ref().map_or(0, |v| v.sample_count());
                eprintln!(
                    "{} at {:.0}x{:.0} px, 3D view MSAA {msaa}x, {adapter}, panel {:?}",
                    st.report(),
                    size.x,
                    size.y,
                    self.tool
                );
                self.frame_stats = None;
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
        }
        if self.playing {
            let dt = ctx.input(|i| i.stable_dt) as f64;
            let (t0, t1) = self.duration();
            self.time_s += dt * self.settings.speed;
            if self.time_s > t1 {
                self.time_s = t0;
            }
            ctx.request_repaint();
        }
        egui::Panel::top("menu")
            .frame(side_frame(&ctx))
            .show(ui, |ui| self.menu_ui(ui));
        if let Some(e) = self.error.clone() {
            egui::Panel::top("error")
                .frame(side_frame(&ctx))
                .show(ui, |ui| {
                    ui.horizontal_wrapped(|ui| {
                        if ui.small_button("Dismiss").clicked() {
                            self.error = None;
                        }
                        ui.colored_label(egui::Color32::LIGHT_RED, format!("Error: {e}"));
                    });
                });
        }
        egui::Panel::bottom("timeline")
            .frame(side_frame(&ctx))
            .show(ui, |ui| self.timeline_ui(ui));
        egui::Panel::left("summary")
            .frame(side_frame(&ctx))
            .default_size(430.0)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.selectable_value(&mut self.tool, Tool::Trial, "Trial");
                    ui.selectable_value(&mut self.tool, Tool::Detectors, "Detectors");
                    ui.selectable_value(&mut self.tool, Tool::Adaptation, "Adaptation");
                });
                ui.separator();
                match self.tool {
                    Tool::Trial => {
                        self.analysis_ui(ui);
                        ui.separator();
                        self.summary_ui(ui);
                    }
                    Tool::Detectors => {
                        egui::ScrollArea::vertical()
                            .id_salt("detectors")
                            .show(ui, |ui| self.detectors_ui(ui));
                    }
                    Tool::Adaptation => {
                        egui::ScrollArea::vertical()
                            .id_salt("adaptation")
                            .show(ui, |ui| self.adaptation_ui(ui));
                    }
                }
            });
        // What the side panel changed, before the plots and the 3D view use it (the timeline,
        // drawn before, catches up at the next frame).
        if self.refresh_tools() {
            ctx.request_repaint();
        }
        egui::Panel::bottom("plots")
            .frame(side_frame(&ctx))
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| self.grf_plot_ui(ui));
        egui::CentralPanel::default()
            .frame(central_frame(&ctx))
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.checkbox(&mut self.settings.follow, "follow the subject");
                });
                self.viewport_ui(ui, frame);
            });
    }

    /// The window clears to the panels' colour and the panels paint no fill of their own
    /// ([`side_frame`], [`central_frame`]): every pixel is filled once less, which on a software
    /// renderer (llvmpipe) is about a quarter of the frame.
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.settings);
    }
}

/// A side, top or bottom panel's frame without its fill (the window is cleared to that colour).
fn side_frame(ctx: &egui::Context) -> egui::Frame {
    egui::Frame::side_top_panel(&ctx.global_style()).fill(egui::Color32::TRANSPARENT)
}

/// The central panel's frame without its fill.
fn central_frame(ctx: &egui::Context) -> egui::Frame {
    egui::Frame::central_panel(&ctx.global_style()).fill(egui::Color32::TRANSPARENT)
}

/// The adapted curves' colours: the ghost's cyan for the left foot, a light yellow for the
/// right (distinct from the feet's blue and orange).
pub fn adapted_colour(side: Foot) -> egui::Color32 {
    match side {
        Foot::Left => egui::Color32::from_rgb(120, 235, 235),
        Foot::Right => egui::Color32::from_rgb(245, 225, 110),
    }
}

/// What a key press does in the window.
#[derive(Clone, Copy, Debug, PartialEq)]
enum KeyAction {
    Label(GaitEvent, Foot),
    RemoveNearest,
    Undo,
    Redo,
    Step(i64),
    PlayPause,
    Quit,
}

impl KeyAction {
    fn of(key: Key, m: Modifiers) -> Option<KeyAction> {
        if m.command || m.ctrl {
            return match key {
                Key::Z if m.shift => Some(KeyAction::Redo),
                Key::Y => Some(KeyAction::Redo),
                Key::Z => Some(KeyAction::Undo),
                Key::Q => Some(KeyAction::Quit),
                _ => None,
            };
        }
        if m.alt || m.mac_cmd {
            return None;
        }
        let step = if m.shift { 10 } else { 1 };
        match key {
            Key::ArrowLeft => Some(KeyAction::Step(-step)),
            Key::ArrowRight => Some(KeyAction::Step(step)),
            Key::Delete | Key::Backspace => Some(KeyAction::RemoveNearest),
            Key::Space => Some(KeyAction::PlayPause),
            _ => LABEL_KEYS
                .iter()
                .find(|(k, _, _)| *k == key)
                .map(|&(_, e, s)| KeyAction::Label(e, s)),
        }
    }
}

/// Opens the window.
pub fn run(file: Option<PathBuf>, window: WindowOptions) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default()
            .with_title("locoproof")
            .with_app_id(APP_ID)
            .with_inner_size([1280.0, 800.0])
            .with_drag_and_drop(true),
        // A depth buffer in egui's pass lets the 3D view draw straight into it (see
        // `viewport`), single-sampled: on a software renderer that is the cheap path.
        depth_buffer: HOST_DEPTH_BITS,
        ..Default::default()
    };
    eframe::run_native(
        APP_ID,
        options,
        Box::new(move |cc| {
            let mut app = App::from_storage(cc.storage, file, eframe::storage_dir(APP_ID));
            app.tool = window.panel;
            app.msaa = window.msaa;
            app.host_depth = eframe::egui_wgpu::depth_format_from_bits(HOST_DEPTH_BITS, 0);
            app.frame_stats = window.frame_stats.map(FrameStats::new);
            for (p, v) in window.adapt {
                app.adaptation.set(p, v);
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))
}

#[cfg(test)]
mod tests {
    use super::nice_grid;

    /// 1-2-5 steps from the minimum spacing, thick lines on round values, nothing for a
    /// degenerate axis.
    #[test]
    fn nice_grid_steps() {
        let marks = nice_grid(egui_plot::GridInput {
            bounds: (-30.0, 830.0),
            base_step_size: 175.0,
        });
        let values: Vec<f64> = marks.iter().map(|m| m.value).collect();
        assert_eq!(values, [0.0, 200.0, 400.0, 600.0, 800.0]);
        assert_eq!(marks[0].step_size, 1000.0);
        assert_eq!(marks[1].step_size, 200.0);
        let marks = nice_grid(egui_plot::GridInput {
            bounds: (0.0, 2.6),
            base_step_size: 0.3,
        });
        assert_eq!(marks.len(), 6, "{marks:?}");
        assert!((marks[1].value - 0.5).abs() < 1e-12 && marks[1].step_size == 0.5);
        assert_eq!(marks[2].step_size, 1.0);
        assert!(nice_grid(egui_plot::GridInput {
            bounds: (0.0, 1.0),
            base_step_size: 0.0,
        })
        .is_empty());
    }
}
