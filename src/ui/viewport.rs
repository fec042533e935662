//! The egui bridge of the 3D viewport: input → [`OrbitCamera`], [`ViewportRenderer`] → image.
//!
//! Two ways to show the scene:
//! - **In egui's pass** ([`Viewport3d::in_host_pass`], the application's default with one sample):
//!   a paint callback draws the prepared scene straight into egui's render pass, which eframe
//!   gives a depth buffer. No texture of its own, no copy: on a software renderer (llvmpipe)
//!   showing a separate texture cost as much as drawing the scene (about 15 ms of a frame).
//! - **Into its own texture** ([`Viewport3d::with_sample_count`], for 4× multisampling, and
//!   where the host pass has no depth buffer, as in egui_kittest): colour + depth textures,
//!   submitted on the shared queue before egui's own submission of the frame; the texture is
//!   registered once with egui-wgpu's renderer (re-registered when it is re-created at a new
//!   size) and shown as an `egui::Image`.
//!
//! Mouse: left-drag orbits, right- or middle-drag (or shift + left-drag) pans, the wheel (or a
//! pinch) zooms, a double-click resets the camera.

use std::sync::{Arc, Mutex};

use eframe::egui;
use eframe::egui_wgpu;
use eframe::wgpu;

use crate::render::{OrbitCamera, Scene, ViewportRenderer, EGUI_COLOR_FORMAT};

/// Orbit speed (radians per point dragged).
const ORBIT_RAD_PER_POINT: f32 = 0.008;
/// Zoom per point of wheel scroll (distance × `exp(-k · points)`).
const ZOOM_PER_SCROLL_POINT: f32 = 0.0015;

/// Where a world point lands in the view `rect` seen by `camera` (with `zoom_out`, as drawn);
/// `None` behind the eye or past the far plane.
pub fn to_screen(
    camera: &OrbitCamera,
    zoom_out: f32,
    rect: egui::Rect,
    p: glam::Vec3,
) -> Option<egui::Pos2> {
    let mut camera = *camera;
    camera.distance *= zoom_out;
    let ndc = camera.project_to_ndc(p, rect.width() / rect.height().max(1.0))?;
    (0.0..=1.0).contains(&ndc.z).then(|| {
        egui::pos2(
            rect.left() + (ndc.x + 1.0) * 0.5 * rect.width(),
            rect.top() + (1.0 - ndc.y) * 0.5 * rect.height(),
        )
    })
}

/// The index of the point of `points` nearest to `pointer` on the screen, within `within`
/// points, and the nearest to the eye among those as near (a marker in front hides one behind).
pub fn nearest_on_screen(
    camera: &OrbitCamera,
    zoom_out: f32,
    rect: egui::Rect,
    pointer: egui::Pos2,
    points: impl IntoIterator<Item = glam::Vec3>,
    within: f32,
) -> Option<usize> {
    let eye = {
        let mut c = *camera;
        c.distance *= zoom_out;
        c.eye_in_world()
    };
    let mut best: Option<(usize, f32, f32)> = None;
    for (i, p) in points.into_iter().enumerate() {
        if !p.is_finite() {
            continue;
        }
        let Some(at) = to_screen(camera, zoom_out, rect, p) else {
            continue;
        };
        let d = at.distance(pointer);
        if d > within {
            continue;
        }
        let depth = (p - eye).length();
        // Nearer on screen wins; within a pixel, nearer to the eye.
        let better = best.is_none_or(|(_, bd, bz)| d + 1.0 < bd || (d < bd + 1.0 && depth < bz));
        if better {
            best = Some((i, d, depth));
        }
    }
    best.map(|(i, _, _)| i)
}

/// A 3D viewport widget: owns the renderer, its egui texture id and the camera.
pub struct Viewport3d {
    /// Shared with the paint callback when the scene is drawn into egui's pass.
    renderer: Arc<Mutex<ViewportRenderer>>,
    /// Drawn into egui's own pass (a paint callback) instead of a texture of its own.
    in_host_pass: bool,
    texture: Option<(egui::TextureId, u64)>,
    pub camera: OrbitCamera,
    home_camera: OrbitCamera,
    /// CPU time of the last `prepare` + `render` recording + submit (seconds).
    pub last_frame_cpu_secs: f64,
    /// Measure: wait for the device after each submit and keep the wait in
    /// [`Self::last_gpu_wait_secs`] (serialises the frame; for `--frame-stats` only; not
    /// available when drawing into egui's pass, whose submission egui makes).
    pub wait_for_gpu: bool,
    /// The last wait for the 3D pass to finish on the device (seconds), with `wait_for_gpu`.
    pub last_gpu_wait_secs: f64,
    /// The view stands back by this factor from the camera's distance (≥ 1), without changing
    /// the camera the user moves.
    pub zoom_out: f32,
}

