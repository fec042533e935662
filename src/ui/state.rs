//! What the panels share: the trial on screen ([`Loaded`]: the capture, its hand
//! labels and its analysis), the subject panel's values that the analysis reads, the time, the
//! last error and notice, and what is remembered between runs ([`Settings`]); and the
//! operations on them (analyse again, move in time). Every panel reads and edits this
//! ([`Shared`]) and owns the rest of its state; the app ([`super::app`]) holds the panels.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::dialog::Request;
use super::labels::LabelBook;
use super::MAX_RECENT;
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
    /// The plots stacked in the plot panel, top to bottom, by name (empty: the default).
    pub plots: Vec<String>,
    /// The physics tracks folded into one row (the worst of every law at each frame).
    pub fold_physics: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            recent: Vec::new(),
            follow: true,
            speed: 1.0,
            plots: Vec::new(),
            fold_physics: false,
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

    /// The analysis, when it succeeded.
    pub fn analysed(&self) -> Option<&crate::dynamics::analysis::Analysis> {
        self.analysis.as_ref().and_then(|a| a.as_ref().ok())
    }

    /// The capture has ground reactions.
    pub fn has_plates(&self) -> bool {
        !self.trial.ground_reactions.is_empty()
    }
}

/// What the subject panel sets for the analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct SubjectPanel {
    /// 0: unknown (from the file, the plates, or estimated).
    pub mass_kg: Option<f64>,
    pub female: bool,
    pub cutoff_hz: f64,
    /// Vaughan et al. 1999 legs (circumferences estimated; feet de Leva without the malleolus
    /// measurements, which only the command line takes).
    pub vaughan_legs: bool,
    /// Judge as if the trial had no force plates (`analyze --plates ignore`): what the physics
    /// alone says about a captured trial.
    pub ignore_plates: bool,
    /// How double support is shared between the feet (`analyze --double-support`).
    pub double_support: crate::dynamics::DoubleSupport,
}

impl Default for SubjectPanel {
    fn default() -> Self {
        SubjectPanel {
            mass_kg: None,
            female: false,
            cutoff_hz: 6.0,
            vaughan_legs: false,
            ignore_plates: false,
            double_support: crate::dynamics::analysis::AnalysisOptions::default().double_support,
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
    /// The detector comparison ([`super::detectors`]).
    Detectors,
    /// The adaptation sliders ([`super::adaptation`]).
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

/// What every panel may read and change: the trial on screen, the subject panel's values, the
/// time, the last error and notice, the settings.
pub struct Shared {
    pub loaded: Option<Loaded>,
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
    /// A marker set to use instead of the one built from the landmarks (the marker-set panel's
    /// or a file's).
    pub markerset: Option<crate::model::markerset::MarkerSet>,
    /// The static trial chosen for the trial on screen (`--static`): its file and the trial;
    /// `None`: one found beside the trial's file, if any.
    pub static_trial: Option<(PathBuf, crate::trial::Trial)>,
    /// Changes at every analysis (the panels recompute what depends on it).
    pub analysis_generation: u64,
    /// A file dialog a panel asked for (and the file name it proposes), opened by the app
    /// before the frame ends.
    pub asked: Option<(Request, String)>,
}

impl Shared {
    pub fn new(data_dir: Option<PathBuf>, settings: Settings) -> Shared {
        Shared {
            loaded: None,
            settings,
            error: None,
            notice: None,
            time_s: 0.0,
            playing: false,
            data_dir,
            subject: SubjectPanel::default(),
            markerset: None,
            static_trial: None,
            analysis_generation: 0,
            asked: None,
        }
    }

    /// The analysis of the trial on screen, when it succeeded.
    pub fn analysed(&self) -> Option<&crate::dynamics::analysis::Analysis> {
        self.loaded.as_ref().and_then(Loaded::analysed)
    }

    /// Asks for a file dialog for `request`, proposing `file_name`.
    pub fn ask_file(&mut self, request: Request, file_name: &str) {
        self.asked = Some((request, file_name.to_string()));
    }

    /// Moves to `t` (s, on the file's clock) and pauses.
    pub fn seek(&mut self, t: f64) {
        self.time_s = t;
        self.playing = false;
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
        opts.double_support = self.subject.double_support;
        opts.model.subject.tables = if self.subject.vaughan_legs {
            crate::model::body::Tables::Vaughan
        } else {
            crate::model::body::Tables::DeLeva
        };
        opts.model.markerset = self.markerset.clone();
        opts.plate_choices = self
            .loaded
            .as_ref()
            .map(|l| l.labels.session.plates.clone())
            .unwrap_or_default();
        opts.model.static_trial = self.static_trial.as_ref().map(|(_, t)| t.clone());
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
        // The landmarks' gaps as the model reported them, for the timeline's gaps row.
        l.facts.gaps = match &result {
            Ok(a) => super::facts::gap_runs(&l.trial, &a.model.gaps),
            Err(_) => Vec::new(),
        };
        l.facts.gap_spans = super::facts::gap_spans(&l.facts.gaps, l.trial.frames());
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
        // Without an analysis the user's choices still give the contacts their feet.
        let choices = &l.labels.session.plates;
        for c in &mut l.facts.plate_contacts {
            c.choose(choices);
        }
        l.analysis = Some(result.map_err(|e| e.to_string()));
    }

    /// The first and last frames' times (s, on the file's clock).
    pub fn duration(&self) -> (f64, f64) {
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
    pub fn same_label_s(&self) -> f64 {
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

    /// Plays on by `dt_s` seconds of the window's clock (at the settings' speed), from the
    /// start again after the end.
    pub fn play(&mut self, dt_s: f64) {
        let (t0, t1) = self.duration();
        self.time_s += dt_s * self.settings.speed;
        if self.time_s > t1 {
            self.time_s = t0;
        }
    }

    /// Shows a failed save, or a session changed by another window, as the window's error.
    pub fn after_edit(&mut self) {
        let Some(l) = self.loaded.as_ref() else {
            return;
        };
        if let Some(c) = &l.labels.conflict {
            let mine = l
                .labels
                .path
                .as_deref()
                .map(crate::session::mine_path)
                .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
                .unwrap_or_default();
            self.error = Some(format!(
                "labels not saved: {c}. Choose in the labels panel: reload theirs / keep mine as {mine} / overwrite"
            ));
        } else if let Some(e) = &l.labels.save_error {
            self.error = Some(format!("labels not saved: {e}"));
        }
    }

    /// The trial's file name without its extension, for proposed file names.
    pub fn trial_stem(&self) -> String {
        self.loaded
            .as_ref()
            .map(|l| match &l.path {
                Some(p) => p
                    .file_stem()
                    .map_or("trial".into(), |s| s.to_string_lossy().into_owned()),
                None => crate::samples::SAMPLE_TRC_NAME
                    .trim_end_matches(".trc")
                    .to_string(),
            })
            .unwrap_or_else(|| "trial".into())
    }

    /// The folder a file dialog starts in: the trial's, else the home folder.
    pub fn dialog_dir(&self) -> PathBuf {
        self.loaded
            .as_ref()
            .and_then(|l| l.path.as_deref())
            .and_then(Path::parent)
            .filter(|p| !p.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .or_else(|| std::env::var_os("HOME").map(PathBuf::from))
            .unwrap_or_else(|| PathBuf::from("."))
    }
}
