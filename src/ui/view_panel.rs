//! The 3D view's panel: the row over it (follow the subject, the view presets, the keys' help),
//! a line that says what is missing (no model, markers absent at this frame), and the view
//! itself ([`super::viewport::Viewport3d`], built at the first frame) with the trial's scene,
//! its model, and the adapted motion's ghost.

use eframe::egui;

use super::adaptation::Adaptation;
use super::frame_stats::FrameStats;
use super::state::Shared;
use super::{scene, viewport};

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

/// The 3D view's own state.
#[derive(Default)]
pub struct ViewPanel {
    pub viewport: Option<viewport::Viewport3d>,
    pub scene: crate::render::Scene,
    /// Multisampling of the 3D view (1 or 4); `None`: 4, or 1 on a software renderer (a CPU
    /// adapter such as llvmpipe, where 4× costs about twice the 3D pass).
    pub msaa: Option<u32>,
    /// The depth format of egui's own pass when the window gave it one: a single-sampled 3D
    /// view is then drawn straight into that pass. `None` (egui_kittest's pass has no depth):
    /// the view draws into a texture of its own.
    pub host_depth: Option<eframe::wgpu::TextureFormat>,
    /// A view preset to put the camera in at the next frame.
    pub request: Option<ViewPreset>,
}

impl ViewPanel {
    /// The row over the view: follow the subject, the presets; `true` when the keys' help
    /// was asked for.
    pub fn header_ui(&mut self, ui: &mut egui::Ui, s: &mut Shared) -> bool {
        let mut help = false;
        ui.horizontal(|ui| {
            ui.checkbox(&mut s.settings.follow, "follow the subject");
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
                    self.request = Some(v);
                }
            }
            ui.separator();
            help = ui.small_button("keys (F1)").clicked();
        });
        help
    }

    /// The 3D view of the trial on screen at the current time, with `ghost` (the adapted
    /// motion) when it is to be drawn; the time each part took goes to `stats`.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        frame: &eframe::Frame,
        s: &Shared,
        ghost: Option<&Adaptation>,
        stats: Option<&mut FrameStats>,
    ) {
        let Some(rs) = frame.wgpu_render_state() else {
            ui.label("3D view unavailable: no wgpu render state");
            return;
        };
        let current = s.frame();
        let Some(l) = &s.loaded else {
            ui.label(
                "Open a trial: File > Open…, File > Open Recent, or drop a file on the window.",
            );
            return;
        };
        let up = scene::up_axis(l.trial.vertical_axis);
        let (host_depth, msaa) = (self.host_depth, self.msaa);
        let vp = self.viewport.get_or_insert_with(|| {
            let mut cam = crate::render::OrbitCamera::new(up);
            cam.distance = 3.5;
            let software = rs.adapter.get_info().device_type == eframe::wgpu::DeviceType::Cpu;
            let samples = msaa.unwrap_or(if software {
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
        if let Some(v) = self.request.take() {
            look(vp, v, &l.facts.axes);
        }
        let started = std::time::Instant::now();
        scene::build_with(&mut self.scene, &l.trial, s.time_s, &l.facts.not_marker);
        if let Some(a) = l.analysed() {
            scene::add_model(&mut self.scene, a, current);
        }
        if let Some(a) = ghost {
            scene::add_ghost(&mut self.scene, &a.analysis, current);
        }
        let scene_ms = started.elapsed().as_secs_f64() * 1e3;
        vp.zoom_out = 1.0;
        if s.settings.follow {
            follow(vp, l, ghost, current);
        }
        vp.wait_for_gpu = stats.as_ref().is_some_and(|st| st.wait_for_gpu);
        let response = vp.viewport_ui(ui, rs, &self.scene);
        if let Some(pointer) = response.hover_pos().filter(|_| !response.dragged()) {
            // Only the point under the pointer is named (a trial draws 80 or more).
            let (frame, points) = hover_points(l, s.time_s);
            let at = viewport::nearest_on_screen(
                &vp.camera,
                vp.drawn_zoom_out(),
                response.rect,
                pointer,
                points.iter().map(|(_, p)| *p),
                HOVER_WITHIN_POINTS,
            );
            if let Some(i) = at {
                response.on_hover_text_at_pointer(point_text(l, frame, points[i].0));
            }
        }
        if let Some(st) = stats {
            st.scene_ms.push(scene_ms);
            st.viewport_ms.push(vp.last_frame_cpu_secs * 1e3);
            if vp.wait_for_gpu {
                st.gpu_ms.push(vp.last_gpu_wait_secs * 1e3);
            }
        }
    }

    /// The view's multisampling (0 before the view is built).
    pub fn sample_count(&self) -> u32 {
        self.viewport.as_ref().map_or(0, |v| v.sample_count())
    }
}

/// How near the pointer must be to a marker, joint or centre for its name to show, points.
const HOVER_WITHIN_POINTS: f32 = 8.0;

/// A point a hover may name: a skeleton's joint, a marker or one of the model's centres (their
/// indices).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HoverPoint {
    Joint(usize),
    Marker(usize),
    Centre(usize),
}

/// The points drawn at `time_s` that a hover names, with their positions (m, the file's axes):
/// the markers, or a skeleton's joints, then the model's articular centres; and the frame they
/// are at. Only the one under the pointer is named ([`point_text`]).
pub fn hover_points(
    l: &super::state::Loaded,
    time_s: f64,
) -> (usize, Vec<(HoverPoint, glam::Vec3)>) {
    let trial = &l.trial;
    let mut out = Vec::new();
    if trial.frames() == 0 {
        return (0, out);
    }
    let frame = (trial.frame_at(time_s).max(0) as usize).min(trial.frames() - 1);
    match &trial.skeleton {
        Some(sk) => {
            for j in 0..sk.joints.len() {
                let p = sk.world(frame, j).translation;
                out.push((HoverPoint::Joint(j), p.as_vec3()));
            }
        }
        None => {
            for m in 0..trial.markers.count() {
                if l.facts.not_marker.get(m).copied().flatten().is_some() {
                    continue;
                }
                let p = trial.markers.at(frame, m);
                if p.is_finite() {
                    out.push((HoverPoint::Marker(m), p.as_vec3()));
                }
            }
        }
    }
    if let Some(a) = l.analysed() {
        let c = &a.model.centres;
        if frame < c.frames {
            for k in 0..c.names.len() {
                let p = c.at(frame, k);
                if p.is_finite() {
                    out.push((HoverPoint::Centre(k), p.as_vec3()));
                }
            }
        }
    }
    (frame, out)
}

/// What a hover says of `point` at `frame`: a marker with the role the model read it as (and
/// how), or what its marker set reads it for, or that it has none; a joint or a centre by name;
/// each with its position (m, the file's axes).
pub fn point_text(l: &super::state::Loaded, frame: usize, point: HoverPoint) -> String {
    let trial = &l.trial;
    let at = |p: glam::DVec3| format!("{:.3}, {:.3}, {:.3} m", p.x, p.y, p.z);
    let a = l.analysed();
    match point {
        HoverPoint::Joint(j) => match &trial.skeleton {
            Some(sk) => format!(
                "joint {}: {}",
                sk.joints[j].name,
                at(sk.world(frame, j).translation)
            ),
            None => String::new(),
        },
        HoverPoint::Marker(m) => {
            let label = &trial.markers.labels[m];
            let found = a.and_then(|a| a.model.found.as_ref());
            let role = found
                .and_then(|f| f.labels.iter().find(|x| x.marker == m && &x.label == label))
                .map_or_else(
                    || match a.map(|a| uses(&a.model.set, label)) {
                        Some(u) if !u.is_empty() => {
                            format!(
                                ", in the {} set: {}",
                                a.map_or("", |a| &a.model.set.name),
                                u.join(", ")
                            )
                        }
                        _ => " (no role in the model)".to_string(),
                    },
                    |x| {
                        let side = match x.side {
                            crate::trial::Side::Left => " left",
                            crate::trial::Side::Right => " right",
                            crate::trial::Side::General => "",
                        };
                        format!(", {}{side}: {}", x.role, x.how)
                    },
                );
            format!("marker {label}{role}\n{}", at(trial.markers.at(frame, m)))
        }
        HoverPoint::Centre(k) => match a {
            Some(a) => {
                let c = &a.model.centres;
                format!(
                    "centre {} (the model's)\n{}",
                    c.names[k],
                    at(c.at(frame, k))
                )
            }
            None => String::new(),
        },
    }
}

/// Every point a hover may name at `time_s`, each with its text ([`hover_points`],
/// [`point_text`]).
pub fn point_names(l: &super::state::Loaded, time_s: f64) -> Vec<(String, glam::Vec3)> {
    let (frame, points) = hover_points(l, time_s);
    points
        .into_iter()
        .map(|(p, at)| (point_text(l, frame, p), at))
        .collect()
}

/// What a marker set reads `label` for: the pelvis, and each centre whose definition names it.
fn uses(set: &crate::model::markerset::MarkerSet, label: &str) -> Vec<String> {
    use crate::model::markerset::CentreDef;
    let mut out = Vec::new();
    if let Some(p) = &set.pelvis {
        if p.rasi == label || p.lasi == label || p.sacrum.iter().any(|x| x == label) {
            out.push("pelvis".to_string());
        }
    }
    for (name, def) in &set.centres {
        let named = match def {
            CentreDef::Mean { mean: l } | CentreDef::Cluster { cluster: l, .. } => {
                l.iter().any(|x| x == label)
            }
            CentreDef::First { first } => first.iter().any(|x| x == label),
            CentreDef::Hip { hip, .. } => hip == label,
            CentreDef::Lateral { lateral, .. } => lateral == label,
        };
        if named {
            out.push(name.clone());
        }
    }
    out
}

/// Puts the camera in a preset view of the trial's axes.
fn look(vp: &mut viewport::Viewport3d, v: ViewPreset, ax: &super::facts::WalkAxes) {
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

/// The camera aims at the subject's marker centroid. Following with a ghost: aim at the box
/// around both motions and stand back by as much as it is larger than the original's (the
/// user's own zoom is kept apart).
fn follow(
    vp: &mut viewport::Viewport3d,
    l: &super::state::Loaded,
    ghost: Option<&Adaptation>,
    current: usize,
) {
    let Some(mut c) = super::facts::marker_centroid(&l.trial, &l.facts.not_marker, current) else {
        return;
    };
    if let (Some(g), Some(o)) = (ghost, l.analysed()) {
        if let (Some((olo, ohi)), Some((glo, ghi))) = (
            scene::centres_bounds(&o.model.centres, current),
            scene::centres_bounds(&g.analysis.model.centres, current),
        ) {
            let (lo, hi) = (olo.min(glo), ohi.max(ghi));
            c += (lo + hi) / 2.0 - (olo + ohi) / 2.0;
            let ratio = (hi - lo).length() / (ohi - olo).length().max(1e-6);
            vp.zoom_out = (ratio as f32).clamp(1.0, 4.0);
        }
    }
    vp.camera.target = glam::Vec3::new(c.x as f32, c.y as f32, c.z as f32);
}

/// One line over the 3D view: a trial without a model says why (and the roles that are
/// missing); markers missing at this frame are counted, with a button to the first frame that
/// has them all.
pub fn status_ui(ui: &mut egui::Ui, s: &mut Shared) {
    let Some(l) = &s.loaded else { return };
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
    let frame = s.frame();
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
        s.seek(t);
    }
}
