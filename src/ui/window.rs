//! The window's frame: the panels in the order egui lays them out (menu, error banner,
//! timeline, side panel, plots, 3D view), the menu, the timeline panel, the 3D view's scene,
//! the quit question when labels are not saved, the keyboard help, the view presets, and the
//! check of the remembered layout at the first frame.

use eframe::egui;

use super::app::App;
use super::dialog::Request;
use super::keys::{self, KeyAction};
use super::state::{Shared, Tool};
use super::view_panel::{self, ViewPreset};
use super::{files, labelling, plate_contacts, timeline_panel, trial_panel};

/// The plot panel's height is kept between these (a remembered size outside them, such as
/// the 70 px left by an empty state, is replaced by the default).
const PLOT_MIN_HEIGHT: f32 = 150.0;
const PLOT_DEFAULT_HEIGHT: f32 = 260.0;
/// What a stack of plots asks of the panel's height: each plot's share (its curve about
/// 80 px: a plot's axes, title and gap take the rest) and the panel's controls, legend and notes.
const PLOT_HEIGHT_PER_PLOT: f32 = 110.0;
const PLOT_CHROME_HEIGHT: f32 = 70.0;
/// A stack that asks for room leaves the 3D view this much at least.
const VIEW_MIN_HEIGHT: f32 = 150.0;
/// The side panel's width: fixed, its text wraps (a panel takes its content's width, so a long
/// line used to widen it from 480 to 690 px).
const SIDE_WIDTH: f32 = 440.0;
/// A remembered side panel narrower than this is forgotten.
const SIDE_MIN_WIDTH: f32 = 300.0;

/// Whether a remembered panel size is sane in a window of `window` points: at least `min`, at
/// most 60 % of the window's extent.
pub fn sane_panel_size(size: f32, min: f32, window: f32) -> bool {
    size.is_finite() && size >= min && size <= 0.6 * window.max(min / 0.6)
}

impl eframe::App for App {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        if !self.layout_checked {
            self.layout_checked = true;
            check_layout(ui);
        }
        self.labelling.quit_check(&ctx, &self.shared);
        self.open_dropped(&ctx);
        self.keys(&ctx);
        self.refresh_tools();
        self.frame_stats_tick(&ctx, frame);
        if self.shared.playing {
            self.shared.play(ctx.input(|i| i.stable_dt) as f64);
            ctx.request_repaint();
        }
        let mut top_y = egui::Panel::top("menu")
            .frame(side_frame(&ctx))
            .show(ui, |ui| self.menu_ui(ui))
            .response
            .rect
            .bottom();
        self.open_asked(&ctx);
        if let Some(e) = self.shared.error.clone() {
            top_y = egui::Panel::top("error")
                .frame(side_frame(&ctx))
                .show(ui, |ui| {
                    ui.horizontal_wrapped(|ui| {
                        if ui.small_button("Dismiss").clicked() {
                            self.shared.error = None;
                        }
                        ui.colored_label(
                            egui::Color32::LIGHT_RED,
                            super::plain(&format!("Error: {e}")),
                        );
                    });
                })
                .response
                .rect
                .bottom();
        }
        let timeline_top = egui::Panel::bottom("timeline")
            .frame(side_frame(&ctx))
            .show(ui, |ui| {
                let detectors = (self.tool == Tool::Detectors).then_some(&self.detectors);
                timeline_panel::ui(ui, &mut self.shared, detectors);
            })
            .response
            .rect
            .top();
        egui::Panel::left("summary")
            .frame(side_frame(&ctx))
            .resizable(false)
            .exact_size(SIDE_WIDTH)
            .show(ui, |ui| self.side_panel_ui(ui));
        // What the side panel changed, before the plots and the 3D view use it (the timeline,
        // drawn before, catches up at the next frame).
        if self.refresh_tools() {
            ctx.request_repaint();
        }
        let (plot_height, plot_room) = self.plot_height_for_the_stack(ui, timeline_top - top_y);
        let plots = egui::Panel::bottom("plots")
            .frame(side_frame(&ctx))
            .resizable(true)
            .default_size(plot_height)
            .max_size(plot_room)
            .min_size(PLOT_MIN_HEIGHT)
            .show(ui, |ui| self.plots_ui(ui));
        self.plots.panel = Some(plots.response.rect);
        egui::CentralPanel::default()
            .frame(central_frame(&ctx))
            .show(ui, |ui| {
                if self.view.header_ui(ui, &mut self.shared) {
                    self.help_open = true;
                }
                view_panel::status_ui(ui, &mut self.shared);
                // Nothing changed: the ghost would coincide with the original.
                let ghost = self
                    .adaptation
                    .adapted()
                    .filter(|_| self.tool == Tool::Adaptation && self.adaptation.ghost)
                    .filter(|a| !a.applied.is_empty());
                self.view
                    .ui(ui, frame, &self.shared, ghost, self.frame_stats.as_mut());
            });
        self.open_asked(&ctx);
        for (r, p) in self.files.ui(&ctx, &mut self.shared) {
            self.dialog_done(&r, &p);
        }
        self.labelling.quit_ui(&ctx, &mut self.shared);
        self.labelling.write_ui(&ctx, &mut self.shared);
        self.open_asked(&ctx);
        self.help_ui(&ctx);
    }

    /// The window clears to the panels' colour and the panels paint no fill of their own
    /// ([`side_frame`], [`central_frame`]): every pixel is filled once less, which on a software
    /// renderer (llvmpipe) is about a quarter of the frame.
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.shared.settings);
    }
}

