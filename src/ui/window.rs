//! The window's frame: the panels in the order egui lays them out (menu, error banner,
//! timeline, side panel, plots, 3D view), the menu, the timeline panel, the 3D view's scene.

use eframe::egui;

use super::app::{App, Tool};
use super::keys::KEY_HELP;
use super::{scene, timeline, viewport};

impl eframe::App for App {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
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

impl App {
    fn menu_ui(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open…").clicked() {
                    ui.close();
                    self.open_dialog();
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
}
