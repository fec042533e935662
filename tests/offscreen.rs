#![cfg(feature = "gui")]
//! Headless renders on a software adapter (lavapipe), read back and checked pixel by pixel.
//!
//! No window and no display are needed. Without any adapter the tests fail with a message
//! saying what to install, unless `LOCOPROOF_SKIP_GPU=1` (then they print SKIPPED and pass).

#[path = "gpu/mod.rs"]
mod gpu;

use eframe::wgpu;
use glam::Vec3;
use gpu::{gpu_or_skip, read_texture_4x8, Gpu};
use locoproof::render::{
    Cylinder, OrbitCamera, Scene, Sphere, UpAxis, ViewportRenderer, EGUI_COLOR_FORMAT,
};

const SIZE: [u32; 2] = [96, 64];
const BACKGROUND: [f32; 4] = [0.05, 0.06, 0.08, 1.0];
const RED: [f32; 4] = [0.9, 0.1, 0.1, 1.0];

fn camera() -> OrbitCamera {
    OrbitCamera {
        target: Vec3::ZERO,
        distance: 2.0,
        ..OrbitCamera::new(UpAxis::Z)
    }
}

fn red_cylinder() -> Cylinder {
    Cylinder {
        start: [0.0, 0.0, -0.3],
        end: [0.0, 0.0, 0.3],
        radius: 0.15,
        color: RED,
    }
}

/// The red cylinder at the target with a blue sphere behind it (seen from the camera), drawn
/// after it: only the depth test keeps the cylinder in front.
fn cylinder_before_sphere() -> Scene {
    let away_from_eye = -camera().target_to_eye_dir();
    Scene {
        cylinders: vec![red_cylinder()],
        spheres: vec![Sphere {
            center: (away_from_eye * 0.5).into(),
            radius: 0.5,
            color: [0.1, 0.2, 0.95, 1.0],
        }],
        ..Scene::default()
    }
}

/// Renders `scene` once and returns the texels (RGBA8, row-major, top row first).
fn render(gpu: &Gpu, renderer: &mut ViewportRenderer, scene: &Scene) -> Vec<u8> {
    renderer.set_background_color(BACKGROUND);
    renderer.prepare(&gpu.device, &gpu.queue, scene, &camera(), SIZE);
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    renderer.render(&mut encoder);
    gpu.queue.submit([encoder.finish()]);
    let texture = renderer
        .color_texture()
        .expect("a renderer with its own targets has a colour texture");
    read_texture_4x8(gpu, texture)
}

fn pixel(texels: &[u8], x: u32, y: u32) -> [u8; 4] {
    let i = ((y * SIZE[0] + x) * 4) as usize;
    [texels[i], texels[i + 1], texels[i + 2], texels[i + 3]]
}

fn assert_is_background(p: [u8; 4], what: &str) {
    let expected = BACKGROUND.map(|c| (c * 255.0).round() as i32);
    for (got, want) in p.iter().zip(expected) {
        assert!(
            (i32::from(*got) - want).abs() <= 2,
            "{what}: {p:?} is not the background {expected:?}"
        );
    }
}

/// The basic contract: a red cylinder at the target shows red at the centre of the image, the
/// corners keep the clear colour, and the texture is opaque. Checked with and without MSAA
/// (the 4× path resolves into the sampled texture, the 1× path draws into it directly).
#[test]
fn red_cylinder_at_centre_on_dark_background() {
    let Some(gpu) = gpu_or_skip("red_cylinder_at_centre_on_dark_background") else {
        return;
    };
    for samples in [4, 1] {
        let mut renderer =
            ViewportRenderer::with_sample_count(&gpu.device, EGUI_COLOR_FORMAT, samples);
        let scene = Scene {
            cylinders: vec![red_cylinder()],
            ..Scene::default()
        };
        let texels = render(&gpu, &mut renderer, &scene);
        assert_eq!(renderer.instance_count(), 1);

        let [r, g, b, a] = pixel(&texels, SIZE[0] / 2, SIZE[1] / 2);
        assert!(
            r > 100 && r > 2 * g.max(b) && a == 255,
            "{samples}× MSAA: centre pixel {:?} is not reddish",
            [r, g, b, a]
        );
        for (x, y) in [
            (0, 0),
            (SIZE[0] - 1, 0),
            (0, SIZE[1] - 1),
            (SIZE[0] - 1, SIZE[1] - 1),
        ] {
            assert_is_background(
                pixel(&texels, x, y),
                &format!("{samples}× corner ({x}, {y})"),
            );
        }
    }
}