/// At the first frame: a remembered panel size that is not sane (a plot area of 70 px after an
/// empty state, a side panel wider than the window) is forgotten, so the default is used.
fn check_layout(ui: &egui::Ui) {
    let ctx = ui.ctx();
    let window = ctx.content_rect().size();
    for (id, min, extent, horizontal) in [
        ("plots", PLOT_MIN_HEIGHT, window.y, false),
        ("summary", SIDE_MIN_WIDTH, window.x, true),
    ] {
        let id = panel_id(ui, id);
        if let Some(state) = egui::PanelState::load(ctx, id) {
            let size = if horizontal {
                state.size().x
            } else {
                state.size().y
            };
            if !sane_panel_size(size, min, extent) {
                ctx.data_mut(|d| d.remove::<egui::PanelState>(id));
            }
        }
    }
}

/// A panel's id: the root's scope with the panel's salt (as egui makes them).
fn panel_id(ui: &egui::Ui, name: &str) -> egui::Id {
    ui.scope_id().with_salt(egui::IdSalt::new(name))
}

/// A side, top or bottom panel's frame without its fill (the window is cleared to that colour).
fn side_frame(ctx: &egui::Context) -> egui::Frame {
    egui::Frame::side_top_panel(&ctx.global_style()).fill(egui::Color32::TRANSPARENT)
}

/// The central panel's frame without its fill.
fn central_frame(ctx: &egui::Context) -> egui::Frame {
    egui::Frame::central_panel(&ctx.global_style()).fill(egui::Color32::TRANSPARENT)
}

impl App {
    /// The plot panel's height for the plots stacked: a stack that grew since the last frame
    /// (or the first frame's) asks for [`PLOT_HEIGHT_PER_PLOT`] a plot, within the room the 3D
    /// view can give and keep [`VIEW_MIN_HEIGHT`]; a panel already taller, or a stack that
    /// shrank, keeps the user's height. `between` is the height between the top panels and
    /// the timeline. Returns the default height (for a panel with no remembered size) and the
    /// most the panel may take: the 3D view keeps [`VIEW_MIN_HEIGHT`] whatever the timeline's
    /// height (its tracks open, the detectors' rows).
    fn plot_height_for_the_stack(&mut self, ui: &egui::Ui, between: f32) -> (f32, f32) {
        let ctx = ui.ctx();
        let n = self.plots.stack().len().max(1);
        let want = (PLOT_CHROME_HEIGHT + n as f32 * PLOT_HEIGHT_PER_PLOT).max(PLOT_DEFAULT_HEIGHT);
        let room = (between - VIEW_MIN_HEIGHT).max(PLOT_MIN_HEIGHT);
        let asked = want.min(room);
        // At the first frame a remembered height is the user's, whatever the stack.
        let grew = self.plots_seen > 0 && n > self.plots_seen;
        self.plots_seen = n;
        let id = panel_id(ui, "plots");
        if let (true, Some(mut state)) = (grew, egui::PanelState::load(ctx, id)) {
            if state.size().y + 1.0 < asked {
                state.outer_rect.min.y = state.outer_rect.max.y - asked;
                ctx.data_mut(|d| d.insert_persisted(id, state));
            }
        }
        (asked, room)
    }

