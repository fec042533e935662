//! The app: the data every panel shares ([`Shared`]: the trial on screen and its analysis, the
//! subject's values, the time, the settings) and the panels, each with its own state (plots,
//! labels, 3D view, detectors, adaptation, marker set, file dialogs). It opens trials and
//! does what a chosen file is for; the window's frame ([`super::window`]) lays the panels out.

use std::path::{Path, PathBuf};

use super::adaptation::AdaptPanel;
use super::detectors::{self, DetectorPanel};
use super::dialog::Request;
use super::files::{self, FileDialogs};
use super::labelling::LabellingPanel;
use super::markerset_panel::{self, MarkerSetPanel};
use super::plots::{PlotData, PlotsPanel, Series};
use super::state::{Loaded, Settings, Shared, Tool};
use super::view_panel::ViewPanel;
use super::{FrameStats, APP_ID};

pub struct App {
    /// What every panel reads and changes.
    pub shared: Shared,
    /// What the side panel shows.
    pub tool: Tool,
    pub plots: PlotsPanel,
    pub labelling: LabellingPanel,
    pub view: ViewPanel,
    pub detectors: DetectorPanel,
    pub adaptation: AdaptPanel,
    pub markerset_panel: MarkerSetPanel,
    pub files: FileDialogs,
    pub frame_stats: Option<FrameStats>,
    /// The keyboard help is open (F1 or ?).
    pub help_open: bool,
    /// The persisted panel sizes were checked at the first frame.
    pub layout_checked: bool,
    /// How many plots were stacked at the last frame (0 before the first): a stack that grows
    /// asks the plot panel for room.
    pub plots_seen: usize,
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
            shared: Shared::new(data_dir, settings),
            tool: Tool::Trial,
            plots: PlotsPanel::default(),
            labelling: LabellingPanel::default(),
            view: ViewPanel::default(),
            detectors: DetectorPanel::default(),
            adaptation: AdaptPanel::default(),
            markerset_panel: MarkerSetPanel::default(),
            files: FileDialogs::default(),
            frame_stats: None,
            help_open: false,
            layout_checked: false,
            plots_seen: 0,
        };
        let plots = app.shared.settings.plots.clone();
        app.plots.set_stack(&plots);
        match file {
            Some(p) => app.open(&p),
            None => app.open_sample(),
        }
        app
    }

    /// Shows the embedded sample (its labels in the data directory).
    pub fn open_sample(&mut self) {
        match files::load_sample(&mut self.shared) {
            Ok(l) => self.show(l),
            Err(e) => self.shared.error = Some(e),
        }
    }

    /// Opens a file; on failure the current trial stays and the error is shown.
    pub fn open(&mut self, path: &Path) {
        match files::load(&mut self.shared, path) {
            Ok(l) => self.show(l),
            Err(mut msg) => {
                if let Some(l) = &self.shared.loaded {
                    msg += &format!(" (still showing {})", l.name);
                }
                self.shared.error = Some(msg);
            }
        }
    }

    /// Puts `loaded` on screen: the labels of the previous trial that only lived in memory
    /// written aside, the panels that depend on the trial reset, and the analysis run.
    pub(super) fn show(&mut self, loaded: Loaded) {
        let s = &mut self.shared;
        s.time_s = loaded.trial.first_frame_time_s;
        s.playing = false;
        s.error = loaded.labels.unreadable.clone();
        if let Some(rescued) = s.loaded.as_ref().and_then(|old| old.labels.rescue()) {
            let msg = match rescued {
                Ok(p) => format!(
                    "the unsaved labels of the previous trial are in {}",
                    p.display()
                ),
                Err(e) => format!("the unsaved labels of the previous trial are lost: {e}"),
            };
            s.error = Some(match s.error.take() {
                Some(e) => format!("{e}. Also: {msg}"),
                None => msg,
            });
        }
        let n = loaded.labels.labels().len();
        s.notice = Some(if loaded.labels.unreadable.is_some() {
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
        // Score the detectors against the hand labels when there are any, else the file's
        // events, else the plates (the panel says which).
        self.detectors.reference =
            detectors::Reference::first_for(loaded.labels.labels(), &loaded.trial);
        self.detectors.invalidate();
        s.markerset = None;
        s.static_trial = None;
        self.markerset_panel = MarkerSetPanel::of(&loaded.trial);
        self.labelling.copied_to = None;
        s.loaded = Some(loaded);
        s.analyse();
    }

    /// Brings the open panel's results up to date (the detections, the adapted analysis);
    /// `true` when something was recomputed.
    pub fn refresh_tools(&mut self) -> bool {
        let s = &self.shared;
        let Some(l) = &s.loaded else { return false };
        match self.tool {
            Tool::Detectors => self.detectors.refresh(
                &l.trial,
                l.analysed(),
                s.analysis_generation,
                l.labels.labels(),
            ),
            Tool::Adaptation => self.adaptation.refresh(
                &l.trial,
                l.analysed(),
                &s.analysis_options(),
                s.analysis_generation,
            ),
            Tool::Trial | Tool::MarkerSet => false,
        }
    }

    /// The plot's data as the plot panel shows it now.
    pub fn plot_data(&self) -> PlotData {
        self.plots
            .data(&self.shared, adapted_on_plot(&self.adaptation, self.tool))
    }

    /// The plotted curves (see [`super::plots::plot_data`]).
    pub fn plot_series(&self) -> Vec<Series> {
        self.plot_data().series
    }

    /// The bytes of an export of the plots as shown now (CSV, PNG or SVG): the whole stack.
    pub fn plot_export(&self, what: &Request) -> Result<Vec<u8>, String> {
        let adapted = adapted_on_plot(&self.adaptation, self.tool);
        self.plots.export(&self.shared, adapted, what)
    }

    /// The plot panel, with the adapted motion's curves when asked for.
    pub(super) fn plots_ui(&mut self, ui: &mut eframe::egui::Ui) {
        let adapted = adapted_on_plot(&self.adaptation, self.tool);
        self.plots.ui(ui, &mut self.shared, adapted);
    }

    /// Does what the path chosen for `request` is for; a failure is the window's error.
    pub fn dialog_done(&mut self, request: &Request, path: &Path) {
        let s = &mut self.shared;
        // An export never replaces a file the trial on screen was read with (the trial, its
        // plates and their XML, its session, the static beside it, a glTF's buffers).
        if !request.opens() {
            if let Err(e) = files::refuse_trial_inputs(s, path) {
                s.error = Some(format!("{}: {e}", request.title()));
                return;
            }
        }
        let result: Result<String, String> = match request {
            Request::OpenTrial => {
                self.open(path);
                return;
            }
            Request::ImportLabels => {
                super::labelling::import_labels_from(s, path);
                return;
            }
            Request::OpenMarkerSet => {
                markerset_panel::use_file(s, path);
                return;
            }
            Request::OpenStatic => {
                markerset_panel::use_static(s, path);
                return;
            }
            Request::ExportPlotCsv | Request::ExportPlotImage { .. } => self
                .plot_export(request)
                .and_then(|b| files::write(path, &b))
                .map(|()| format!("wrote the plot to {}", path.display())),
            Request::SaveLabelsAs => match &s.loaded {
                Some(l) => l.labels.save_copy(path).map(|()| {
                    self.labelling.copied(path, l.labels.labels());
                    format!(
                        "saved {} in {}",
                        super::count(l.labels.labels().len(), "label", None),
                        path.display()
                    )
                }),
                None => Err("no trial".into()),
            },
            Request::ExportLabelsCsv => match &s.loaded {
                Some(l) => files::write(path, l.labels.csv().as_bytes())
                    .map(|()| format!("wrote the labels to {}", path.display())),
                None => Err("no trial".into()),
            },
            Request::ExportLabelsC3d => match &s.loaded {
                Some(l) => files::export_labels_c3d(l, path),
                None => Err("no trial".into()),
            },
            Request::SaveMarkerSet => self.markerset_panel.save(path),
        };
        let s = &mut self.shared;
        match result {
            Ok(n) => s.notice = Some(n),
            Err(e) => s.error = Some(format!("{}: {e}", request.title())),
        }
    }

    /// How many labels would be lost on quitting now.
    pub fn unsaved_labels(&self) -> usize {
        self.labelling.unsaved(&self.shared)
    }
}

/// The adapted motion's analysis, when the adaptation panel is open and asks for its curves on
/// the plot.
fn adapted_on_plot(a: &AdaptPanel, tool: Tool) -> Option<&crate::dynamics::analysis::Analysis> {
    a.adapted()
        .filter(|_| tool == Tool::Adaptation && a.curves)
        .map(|a| &a.analysis)
}
