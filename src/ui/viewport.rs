//! The egui bridge of the 3D viewport: input → [`OrbitCamera`], [`ViewportRenderer`] → image.
//!
//! The renderer draws into its own colour + depth texture, submitted on the shared queue before
//! egui's own submission of the frame; the texture is registered once with egui-wgpu's renderer
//! (and re-registered when it is re-created at a new size) and shown as an `egui::Image`.
//!
//! Mouse: left-drag orbits, right- or middle-drag (or shift + left-drag) pans, the wheel (or a
//! pinch) zooms, a double-click resets the camera.

use eframe::egui;
use eframe::egui_wgpu;
use eframe::wgpu;

use crate::render::{OrbitCamera, Scene, ViewportRenderer, EGUI_COLOR_FORMAT};

/// Orbit speed (radians per point dragged).
const ORBIT_RAD_PER_POINT: f32 = 0.008;
/// Zoom per point of wheel scroll (distance × `exp(-k · points)`).
const ZOOM_PER_SCROLL_POINT: f32 = 0.0015;

/// A 3D viewport widget: owns the renderer, its egui texture id and the camera.
pub struct Viewport3d {
    renderer: ViewportRenderer,
    texture: Option<(egui::TextureId, u64)>,
    pub camera: OrbitCamera,
    home_camera: OrbitCamera,
    /// CPU time of the last `prepare` + `render` recording + submit (seconds).
    pub last_frame_cpu_secs: f64,
    /// Measure: wait for the device after each submit and keep the wait in
    /// [`Self::last_gpu_wait_secs`] (serialises the frame; for `--frame-stats` only).
    pub wait_for_gpu: bool,
    /// The last wait for the 3D pass to finish on the device (seconds), with `wait_for_gpu`.
    pub last_gpu_wait_secs: f64,
    /// The view stands back by this factor from the camera's distance (≥ 1), without changing
    /// the camera the user moves.
    pub zoom_out: f32,
}

impl Viewport3d {
    pub fn new(render_state: &egui_wgpu::RenderState, camera: OrbitCamera) -> Self {
        Self::with_sample_count(render_state, camera, crate::render::DEFAULT_SAMPLE_COUNT)
    }

    /// [`Self::new`] with multisampling `sample_count` (1 or 4).
    pub fn with_sample_count(
        render_state: &egui_wgpu::RenderState,
        camera: OrbitCamera,
        sample_count: u32,
    ) -> Self {
        Self {
            renderer: ViewportRenderer::with_sample_count(
                &render_state.device,
                EGUI_COLOR_FORMAT,
                sample_count,
            ),
            texture: None,
            camera,
            home_camera: camera,
            last_frame_cpu_secs: 0.0,
            wait_for_gpu: false,
            last_gpu_wait_secs: 0.0,
            zoom_out: 1.0,
        }
    }

    pub fn renderer(&self) -> &ViewportRenderer {
        &self.renderer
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
        self.renderer
            .prepare(device, &render_state.queue, scene, &camera, size_px);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("viewport_3d"),
        });
        self.renderer.render(&mut encoder);
        render_state.queue.submit([encoder.finish()]);
        self.last_frame_cpu_secs = started.elapsed().as_secs_f64();
        if self.wait_for_gpu {
            let waited = std::time::Instant::now();
            // A failed wait only leaves the figure at what was measured.
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
            self.last_gpu_wait_secs = waited.elapsed().as_secs_f64();
        }

        let generation = self.renderer.target_generation();
        let view = self.renderer.color_view();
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
