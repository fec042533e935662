//! The app state: what is on screen ([`Loaded`]: the trial, its forces, its hand labels and its
//! analysis), what the user set (the subject panel, the side panel's tool, the time), what is
//! remembered between runs ([`Settings`]), and the operations that change them (open a trial,
//! analyse it again, move in time). The window's frame ([`super::window`]) reads and edits this.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::labels::LabelBook;
use super::plots::{PlotChoice, PlotView};
use super::{adaptation, detectors, viewport, FrameStats, APP_ID};
use crate::trial::Trial;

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

/// What is on screen: the capture (the trial with its ground reactions, its own or its GRF
/// file's: [`crate::io::open_capture`]).
pub struct Loaded {
    pub name: String,
    /// The trial's file; `None` for the embedded sample.
    pub path: Option<PathBuf>,
    pub trial: Trial,
    /// The hand labels of this trial and their session file.
    pub labels: LabelBook,
    /// The dynamics of the trial (model, events, GRF, moments, verdict), or why it failed.
    pub analysis: Option<Result<crate::dynamics::analysis::Analysis, String>>,
    /// Why the model could not be built, when the anatomy is what is missing.
    pub refusal: Option<crate::model::landmarks::Refusal>,
    /// What can be said without a model (markers per frame, model outputs, plate contacts).
    pub facts: super::facts::TrialFacts,
}

impl Loaded {
    pub fn new(name: String, path: Option<PathBuf>, trial: Trial, labels: LabelBook) -> Loaded {
        let facts = super::facts::TrialFacts::of(&trial, path.as_deref());
        Loaded {
            name,
            path,
            trial,
            labels,
            analysis: None,
            refusal: None,
            facts,
        }
    }
}

/// What the subject panel sets for the analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct SubjectPanel {
    /// The mass given in the panel; `None`: from the trial (the file, the plates, or estimated).
    pub mass_kg: Option<f64>,
    pub female: bool,
    pub cutoff_hz: f64,
    /// Vaughan et al. 1999 legs (circumferences estimated; feet de Leva without the malleolus
    /// measurements, which only the command line takes).
    pub vaughan_legs: bool,
    /// Judge as if the trial had no force plates (`analyze --plates ignore`): what the physics
    /// alone says about a captured trial.
    pub ignore_plates: bool,
}

impl Default for SubjectPanel {
    fn default() -> Self {
        SubjectPanel {
            mass_kg: None,
            female: false,
            cutoff_hz: 6.0,
            vaughan_legs: false,
            ignore_plates: false,
        }
    }
}

