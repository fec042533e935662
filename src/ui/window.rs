//! The window's frame: the panels in the order egui lays them out (menu, error banner,
//! timeline, side panel, plots, 3D view), the menu, the timeline panel, the 3D view's scene,
//! the quit question when labels are not saved, the keyboard help, the view presets, and the
//! check of the remembered layout at the first frame.

use eframe::egui;

use super::app::{App, Tool};
use super::dialog::Request;
use super::keys::KEY_HELP;
use super::{scene, timeline, viewport};

/// Camera views of the 3D scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewPreset {
    /// From the subject's right side (the sagittal plane).
    Sagittal,
    /// From in front (the frontal plane).
    Frontal,
    /// From above (the transverse plane).
    Top,
    /// The view the window opened with.
    Reset,
}

impl ViewPreset {
    pub const ALL: [ViewPreset; 4] = [
        ViewPreset::Sagittal,
        ViewPreset::Frontal,
        ViewPreset::Top,
        ViewPreset::Reset,
    ];
    pub fn name(self) -> &'static str {
        match self {
            ViewPreset::Sagittal => "sagittal",
            ViewPreset::Frontal => "frontal",
            ViewPreset::Top => "top",
            ViewPreset::Reset => "reset view",
        }
    }
}

/// The plot panel's height is kept between these (a remembered size outside them, such as
/// the 70 px left by an empty state, is replaced by the default).
const PLOT_MIN_HEIGHT: f32 = 150.0;
const PLOT_DEFAULT_HEIGHT: f32 = 260.0;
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
        self.quit_check(&ctx);
        self.dropped_files(&ctx);
        self.keys(&ctx);
        self.refresh_tools();
        self.frame_stats_tick(&ctx, frame);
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
                        ui.colored_label(
                            egui::Color32::LIGHT_RED,
                            super::plain(&format!("Error: {e}")),
                        );
                    });
                });
        }
        egui::Panel::bottom("timeline")
            .frame(side_frame(&ctx))
            .show(ui, |ui| self.timeline_ui(ui));
        egui::Panel::left("summary")
            .frame(side_frame(&ctx))
            .resizable(false)
            .exact_size(SIDE_WIDTH)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.selectable_value(&mut self.tool, Tool::Trial, "Trial");
                    ui.selectable_value(&mut self.tool, Tool::MarkerSet, "Marker set");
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
                    Tool::MarkerSet => {
                        egui::ScrollArea::vertical()
                            .id_salt("markerset")
                            .show(ui, |ui| self.markerset_ui(ui));
                    }
                }
            });
        // What the side panel changed, before the plots and the 3D view use it (the timeline,
        // drawn before, catches up at the next frame).
        if self.refresh_tools() {
            ctx.request_repaint();
        }
        let plots = egui::Panel::bottom("plots")
            .frame(side_frame(&ctx))
            .resizable(true)
            .default_size(PLOT_DEFAULT_HEIGHT)
            .min_size(PLOT_MIN_HEIGHT)
            .show(ui, |ui| self.grf_plot_ui(ui));
        self.plot_panel = Some(plots.response.rect);
        egui::CentralPanel::default()
            .frame(central_frame(&ctx))
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.checkbox(&mut self.settings.follow, "follow the subject");
                    ui.separator();
                    for v in ViewPreset::ALL {
                        let b = ui.small_button(v.name());
                        let b = if v == ViewPreset::Reset {
                            b.on_hover_text(
                                "the view the window opened with (also a double-click on the view)",
                            )
                        } else {
                            b
                        };
                        if b.clicked() {
                            self.view_request = Some(v);
                        }
                    }
                    ui.separator();
                    if ui.small_button("keys (F1)").clicked() {
                        self.help_open = true;
                    }
                });
                self.view_status_ui(ui);
                self.viewport_ui(ui, frame);
            });
        self.dialogs_ui(&ctx);
        self.quit_ui(&ctx);
        self.help_ui(&ctx);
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