    /// Files dropped on the window: the first one is opened.
    fn open_dropped(&mut self, ctx: &egui::Context) {
        let dropped = files::dropped_files(ctx);
        let Some(first) = dropped.first() else { return };
        self.open(first);
        if dropped.len() > 1 && self.shared.error.is_none() {
            self.shared.notice = Some(format!(
                "opened {} (the first of {} dropped files)",
                first.display(),
                dropped.len()
            ));
        }
    }

    /// Opens the file dialog a panel asked for.
    fn open_asked(&mut self, ctx: &egui::Context) {
        if let Some((request, name)) = self.shared.asked.take() {
            self.files.ask(ctx, &self.shared, request, &name);
        }
    }

    /// The keyboard ([`keys::take_actions`]); a dialog or the quit question takes the keys.
    fn keys(&mut self, ctx: &egui::Context) {
        let blocked = self.files.dialogs.is_open()
            || self.labelling.asking_to_quit
            || self.labelling.confirm_write;
        let s = &mut self.shared;
        for a in keys::take_actions(ctx, blocked) {
            match a {
                KeyAction::Label(event, side) => labelling::add_label(s, event, side),
                KeyAction::RemoveNearest => labelling::remove_nearest_label(s),
                KeyAction::Undo => labelling::undo(s),
                KeyAction::Redo => labelling::redo(s),
                KeyAction::Step(frames) => s.step_frames(frames),
                KeyAction::Nudge(frames) => labelling::nudge_nearest(s, frames),
                KeyAction::PlayPause => s.playing = !s.playing,
                KeyAction::Quit => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
                KeyAction::Help => self.help_open = !self.help_open,
            }
        }
    }

    /// Counts this frame for `--frame-stats N` (and keeps the trial playing); after N frames,
    /// the statistics are printed and the window closes.
    fn frame_stats_tick(&mut self, ctx: &egui::Context, frame: &eframe::Frame) {
        let Some(st) = &mut self.frame_stats else {
            return;
        };
        self.shared.playing = true;
        if st.tick(ctx, frame, self.view.sample_count(), self.tool) {
            self.frame_stats = None;
        }
    }