/// What the side panel shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    /// Which label plays which anatomical role ([`super::markerset_panel`]).
    MarkerSet,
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
            "markerset" | "marker-set" => Some(Tool::MarkerSet),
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
    /// How the plot shows its curves (units, time or gait cycle).
    pub plot_view: PlotView,
    /// Reset the plot's zoom at the next frame.
    pub plot_reset: bool,
    /// The file dialogs (system or built-in).
    pub dialogs: super::dialog::Dialogs,
    /// The file name proposed by the open save dialog.
    pub dialog_file_name: String,
    /// The last "system dialog unavailable" notice shown (said once).
    pub dialog_note_shown: Option<String>,
    /// Where the labels were last saved with Save labels as…, and which they were (those are
    /// not lost on quitting; a later edit is).
    pub labels_copied_to: Option<(PathBuf, Vec<crate::session::Label>)>,
    /// The quit question is open (labels not saved).
    pub asking_to_quit: bool,
    /// The user chose to quit: the next close is not stopped.
    pub quit_confirmed: bool,
    /// The keyboard help is open (F1 or ?).
    pub help_open: bool,
    /// A view preset to put the camera in at the next frame.
    pub view_request: Option<super::window::ViewPreset>,
    /// The persisted panel sizes were checked at the first frame.
    pub layout_checked: bool,
    /// A marker set to use instead of the one built from the landmarks (the marker-set panel's
    /// or a file's).
    pub markerset: Option<crate::model::markerset::MarkerSet>,
    pub markerset_panel: super::markerset_panel::MarkerSetPanel,
    /// The plot's data area on screen and the x range it shows, as last drawn (a click there
    /// sets the time; tests read it).
    pub plot_area: Option<(eframe::egui::Rect, (f64, f64))>,
    /// The plot panel's rectangle as last laid out (tests read it: its height must stay what
    /// the splitter set).
    pub plot_panel: Option<eframe::egui::Rect>,
    /// The y range the plot showed at its last frame (fitted to the curves in the time span
    /// shown).
    pub plot_y: Option<(f64, f64)>,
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
            plot: PlotChoice::Vertical,
            tool: Tool::Trial,
            detectors: detectors::DetectorPanel::default(),
            adaptation: adaptation::AdaptPanel::default(),
            analysis_generation: 0,
            frame_stats: None,
            msaa: None,
            host_depth: None,
            plot_view: PlotView::default(),
            plot_reset: false,
            dialogs: super::dialog::Dialogs::default(),
            dialog_file_name: String::new(),
            dialog_note_shown: None,
            labels_copied_to: None,
            asking_to_quit: false,
            quit_confirmed: false,
            help_open: false,
            view_request: None,
            layout_checked: false,
            markerset: None,
            markerset_panel: super::markerset_panel::MarkerSetPanel::default(),
            plot_area: None,
            plot_panel: None,
            plot_y: None,
        };
        match file {
            Some(p) => app.open(&p),
            None => app.open_sample(),
        }
        app
    }

    /// The analysis options the subject panel sets.
    pub fn analysis_options(&self) -> crate::dynamics::analysis::AnalysisOptions {
        let mut opts = crate::dynamics::analysis::AnalysisOptions::default();
        opts.model.subject.mass_kg = self.subject.mass_kg;
        // As the command line: a sex the trial does not give and the panel leaves at male is
        // unknown (male tables, with the note that says so).
        let file_sex = self.loaded.as_ref().and_then(|l| l.trial.subject.sex);
        opts.model.subject.sex = match (self.subject.female, file_sex) {
            (true, _) => Some(crate::trial::Sex::Female),
            (false, None) => None,
            (false, Some(_)) => Some(crate::trial::Sex::Male),
        };
        opts.model.cutoff_hz = Some(self.subject.cutoff_hz);
        opts.model.subject.tables = if self.subject.vaughan_legs {
            crate::model::body::Tables::Vaughan
        } else {
            crate::model::body::Tables::DeLeva
        };
        opts.model.markerset = self.markerset.clone();
        opts
    }

    /// Runs (again) the whole analysis of the trial on screen with the subject panel's values.
    pub fn analyse(&mut self) {
        let opts = self.analysis_options();
        let Some(l) = self.loaded.as_mut() else {
            return;
        };
        self.analysis_generation += 1;
        // "ignore the plates": the analysis of the trial without its plates and with no forces
        // file, as `analyze --plates ignore` runs it.
        let result = if self.subject.ignore_plates {
            crate::dynamics::analysis::analyze(&l.trial.clone().without_plates(), &opts)
        } else {
            crate::dynamics::analysis::analyze(&l.trial, &opts)
        };
        l.refusal = match &result {
            Err(crate::dynamics::analysis::AnalysisError::Model(
                crate::model::pipeline::ModelError::Anatomy(r),
            )) => Some(r.clone()),
            _ => None,
        };
        // The plates' contacts as the analysis decided them (their feet, an unzeroed plate's
        // offset taken away) replace the window's own reading of the plates.
        if let Ok(a) = &result {
            if let Some(m) = &a.measured {
                let series: Vec<String> = super::facts::force_source(&l.trial)
                    .map(|s| s.ground_reactions.iter().map(|g| g.name.clone()).collect())
                    .unwrap_or_default();
                l.facts.plate_contacts = super::facts::from_analysis(&m.contacts, &series);
            }
        }
        l.analysis = Some(result.map_err(|e| e.to_string()));
    }

    pub(super) fn show(&mut self, loaded: Loaded) {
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
            format!(
                "opened {} with {} from its session",
                loaded.name,
                super::count(n, "label", None)
            )
        } else {
            format!("opened {}", loaded.name)
        });
        // Score the detectors against the hand labels (or the file's events) when there are
        // any, else against the plates.
        let has_visual =
            crate::events::visual_reference(loaded.labels.labels(), &loaded.trial.events).is_some();
        let has_plates = !loaded.trial.ground_reactions.is_empty();
        self.detectors.reference = if !has_visual && has_plates {
            detectors::Reference::ForcePlates
        } else {
            detectors::Reference::Visual
        };
        self.detectors.invalidate();
        self.markerset = None;
        self.markerset_panel = super::markerset_panel::MarkerSetPanel::of(&loaded.trial);
        self.labels_copied_to = None;
        self.loaded = Some(loaded);
        self.analyse();
    }

    pub(super) fn duration(&self) -> (f64, f64) {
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
    pub(super) fn same_label_s(&self) -> f64 {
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

    /// Brings the open panel's results up to date (the detections, the adapted analysis);
    /// `true` when something was recomputed.
    pub fn refresh_tools(&mut self) -> bool {
        let opts = self.analysis_options();
        let generation = self.analysis_generation;
        let Some(l) = &self.loaded else { return false };
        let analysis = l.analysis.as_ref().and_then(|a| a.as_ref().ok());
        match self.tool {
            Tool::Detectors => {
                self.detectors
                    .refresh(&l.trial, analysis, generation, l.labels.labels())
            }
            Tool::Adaptation => self
                .adaptation
                .refresh(&l.trial, analysis, &opts, generation),
            Tool::Trial | Tool::MarkerSet => false,
        }
    }
}