/// At the first frame: a remembered panel size that is not sane (a plot area of 70 px after an
/// empty state, a side panel wider than the window) is forgotten, so the default is used.
fn check_layout(ui: &egui::Ui) {
    let ctx = ui.ctx();
    let window = ctx.content_rect().size();
    for (id, min, extent, horizontal) in [
        ("plots", PLOT_MIN_HEIGHT, window.y, false),
        ("summary", SIDE_MIN_WIDTH, window.x, true),
    ] {
        // The panels' ids: the root's scope with the panel's salt (as egui makes them).
        let id = ui.scope_id().with_salt(egui::IdSalt::new(id));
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

/// A side, top or bottom panel's frame without its fill (the window is cleared to that colour).
fn side_frame(ctx: &egui::Context) -> egui::Frame {
    egui::Frame::side_top_panel(&ctx.global_style()).fill(egui::Color32::TRANSPARENT)
}

/// The central panel's frame without its fill.
fn central_frame(ctx: &egui::Context) -> egui::Frame {
    egui::Frame::central_panel(&ctx.global_style()).fill(egui::Color32::TRANSPARENT)
}

impl App {
    fn menu_ui(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open…").clicked() {
                    ui.close();
                    self.ask_file(ui.ctx(), Request::OpenTrial, "");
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
                ui.checkbox(
                    &mut self.dialogs.builtin_only,
                    "Use the window's own file dialog",
                )
                .on_hover_text("instead of the desktop's (the XDG portal); used anyway when the desktop has none");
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
                ui.separator();
                let (has_labels, c3d) = match &self.loaded {
                    Some(l) => (
                        !l.labels.labels().is_empty(),
                        l.path
                            .as_deref()
                            .and_then(|p| p.extension())
                            .is_some_and(|e| e.eq_ignore_ascii_case("c3d")),
                    ),
                    None => (false, false),
                };
                let stem = self.trial_stem();
                let items = [
                    ("Save labels as…", Request::SaveLabelsAs, has_labels, format!("{stem}.locoproof.json")),
                    ("Import labels from a session file…", Request::ImportLabels, self.loaded.is_some(), String::new()),
                    ("Export labels as CSV…", Request::ExportLabelsCsv, has_labels, format!("{stem}-labels.csv")),
                    ("Export labels as C3D events…", Request::ExportLabelsC3d, has_labels && c3d, format!("{stem}-events.c3d")),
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
                        self.ask_file(ui.ctx(), r, &name);
                    }
                }
            });
            ui.menu_button("View", |ui| {
                for v in ViewPreset::ALL {
                    if ui.button(v.name()).clicked() {
                        ui.close();
                        self.view_request = Some(v);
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
            let before = (l.labels.save_error.clone(), l.labels.conflict.clone());
            let out = timeline::label_track_ui(
                ui,
                &mut l.labels,
                (t0, t1),
                now,
                &snap,
                timeline::ExtraRows {
                    file_events: &l.trial.events,
                    contacts: &l.facts.plate_contacts,
                    bouts: match &l.analysis {
                        Some(Ok(a)) => &a.bouts,
                        _ => &[],
                    },
                },
            );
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
            if (l.labels.save_error.clone(), l.labels.conflict.clone()) != before {
                self.after_edit();
            }
        }
        let analysis = self.loaded.as_ref().and_then(|l| l.analysis.as_ref());
        if let (Some(Ok(a)), false) = (analysis, self.tool == Tool::Detectors) {
            // The laws of physics, as tracks: what each judged, near its bound, and fails (the
            // detector panel has its own track there).
            let rows: Vec<timeline::PhysicsRow<'_>> = a
                .validation
                .checks
                .iter()
                .filter(|c| c.family() == crate::dynamics::verdict::Family::Physics)
                .map(|c| timeline::PhysicsRow {
                    name: c.id.short_name(),
                    what: &c.name,
                    checked: &c.frames,
                    borderline: &c.borderline,
                    failing: &c.failing,
                })
                .collect();
            if let Some(t) = timeline::physics_track_ui(ui, &rows, &a.time_s, (t0, t1), now) {
                self.time_s = t;
                self.playing = false;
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
            ui.label(egui::RichText::new(super::plain(n)).small());
        }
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
        if let Some(v) = self.view_request.take() {
            let ax = &l.facts.axes;
            let f = |v: glam::DVec3| glam::Vec3::new(v.x as f32, v.y as f32, v.z as f32);
            match v {
                ViewPreset::Sagittal => vp.camera.look_from(f(ax.right)),
                ViewPreset::Frontal => vp.camera.look_from(f(ax.forward)),
                ViewPreset::Top => {
                    vp.camera.look_from(f(ax.right));
                    vp.camera.look_from(f(ax.up));
                }
                ViewPreset::Reset => vp.reset_camera(),
            }
        }
        let started = std::time::Instant::now();
        scene::build_with(&mut self.scene, &l.trial, self.time_s, &l.facts.not_marker);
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
            if let Some(mut c) =
                super::facts::marker_centroid(&l.trial, &l.facts.not_marker, current)
            {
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

    fn detectors_ui(&mut self, ui: &mut egui::Ui) {
        let has_plates = self
            .loaded
            .as_ref()
            .is_some_and(|l| !l.trial.ground_reactions.is_empty());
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
}

impl App {
    /// The trial's file name without its extension, for proposed file names.
    pub(super) fn trial_stem(&self) -> String {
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

    /// How many labels would be lost on quitting now (none when they are saved, or a copy
    /// was saved with Save labels as… since the last change).
    pub fn unsaved_labels(&self) -> usize {
        match &self.loaded {
            Some(l) if l.labels.unsaved => {
                let copied = self
                    .labels_copied_to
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
    fn quit_check(&mut self, ctx: &egui::Context) {
        let closing = ctx.input(|i| i.viewport().close_requested());
        if closing && !self.quit_confirmed && self.unsaved_labels() > 0 {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.asking_to_quit = true;
        }
    }

    /// The quit question: save the labels as…, write them beside the session, quit without
    /// saving, or stay.
    fn quit_ui(&mut self, ctx: &egui::Context) {
        if !self.asking_to_quit {
            return;
        }
        if self.unsaved_labels() == 0 {
            // Saved meanwhile (Save labels as…): quit as asked.
            self.asking_to_quit = false;
            self.quit_confirmed = true;
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            return;
        }
        let n = self.unsaved_labels();
        let why = self
            .loaded
            .as_ref()
            .map(|l| l.labels.status())
            .unwrap_or_default();
        let stem = self.trial_stem();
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
                        self.ask_file(
                            ctx,
                            Request::SaveLabelsAs,
                            &format!("{stem}.locoproof.json"),
                        );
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
                    for (k, what) in super::keys::HELP_ROWS {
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

    /// The marker-set panel, and what it asks for.
    fn markerset_ui(&mut self, ui: &mut egui::Ui) {
        use super::markerset_panel::PanelAction;
        let Some(l) = &self.loaded else { return };
        let in_use = self.markerset.is_some();
        let action = self.markerset_panel.panel_ui(ui, &l.trial, in_use);
        let stem = self.trial_stem();
        match action {
            PanelAction::None => {}
            PanelAction::Use(set) => {
                self.markerset = Some(*set);
                self.analyse();
                self.notice = Some("analysed again with the marker-set panel's set".into());
            }
            PanelAction::Save => {
                self.ask_file(
                    ui.ctx(),
                    Request::SaveMarkerSet,
                    &format!("{stem}-markerset.json"),
                );
            }
            PanelAction::Open => self.ask_file(ui.ctx(), Request::OpenMarkerSet, ""),
            PanelAction::Reset => {
                if self.markerset.take().is_some() {
                    self.analyse();
                }
            }
        }
    }

    /// Writes the marker-set panel's set.
    pub(super) fn save_marker_set(&mut self, to: &std::path::Path) -> Result<String, String> {
        match &self.markerset_panel.built {
            Some(Ok((set, _))) => {
                let json = super::markerset_panel::MarkerSetPanel::json(set)?;
                crate::io::write_atomic(to, json.as_bytes()).map_err(|e| e.to_string())?;
                Ok(format!(
                    "wrote the marker set to {} (locoproof model FILE --markerset {})",
                    to.display(),
                    to.display()
                ))
            }
            Some(Err(r)) => Err(format!("no marker set to save: {r}")),
            None => Err("no marker set to save".into()),
        }
    }

    /// Analyses the trial with a marker-set file.
    pub(super) fn use_marker_set_file(&mut self, path: &std::path::Path) {
        let read = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))
            .and_then(|t| {
                crate::model::markerset::MarkerSet::parse(&t, &path.display().to_string())
                    .map_err(|e| e.to_string())
            });
        match read {
            Ok(set) => {
                self.notice = Some(format!("analysed again with {}", path.display()));
                self.markerset = Some(set);
                self.analyse();
            }
            Err(e) => self.error = Some(e),
        }
    }
}

impl App {
    /// One line over the 3D view: a trial without a model says why (and the roles that are
    /// missing); markers missing at this frame are counted, with a button to the first frame
    /// that has them all.
    fn view_status_ui(&mut self, ui: &mut egui::Ui) {
        let Some(l) = &self.loaded else { return };
        let warn = egui::Color32::from_rgb(255, 170, 90);
        if let Some(r) = &l.refusal {
            ui.colored_label(
                warn,
                super::plain(&format!(
                    "No model: the trial lacks {}. Shown: markers, plates, COP, measured GRF and plate contacts.",
                    r.missing.join("; ")
                )),
            )
            .on_hover_text(format!("labels that play a role: {}", r.tried.join(" ")));
        } else if let Some(Err(e)) = &l.analysis {
            ui.colored_label(warn, super::plain(&format!("No model: {e}")));
        }
        let f = &l.facts;
        if f.markers == 0 || l.trial.skeleton.is_some() {
            return;
        }
        let frame = self.frame();
        let here = f.present.get(frame).copied().unwrap_or(0) as usize;
        if here == f.markers {
            return;
        }
        let target = f.first_full_frame.or(f.fullest_frame);
        let span = |frames: &[u32]| {
            let a = frames.iter().position(|&n| n > 0)?;
            let b = frames.iter().rposition(|&n| n > 0)?;
            Some((l.trial.frame_time_s(a), l.trial.frame_time_s(b)))
        };
        let text = if here == 0 {
            match span(&f.present) {
                Some((a, b)) => {
                    format!("No markers at this frame (markers from {a:.3} s to {b:.3} s)")
                }
                None => "No markers at this frame".to_string(),
            }
        } else {
            format!(
                "{} of {} markers missing at this frame",
                f.markers - here,
                f.markers
            )
        };
        let mut go = None;
        ui.horizontal(|ui| {
            ui.colored_label(warn, text);
            if let Some(t) = target {
                let what = if f.first_full_frame.is_some() {
                    "Go to the first full frame"
                } else {
                    "Go to the fullest frame"
                };
                if ui
                    .small_button(format!("{what} ({:.3} s)", l.trial.frame_time_s(t)))
                    .clicked()
                {
                    go = Some(l.trial.frame_time_s(t));
                }
            }
        });
        if let Some(t) = go {
            self.time_s = t;
            self.playing = false;
        }
    }
}