/// The paint callback that draws the prepared scene into egui's render pass.
struct HostPassCallback(Arc<Mutex<ViewportRenderer>>);

impl egui_wgpu::CallbackTrait for HostPassCallback {
    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        _resources: &egui_wgpu::CallbackResources,
    ) {
        // A poisoned lock means a panic elsewhere already; draw nothing rather than panic.
        if let Ok(renderer) = self.0.lock() {
            renderer.draw(render_pass);
        }
    }
}

impl Viewport3d {
    pub fn new(render_state: &egui_wgpu::RenderState, camera: OrbitCamera) -> Self {
        Self::with_sample_count(render_state, camera, crate::render::DEFAULT_SAMPLE_COUNT)
    }

    /// [`Self::new`] with multisampling `sample_count` (1 or 4), into a texture of its own.
    pub fn with_sample_count(
        render_state: &egui_wgpu::RenderState,
        camera: OrbitCamera,
        sample_count: u32,
    ) -> Self {
        let renderer = ViewportRenderer::with_sample_count(
            &render_state.device,
            EGUI_COLOR_FORMAT,
            sample_count,
        );
        Self::with_renderer(renderer, false, camera)
    }

    /// A viewport drawn straight into egui's render pass, which must have a depth buffer of
    /// `depth_format` and a single sample (eframe's `depth_buffer` and `multisampling`).
    pub fn in_host_pass(
        render_state: &egui_wgpu::RenderState,
        camera: OrbitCamera,
        depth_format: wgpu::TextureFormat,
    ) -> Self {
        let renderer = ViewportRenderer::for_host_pass(
            &render_state.device,
            render_state.target_format,
            depth_format,
            1,
        );
        Self::with_renderer(renderer, true, camera)
    }

    fn with_renderer(renderer: ViewportRenderer, in_host_pass: bool, camera: OrbitCamera) -> Self {
        Self {
            renderer: Arc::new(Mutex::new(renderer)),
            in_host_pass,
            texture: None,
            camera,
            home_camera: camera,
            last_frame_cpu_secs: 0.0,
            wait_for_gpu: false,
            last_gpu_wait_secs: 0.0,
            zoom_out: 1.0,
        }
    }

    /// Back to the camera the view opened with.
    pub fn reset_camera(&mut self) {
        self.camera = self.home_camera;
    }

    /// Multisampling of the view (1 or 4).
    pub fn sample_count(&self) -> u32 {
        self.renderer.lock().map_or(0, |r| r.sample_count())
    }

    /// The zoom-out factor the view is drawn with (see [`Self::zoom_out`]).
    pub fn drawn_zoom_out(&self) -> f32 {
        self.zoom_out
    }

    /// Whether the view is drawn into egui's pass rather than shown as a texture.
    pub fn in_host_pass_mode(&self) -> bool {
        self.in_host_pass
    }