    /// The side panel: the tool's tabs, then the tool.
    fn side_panel_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.tool, Tool::Trial, "Trial");
            ui.selectable_value(&mut self.tool, Tool::MarkerSet, "Marker set");
            ui.selectable_value(&mut self.tool, Tool::Detectors, "Detectors");
            ui.selectable_value(&mut self.tool, Tool::Adaptation, "Adaptation");
        });
        ui.separator();
        let s = &mut self.shared;
        match self.tool {
            Tool::Trial => trial_panel::ui(ui, s, &mut self.labelling),
            Tool::Detectors => {
                // Both ways: the comparison table is wider than the fixed side panel.
                egui::ScrollArea::both()
                    .id_salt("detectors")
                    .show(ui, |ui| {
                        let has_plates = s.loaded.as_ref().is_some_and(|l| l.has_plates());
                        let has_file = s.loaded.as_ref().is_some_and(|l| {
                            !crate::events::from_labels(&l.trial.events).is_empty()
                        });
                        let asked = self.detectors.ui(ui, has_plates, has_file);
                        if let Some(t) = asked.seek {
                            s.seek(t);
                        }
                        if let Some((method, events)) = asked.use_as_labels {
                            let source = format!("{method}'s events");
                            labelling::use_as_labels(s, &source, &events, self.detectors.use_mode);
                        }
                        ui.add_space(6.0);
                        plate_contacts::ui(ui, s, self.detectors.use_mode);
                    });
            }
            Tool::Adaptation => {
                egui::ScrollArea::vertical()
                    .id_salt("adaptation")
                    .show(ui, |ui| self.adaptation.ui(ui, s.analysed()));
            }
            Tool::MarkerSet => {
                egui::ScrollArea::vertical()
                    .id_salt("markerset")
                    .show(ui, |ui| self.markerset_panel.ui(ui, s));
            }
        }
    }

    fn menu_ui(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| self.file_menu_ui(ui));
            ui.menu_button("Labels", |ui| {
                labels_menu_ui(ui, &mut self.shared, &mut self.labelling);
            });
            ui.menu_button("View", |ui| {
                for v in ViewPreset::ALL {
                    if ui.button(v.name()).clicked() {
                        ui.close();
                        self.view.request = Some(v);
                    }
                }
                ui.separator();
                if ui
                    .add(egui::Button::new("Keyboard help").shortcut_text("F1"))
                    .clicked()
                {
                    ui.close();
                    self.help_open = true;
                }
            });
        });
    }

    /// File: open, the recent files, the sample, which dialog, quit.
    fn file_menu_ui(&mut self, ui: &mut egui::Ui) {
        if ui.button("Open…").clicked() {
            ui.close();
            self.shared.ask_file(Request::OpenTrial, "");
        }
        let recent = self.shared.settings.recent.clone();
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
                    self.shared.settings.recent.clear();
                }
            });
        });
        if ui.button("Open the embedded sample").clicked() {
            ui.close();
            self.open_sample();
        }
        ui.separator();
        ui.checkbox(
            &mut self.files.dialogs.builtin_only,
            "Use the window's own file dialog",
        )
        .on_hover_text(
            "instead of the desktop's (the XDG portal); used anyway when the desktop has none",
        );
        ui.separator();
        if ui
            .add(egui::Button::new("Quit").shortcut_text("Ctrl+Q"))
            .clicked()
        {
            ui.close();
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    /// The keyboard and mouse help (F1 or ?).
    fn help_ui(&mut self, ctx: &egui::Context) {
        if !self.help_open {
            return;
        }
        let mut open = true;
        egui::Window::new("Keyboard and mouse")
            .open(&mut open)
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
            .show(ctx, |ui| {
                egui::Grid::new("key_help").num_columns(2).show(ui, |ui| {
                    for (k, what) in keys::HELP_ROWS {
                        ui.monospace(*k);
                        ui.label(*what);
                        ui.end_row();
                    }
                });
            });
        if !open || ctx.input(|i| i.key_pressed(egui::Key::Escape)) {
            self.help_open = false;
        }
    }
}

/// Labels: undo, redo, the file's events, save as, import, export.
fn labels_menu_ui(ui: &mut egui::Ui, s: &mut Shared, labelling: &mut labelling::LabellingPanel) {
    let (can_undo, can_redo, events) = match &s.loaded {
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
        labelling::undo(s);
    }
    if ui
        .add_enabled(
            can_redo,
            egui::Button::new("Redo").shortcut_text("Ctrl+Shift+Z"),
        )
        .clicked()
    {
        ui.close();
        labelling::redo(s);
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
        labelling::import_file_events(s);
    }
    ui.separator();
    let (has_labels, c3d) = match &s.loaded {
        Some(l) => (
            !l.labels.labels().is_empty(),
            l.path
                .as_deref()
                .and_then(|p| p.extension())
                .is_some_and(|e| e.eq_ignore_ascii_case("c3d")),
        ),
        None => (false, false),
    };
    let stem = s.trial_stem();
    let items = [
        (
            "Save labels as…",
            Request::SaveLabelsAs,
            has_labels,
            format!("{stem}.locoproof.json"),
        ),
        (
            "Import labels from a session file…",
            Request::ImportLabels,
            s.loaded.is_some(),
            String::new(),
        ),
        (
            "Export labels as CSV…",
            Request::ExportLabelsCsv,
            has_labels,
            format!("{stem}-labels.csv"),
        ),
        (
            "Export labels as C3D events…",
            Request::ExportLabelsC3d,
            has_labels && c3d,
            format!("{stem}-events.c3d"),
        ),
    ];
    for (text, r, enabled, name) in items {
        let b = ui.add_enabled(enabled, egui::Button::new(text));
        let b = if r == Request::ExportLabelsC3d {
            b.on_disabled_hover_text("needs hand labels and a C3D trial")
        } else {
            b
        };
        if b.clicked() {
            ui.close();
            s.ask_file(r, &name);
        }
    }
    if ui
        .add_enabled(c3d, egui::Button::new("Write events into this C3D…"))
        .on_hover_text("the hand labels become the trial file's own EVENT group (asks first; a backup is kept)")
        .on_disabled_hover_text("needs a C3D trial")
        .clicked()
    {
        ui.close();
        labelling.confirm_write = true;
    }
}