/// Catches a missing or misconfigured depth buffer: a blue sphere *behind* the red cylinder is
/// drawn after it (spheres follow cylinders), so without depth testing it would cover it.
#[test]
fn nearer_cylinder_hides_sphere_drawn_after_it() {
    let Some(gpu) = gpu_or_skip("nearer_cylinder_hides_sphere_drawn_after_it") else {
        return;
    };
    let mut renderer = ViewportRenderer::new(&gpu.device, EGUI_COLOR_FORMAT);
    let scene = cylinder_before_sphere();
    let texels = render(&gpu, &mut renderer, &scene);
    let [r, g, b, _] = pixel(&texels, SIZE[0] / 2, SIZE[1] / 2);
    assert!(
        r > 2 * b.max(g),
        "centre {:?}: the sphere behind shows through",
        [r, g, b]
    );
    // Beside the cylinder the sphere must be visible.
    let [r, _, b, _] = pixel(&texels, SIZE[0] / 2 + 10, SIZE[1] / 2);
    assert!(
        b > 2 * r,
        "beside the cylinder {:?}: the sphere is missing",
        [r, b]
    );
}

/// The same scene at the same size, prepared again, must reuse the render targets and the GPU
/// buffers (no per-frame reallocation); a larger scene grows them, a new size re-creates the
/// targets.
#[test]
fn unchanged_scene_reuses_targets_and_buffers() {
    let Some(gpu) = gpu_or_skip("unchanged_scene_reuses_targets_and_buffers") else {
        return;
    };
    let mut renderer = ViewportRenderer::new(&gpu.device, EGUI_COLOR_FORMAT);
    let scene = Scene {
        cylinders: vec![red_cylinder(); 30],
        ..Scene::default()
    };
    renderer.prepare(&gpu.device, &gpu.queue, &scene, &camera(), SIZE);
    let (generation, capacity) = (renderer.target_generation(), renderer.instance_capacity());
    for _ in 0..3 {
        renderer.prepare(&gpu.device, &gpu.queue, &scene, &camera(), SIZE);
        assert_eq!(renderer.target_generation(), generation);
        assert_eq!(renderer.instance_capacity(), capacity);
    }
    let big = Scene {
        cylinders: vec![red_cylinder(); capacity + 1],
        ..Scene::default()
    };
    renderer.prepare(
        &gpu.device,
        &gpu.queue,
        &big,
        &camera(),
        [SIZE[0] + 1, SIZE[1]],
    );
    assert!(renderer.instance_capacity() > capacity);
    assert_eq!(renderer.instance_count(), capacity + 1);
    assert_ne!(renderer.target_generation(), generation);
    assert_eq!(renderer.size_px(), [SIZE[0] + 1, SIZE[1]]);
}

/// The window's path: the renderer draws into a pass it does not own (egui's, with a depth
/// buffer), on what that pass cleared to. The image must be the one the renderer makes in its
/// own single-sampled texture, pixel for pixel, and the depth test must still hold.
#[test]
fn drawing_into_a_host_pass_gives_the_same_image() {
    let Some(gpu) = gpu_or_skip("drawing_into_a_host_pass_gives_the_same_image") else {
        return;
    };
    let scene = cylinder_before_sphere();
    let mut own = ViewportRenderer::with_sample_count(&gpu.device, EGUI_COLOR_FORMAT, 1);
    let expected = render(&gpu, &mut own, &scene);

    let depth_format = wgpu::TextureFormat::Depth24Plus;
    let mut host = ViewportRenderer::for_host_pass(&gpu.device, EGUI_COLOR_FORMAT, depth_format, 1);
    assert!(host.color_texture().is_none());
    host.prepare(&gpu.device, &gpu.queue, &scene, &camera(), SIZE);
    let target = |label, format, usage| {
        gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: SIZE[0],
                height: SIZE[1],
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    };
    let colour = target(
        "host_colour",
        EGUI_COLOR_FORMAT,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
    );
    let depth = target(
        "host_depth",
        depth_format,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
    );
    let (colour_view, depth_view) = (
        colour.create_view(&wgpu::TextureViewDescriptor::default()),
        depth.create_view(&wgpu::TextureViewDescriptor::default()),
    );
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    {
        let [r, g, b, a] = BACKGROUND.map(f64::from);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("host_pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &colour_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        host.draw(&mut pass);
    }
    gpu.queue.submit([encoder.finish()]);
    let got = read_texture_4x8(&gpu, &colour);
    let differing = expected
        .chunks_exact(4)
        .zip(got.chunks_exact(4))
        .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 1))
        .count();
    assert_eq!(
        differing,
        0,
        "{differing} of {} pixels differ between the host pass and the own texture",
        SIZE[0] * SIZE[1]
    );
    let [r, g, b, _] = pixel(&got, SIZE[0] / 2, SIZE[1] / 2);
    assert!(
        r > 2 * b.max(g),
        "host pass centre {:?}: no depth test",
        [r, g, b]
    );
}