    /// Fills the available space with the rendered `scene` and handles the camera controls.
    pub fn viewport_ui(
        &mut self,
        ui: &mut egui::Ui,
        render_state: &egui_wgpu::RenderState,
        scene: &Scene,
    ) -> egui::Response {
        let size = ui.available_size().max(egui::vec2(16.0, 16.0));
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
        self.handle_input(ui, &response, rect);

        let ppp = ui.pixels_per_point();
        let size_px = [
            (rect.width() * ppp).round() as u32,
            (rect.height() * ppp).round() as u32,
        ];
        let started = std::time::Instant::now();
        let device = &render_state.device;
        let mut camera = self.camera;
        camera.distance *= self.zoom_out;
        let Ok(mut renderer) = self.renderer.lock() else {
            return response;
        };
        // The window's own colour behind the scene on both paths: in egui's pass nothing else
        // is affordable on a software renderer (a fill of the view costs 2–3 ms there).
        renderer.set_background_color(ui.visuals().panel_fill.to_normalized_gamma_f32());
        // The uploads land before egui's submission of this frame, which the callback joins.
        renderer.prepare(device, &render_state.queue, scene, &camera, size_px);
        if self.in_host_pass {
            drop(renderer);
            self.last_frame_cpu_secs = started.elapsed().as_secs_f64();
            ui.painter().add(egui_wgpu::Callback::new_paint_callback(
                rect,
                HostPassCallback(Arc::clone(&self.renderer)),
            ));
            return response;
        }
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("viewport_3d"),
        });
        renderer.render(&mut encoder);
        render_state.queue.submit([encoder.finish()]);
        self.last_frame_cpu_secs = started.elapsed().as_secs_f64();
        if self.wait_for_gpu {
            let waited = std::time::Instant::now();
            // A failed wait only leaves the figure at what was measured.
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
            self.last_gpu_wait_secs = waited.elapsed().as_secs_f64();
        }

        let generation = renderer.target_generation();
        let Some(view) = renderer.color_view() else {
            return response;
        };
        let mut egui_renderer = render_state.renderer.write();
        let id = match self.texture {
            Some((id, registered)) if registered == generation => id,
            Some((id, _)) => {
                egui_renderer.update_egui_texture_from_wgpu_texture(
                    device,
                    view,
                    wgpu::FilterMode::Linear,
                    id,
                );
                id
            }
            None => egui_renderer.register_native_texture(device, view, wgpu::FilterMode::Linear),
        };
        drop(egui_renderer);
        drop(renderer);
        self.texture = Some((id, generation));

        egui::Image::from_texture(egui::load::SizedTexture::new(id, rect.size()))
            .paint_at(ui, rect);
        response
    }

    fn handle_input(&mut self, ui: &egui::Ui, response: &egui::Response, rect: egui::Rect) {
        let delta = response.drag_delta();
        let shift = ui.input(|i| i.modifiers.shift);
        let panning = response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
            || (shift && response.dragged_by(egui::PointerButton::Primary));
        if panning {
            let height = rect.height().max(1.0);
            self.camera.pan(delta.x / height, delta.y / height);
        } else if response.dragged_by(egui::PointerButton::Primary) {
            self.camera.orbit(
                -delta.x * ORBIT_RAD_PER_POINT,
                delta.y * ORBIT_RAD_PER_POINT,
            );
        }
        if response.double_clicked() {
            self.camera = self.home_camera;
        }
        if response.hovered() {
            let (scroll, pinch) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            let mut factor = (-scroll * ZOOM_PER_SCROLL_POINT).exp();
            if pinch > 0.0 {
                factor /= pinch;
            }
            if (factor - 1.0).abs() > 1e-6 {
                self.camera.zoom(factor);
            }
        }
    }

    /// Frees the egui texture; call before dropping the widget if the app keeps running.
    pub fn free_texture(&mut self, render_state: &egui_wgpu::RenderState) {
        if let Some((id, _)) = self.texture.take() {
            render_state.renderer.write().free_texture(&id);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The target lands at the view's centre; a point to the camera's right lands right of it;
    /// the nearest of two points under the pointer is found, none when the pointer is away.
    #[test]
    fn points_land_where_the_camera_sees_them() {
        let camera = OrbitCamera::new(crate::render::UpAxis::Z);
        let rect = egui::Rect::from_min_size(egui::pos2(100.0, 50.0), egui::vec2(400.0, 300.0));
        let centre = to_screen(&camera, 1.0, rect, camera.target).unwrap();
        assert!(centre.distance(rect.center()) < 0.5, "{centre:?}");
        let (right, _) = camera.screen_axes_in_world();
        let east = to_screen(&camera, 1.0, rect, camera.target + right * 0.2).unwrap();
        assert!(
            east.x > centre.x + 5.0 && (east.y - centre.y).abs() < 0.5,
            "{east:?}"
        );
        let points = [camera.target + right * 0.2, camera.target];
        assert_eq!(
            nearest_on_screen(&camera, 1.0, rect, centre, points, 8.0),
            Some(1)
        );
        assert_eq!(
            nearest_on_screen(&camera, 1.0, rect, east, points, 8.0),
            Some(0)
        );
        let away = egui::pos2(rect.left() + 2.0, rect.top() + 2.0);
        assert_eq!(
            nearest_on_screen(&camera, 1.0, rect, away, points, 8.0),
            None
        );
    }
}
