//! The 3D viewport: a walking skeleton, ground-reaction-force arrows, floor grid and outlines.
//!
//! # How it works
//!
//! This module knows wgpu (through `eframe::wgpu`) and nothing of egui: the UI hands it a
//! [`Scene`] and an [`OrbitCamera`] and gets back a texture to show.
//!
//! - **Primitives.** A [`Scene`] holds plain values in world metres: [`Cylinder`]s (segments),
//!   [`Sphere`]s (joints), [`Arrow`]s (forces, already scaled to metres) and [`Line`]s (grid,
//!   force-plate outlines, axes). Colours are sRGB-encoded `[r, g, b, a]` in 0..1, alpha straight.
//! - **Four unit meshes, instanced.** One unit cylinder, one unit cone and two unit spheres (fine,
//!   and coarse for spheres seen a few pixels across, such as markers) are
//!   uploaded once. Each primitive becomes a 48-byte [`gpu_data::MeshInstance`]
//!   `(start, radius, end, colour)`; `shaders/mesh.wgsl` builds the instance's transform on the
//!   GPU (local `z` onto `end − start`, `x`, `y` scaled by the radius) and lights it
//!   (Lambert from a camera headlight + ambient, in linear space). An arrow is a cylinder shaft
//!   plus a cone head. A sphere is sent as `end = centre + radius·ẑ`.
//! - **Order.** Instances are grouped per unit mesh and split into opaque (alpha ≥ 0.999) and
//!   translucent. The pass draws the opaque meshes (depth write on), then the lines
//!   (`shaders/lines.wgsl`, depth test `LessEqual`), then the translucent meshes sorted back to
//!   front per mesh kind, with depth write off.
//! - **Buffers.** [`ViewportRenderer::prepare`] refills CPU-side vectors that keep their capacity
//!   and writes them with `Queue::write_buffer`. A GPU buffer is reallocated only when the data
//!   outgrows it, to the next power of two, so a scene of unchanged size allocates nothing.
//! - **Own targets.** The renderer owns its colour texture (single-sampled, sampled by egui),
//!   a 4× multisampled colour texture resolved into it, and a depth texture, all re-created only
//!   when the requested size changes; [`ViewportRenderer::target_generation`] then changes so the
//!   UI knows to re-register the texture with egui. This keeps the viewport independent of the
//!   host pass's format, sample count and depth buffer (egui's pass and egui_kittest's have none).
//! - **Colour encoding.** egui samples user textures as sRGB-encoded values, so give it a
//!   non-sRGB format ([`EGUI_COLOR_FORMAT`], `Rgba8Unorm`): the shaders then gamma-encode their
//!   output themselves. With an `*Srgb` format they output linear values and the hardware encodes.
//!
//! Per frame: `prepare` (CPU, upload) → `render` (records one render pass into the caller's
//! encoder) → the caller submits → the UI shows [`ViewportRenderer::color_view`].

pub mod camera;
pub mod gpu_data;
mod unit_meshes;

use std::ops::Range;

use eframe::wgpu;
use eframe::wgpu::util::DeviceExt as _;
use glam::Vec3;

pub use camera::{OrbitCamera, UpAxis};
use gpu_data::{FrameUniforms, LineVertex, MeshInstance, MeshVertex};

/// Colour format to use when the texture is shown by egui (egui expects sRGB-encoded texels
/// in a non-sRGB-aware format).
pub const EGUI_COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Depth format of the renderer's own depth texture.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Multisample count used by [`ViewportRenderer::new`]. WebGPU guarantees 4× for the
/// `Rgba8Unorm`, `Bgra8Unorm` and `Depth32Float` render targets.
pub const DEFAULT_SAMPLE_COUNT: u32 = 4;
/// Default background (sRGB): a dark blue-grey.
pub const DEFAULT_BACKGROUND: [f32; 4] = [0.075, 0.082, 0.098, 1.0];

/// Ambient share of the lighting (the headlight gives the rest).
const AMBIENT: f32 = 0.28;
/// Alpha at or above which an instance is drawn as opaque.
const OPAQUE_ALPHA: f32 = 0.999;
/// Arrow head: radius and (maximum) length as multiples of the shaft radius.
const ARROW_HEAD_RADIUS_FACTOR: f32 = 2.2;
const ARROW_HEAD_LENGTH_FACTOR: f32 = 6.0;
/// Initial buffer capacities (elements), so that no buffer is ever zero-sized.
const INITIAL_INSTANCES: usize = 256;
const INITIAL_LINE_VERTICES: usize = 1024;

/// A segment drawn as a solid cylinder between `start` and `end` (world, metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    pub start: [f32; 3],
    pub end: [f32; 3],
    pub radius: f32,
    /// sRGB `[r, g, b, a]`, 0..1.
    pub color: [f32; 4],
}

/// A joint or marker drawn as a solid sphere (world, metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub center: [f32; 3],
    pub radius: f32,
    /// sRGB `[r, g, b, a]`, 0..1.
    pub color: [f32; 4],
}

/// A force or velocity drawn as a cylinder shaft with a cone head, from `origin` to
/// `origin + vector`. `vector` is already scaled to metres (e.g. newtons × m/N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrow {
    pub origin: [f32; 3],
    pub vector: [f32; 3],
    /// Shaft radius (metres); the head is 2.2× wider.
    pub radius: f32,
    /// sRGB `[r, g, b, a]`, 0..1.
    pub color: [f32; 4],
}

/// A one-pixel line segment from `a` to `b` (world, metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    pub a: [f32; 3],
    pub b: [f32; 3],
    /// sRGB `[r, g, b, a]`, 0..1.
    pub color: [f32; 4],
}

/// Everything drawn in one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    pub cylinders: Vec<Cylinder>,
    pub spheres: Vec<Sphere>,
    pub arrows: Vec<Arrow>,
    pub lines: Vec<Line>,
}

impl Scene {
    /// Empties the scene and keeps the allocations, for refilling every frame.
    pub fn clear(&mut self) {
        self.cylinders.clear();
        self.spheres.clear();
        self.arrows.clear();
        self.lines.clear();
    }
}

/// Grid lines on the floor plane (`z = 0` for Z-up, `y = 0` for Y-up), centred on the origin,
/// `spacing_m` apart out to ±`half_extent_m`; every fifth line, counted from the centre, is
/// brighter. Returns no lines for non-positive or non-finite arguments; at most 1001 lines per
/// direction.
pub fn floor_grid(up: UpAxis, half_extent_m: f32, spacing_m: f32) -> Vec<Line> {
    const MINOR: [f32; 4] = [0.24, 0.26, 0.30, 1.0];
    const MAJOR: [f32; 4] = [0.40, 0.43, 0.48, 1.0];
    if !(half_extent_m.is_finite() && spacing_m.is_finite() && half_extent_m > 0.0) {
        return Vec::new();
    }
    if spacing_m <= 0.0 {
        return Vec::new();
    }
    let n = (half_extent_m / spacing_m).floor().min(500.0) as i32;
    let extent = n as f32 * spacing_m;
    let (h1, h2) = up.horizontal_basis();
    let mut lines = Vec::with_capacity(2 * (2 * n as usize + 1));
    for i in -n..=n {
        let offset = i as f32 * spacing_m;
        let color = if i % 5 == 0 { MAJOR } else { MINOR };
        for (along, across) in [(h1, h2), (h2, h1)] {
            lines.push(Line {
                a: (across * offset - along * extent).into(),
                b: (across * offset + along * extent).into(),
                color,
            });
        }
    }
    lines
}

/// World axes at `origin`: X red, Y green, Z blue, each `length_m` long.
pub fn axes_lines(origin: [f32; 3], length_m: f32) -> Vec<Line> {
    let o = Vec3::from(origin);
    [
        (Vec3::X, [0.95, 0.25, 0.25, 1.0]),
        (Vec3::Y, [0.30, 0.85, 0.30, 1.0]),
        (Vec3::Z, [0.30, 0.50, 1.00, 1.0]),
    ]
    .into_iter()
    .map(|(axis, color)| Line {
        a: origin,
        b: (o + axis * length_m).into(),
        color,
    })
    .collect()
}

/// The closed outline through `corners` in order (e.g. a force plate's four corners).
pub fn outline_lines(corners: &[[f32; 3]], color: [f32; 4]) -> Vec<Line> {
    let n = corners.len();
    if n < 2 {
        return Vec::new();
    }
    (0..n)
        .map(|i| Line {
            a: corners[i],
            b: corners[(i + 1) % n],
            color,
        })
        .collect()
}

/// Which unit mesh an instance is drawn with; the index into the per-mesh arrays.
#[derive(Clone, Copy)]
enum UnitMesh {
    Cylinder = 0,
    Cone = 1,
    Sphere = 2,
    SmallSphere = 3,
}
const MESH_COUNT: usize = 4;
/// A sphere whose radius is below this fraction of its distance from the eye (about 6 px
/// across at the default view) is drawn with the coarse sphere mesh.
const SMALL_SPHERE_ANGULAR_RADIUS: f32 = 0.01;

/// Where one unit mesh sits in the shared vertex and index buffers.
struct MeshRange {
    indices: Range<u32>,
    base_vertex: i32,
}

/// A GPU buffer that grows (to the next power of two) but never shrinks.
struct GrowableBuffer {
    label: &'static str,
    usage: wgpu::BufferUsages,
    buffer: wgpu::Buffer,
}

impl GrowableBuffer {
    fn new(
        device: &wgpu::Device,
        label: &'static str,
        usage: wgpu::BufferUsages,
        size: u64,
    ) -> Self {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        let buffer = create_buffer(device, label, usage, size);
        Self {
            label,
            usage,
            buffer,
        }
    }

    /// Writes `bytes` at offset 0, reallocating first if they do not fit.
    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        let needed = bytes.len() as u64;
        if needed > self.buffer.size() {
            let size = needed.next_power_of_two();
            self.buffer = create_buffer(device, self.label, self.usage, size);
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
    }
}

fn create_buffer(
    device: &wgpu::Device,
    label: &str,
    usage: wgpu::BufferUsages,
    size: u64,
) -> wgpu::Buffer {
    // Sizes of copies must be multiples of 4; every element here is a multiple of 4 bytes.
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size.max(16).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT),
        usage,
        mapped_at_creation: false,
    })
}

/// The renderer's own render targets, all of one size.
struct Targets {
    size_px: [u32; 2],
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    /// Multisampled colour, resolved into `color`; `None` when the sample count is 1.
    msaa_view: Option<wgpu::TextureView>,
    depth_view: wgpu::TextureView,
}

impl Targets {
    fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        sample_count: u32,
        size_px: [u32; 2],
    ) -> Self {
        let size = wgpu::Extent3d {
            width: size_px[0],
            height: size_px[1],
            depth_or_array_layers: 1,
        };
        let texture = |label, format, sample_count, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let color = texture(
            "viewport_color",
            format,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
        );
        let msaa_view = (sample_count > 1).then(|| {
            texture(
                "viewport_color_msaa",
                format,
                sample_count,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
            .create_view(&wgpu::TextureViewDescriptor::default())
        });
        let depth_view = texture(
            "viewport_depth",
            DEPTH_FORMAT,
            sample_count,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        )
        .create_view(&wgpu::TextureViewDescriptor::default());
        let color_view = color.create_view(&wgpu::TextureViewDescriptor::default());
        Self {
            size_px,
            color,
            color_view,
            msaa_view,
            depth_view,
        }
    }
}

/// Draws a [`Scene`] into its own colour + depth textures.
pub struct ViewportRenderer {
    color_format: wgpu::TextureFormat,
    sample_count: u32,
    background: [f32; 4],

    opaque_mesh_pipeline: wgpu::RenderPipeline,
    translucent_mesh_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,

    frame_uniforms: wgpu::Buffer,
    frame_bind_group: wgpu::BindGroup,

    mesh_vertices: wgpu::Buffer,
    mesh_indices: wgpu::Buffer,
    meshes: [MeshRange; MESH_COUNT],

    instances: GrowableBuffer,
    line_vertices: GrowableBuffer,

    /// CPU staging, refilled every frame without reallocating: one list per (mesh, opaque?),
    /// then concatenated into `instances_cpu`.
    groups_cpu: [Vec<MeshInstance>; 2 * MESH_COUNT],
    instances_cpu: Vec<MeshInstance>,
    lines_cpu: Vec<LineVertex>,

    /// Instance ranges drawn in `render`, per mesh.
    opaque_ranges: [Range<u32>; MESH_COUNT],
    translucent_ranges: [Range<u32>; MESH_COUNT],
    line_vertex_count: u32,
    /// The viewport size of the last [`Self::prepare`], pixels.
    size_px: [u32; 2],

    /// The renderer's own targets; `None` when it draws into a host pass
    /// ([`Self::for_host_pass`]).
    targets: Option<Targets>,
    target_generation: u64,
}

impl ViewportRenderer {
    /// Builds the pipelines and unit meshes, with 4× multisampling. Use [`EGUI_COLOR_FORMAT`]
    /// when the result is shown by egui.
    pub fn new(device: &wgpu::Device, color_format: wgpu::TextureFormat) -> Self {
        Self::with_sample_count(device, color_format, DEFAULT_SAMPLE_COUNT)
    }

    /// As [`Self::new`], with `sample_count` 1 (no anti-aliasing, cheapest) or 4.
    pub fn with_sample_count(
        device: &wgpu::Device,
        color_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let sample_count = if sample_count >= 4 { 4 } else { 1 };
        let mut renderer = Self::build(device, color_format, DEPTH_FORMAT, sample_count);
        renderer.targets = Some(Targets::new(device, color_format, sample_count, [1, 1]));
        renderer
    }

    /// A renderer that draws into a pass it does not own (egui's, through a paint callback),
    /// with that pass's colour format, depth format and sample count: no texture of its own,
    /// no copy of it into the window. [`Self::draw`] paints the scene over the viewport the
    /// host has set, on what the host cleared to (its depth must be cleared to 1). This is the
    /// cheap path on a software renderer, where showing a separate texture cost as much as
    /// drawing the scene, and even a background fill of the viewport costs 2–3 ms a frame.
    pub fn for_host_pass(
        device: &wgpu::Device,
        color_format: wgpu::TextureFormat,
        depth_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        Self::build(device, color_format, depth_format, sample_count.max(1))
    }

    fn build(
        device: &wgpu::Device,
        color_format: wgpu::TextureFormat,
        depth_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let (frame_uniforms, frame_layout, frame_bind_group) = frame_binding(device);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("viewport_pipeline_layout"),
            bind_group_layouts: &[Some(&frame_layout)],
            immediate_size: 0,
        });

        let mesh_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/mesh.wgsl").into()),
        });
        let line_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lines.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/lines.wgsl").into()),
        });

        let targets = PipelineTargets {
            color_format,
            depth_format,
            sample_count,
        };
        let pipeline = |label: &'static str,
                        shader: &wgpu::ShaderModule,
                        buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                        topology: wgpu::PrimitiveTopology,
                        blend: wgpu::BlendState,
                        depth_write: bool,
                        depth_compare: wgpu::CompareFunction| {
            render_pipeline(
                device,
                &layout,
                &targets,
                &PipelineSpec {
                    label,
                    shader,
                    buffers,
                    topology,
                    blend,
                    depth_write,
                    depth_compare,
                },
            )
        };
        let mesh_buffers = [Some(MeshVertex::layout()), Some(MeshInstance::layout())];
        let opaque_mesh_pipeline = pipeline(
            "viewport_mesh_opaque",
            &mesh_shader,
            &mesh_buffers,
            wgpu::PrimitiveTopology::TriangleList,
            wgpu::BlendState::REPLACE,
            true,
            wgpu::CompareFunction::Less,
        );
        let translucent_mesh_pipeline = pipeline(
            "viewport_mesh_translucent",
            &mesh_shader,
            &mesh_buffers,
            wgpu::PrimitiveTopology::TriangleList,
            wgpu::BlendState::ALPHA_BLENDING,
            false,
            wgpu::CompareFunction::Less,
        );
        let line_pipeline = pipeline(
            "viewport_lines",
            &line_shader,
            &[Some(LineVertex::layout())],
            wgpu::PrimitiveTopology::LineList,
            wgpu::BlendState::ALPHA_BLENDING,
            true,
            wgpu::CompareFunction::LessEqual,
        );

        let (mesh_vertices, mesh_indices, meshes) = unit_mesh_buffers(device);

        let instances = GrowableBuffer::new(
            device,
            "viewport_instances",
            wgpu::BufferUsages::VERTEX,
            (INITIAL_INSTANCES * std::mem::size_of::<MeshInstance>()) as u64,
        );
        let line_vertices = GrowableBuffer::new(
            device,
            "viewport_line_vertices",
            wgpu::BufferUsages::VERTEX,
            (INITIAL_LINE_VERTICES * std::mem::size_of::<LineVertex>()) as u64,
        );

        Self {
            color_format,
            sample_count,
            background: DEFAULT_BACKGROUND,
            opaque_mesh_pipeline,
            translucent_mesh_pipeline,
            line_pipeline,
            frame_uniforms,
            frame_bind_group,
            mesh_vertices,
            mesh_indices,
            meshes,
            instances,
            line_vertices,
            groups_cpu: Default::default(),
            instances_cpu: Vec::with_capacity(INITIAL_INSTANCES),
            lines_cpu: Vec::with_capacity(INITIAL_LINE_VERTICES),
            opaque_ranges: Default::default(),
            translucent_ranges: Default::default(),
            line_vertex_count: 0,
            size_px: [1, 1],
            targets: None,
            target_generation: 0,
        }
    }

    /// Sets the clear colour (sRGB `[r, g, b, a]`, 0..1). Keep alpha at 1 for egui.
    pub fn set_background_color(&mut self, color: [f32; 4]) {
        self.background = color;
    }

    /// Uploads `scene` and `camera` for the next [`Self::render`], and (re)creates the render
    /// targets if `size_px` changed (each side clamped to 1 ..= the device's texture limit).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        camera: &OrbitCamera,
        size_px: [u32; 2],
    ) {
        let max_side = device.limits().max_texture_dimension_2d.max(1);
        let size_px = size_px.map(|side| side.clamp(1, max_side));
        if let Some(targets) = &mut self.targets {
            if size_px != targets.size_px {
                *targets = Targets::new(device, self.color_format, self.sample_count, size_px);
                self.target_generation += 1;
            }
        }
        self.size_px = size_px;

        let aspect = size_px[0] as f32 / size_px[1] as f32;
        let eye = camera.eye_in_world();
        let uniforms = FrameUniforms {
            clip_from_world: camera.clip_from_world(aspect),
            eye_in_world: eye.extend(1.0).into(),
            light_dir_in_world: camera.headlight_dir_in_world().extend(0.0).into(),
            params: [
                if self.color_format.is_srgb() {
                    0.0
                } else {
                    1.0
                },
                AMBIENT,
                0.0,
                0.0,
            ],
        };
        queue.write_buffer(&self.frame_uniforms, 0, bytemuck::bytes_of(&uniforms));

        self.fill_instances(scene, eye);
        self.instances
            .write(device, queue, bytemuck::cast_slice(&self.instances_cpu));

        self.lines_cpu.clear();
        for line in &scene.lines {
            if is_finite3(line.a) && is_finite3(line.b) {
                self.lines_cpu.push(LineVertex {
                    position: line.a,
                    color: line.color,
                });
                self.lines_cpu.push(LineVertex {
                    position: line.b,
                    color: line.color,
                });
            }
        }
        self.line_vertex_count = to_u32(self.lines_cpu.len());
        self.line_vertices
            .write(device, queue, bytemuck::cast_slice(&self.lines_cpu));
    }

    /// Turns the scene into instances grouped per (mesh, opaque/translucent), translucent ones
    /// sorted far to near, and records the draw ranges.
    fn fill_instances(&mut self, scene: &Scene, eye: Vec3) {
        for group in &mut self.groups_cpu {
            group.clear();
        }
        let groups = &mut self.groups_cpu;
        let mut push = |mesh: UnitMesh, start: Vec3, end: Vec3, radius: f32, color: [f32; 4]| {
            if !(start.is_finite() && end.is_finite() && radius.is_finite() && radius > 0.0) {
                return;
            }
            let translucent = color[3] < OPAQUE_ALPHA;
            groups[2 * mesh as usize + usize::from(translucent)].push(MeshInstance {
                start_radius: start.extend(radius).into(),
                end: end.extend(0.0).into(),
                color,
            });
        };
        for c in &scene.cylinders {
            let (start, end) = (Vec3::from(c.start), Vec3::from(c.end));
            if start.distance_squared(end) > 0.0 {
                push(UnitMesh::Cylinder, start, end, c.radius, c.color);
            }
        }
        for s in &scene.spheres {
            let centre = Vec3::from(s.center);
            let mesh = if s.radius < SMALL_SPHERE_ANGULAR_RADIUS * centre.distance(eye) {
                UnitMesh::SmallSphere
            } else {
                UnitMesh::Sphere
            };
            push(mesh, centre, centre + Vec3::Z * s.radius, s.radius, s.color);
        }
        for a in &scene.arrows {
            let origin = Vec3::from(a.origin);
            let vector = Vec3::from(a.vector);
            let length = vector.length();
            if !(length.is_finite() && length > 1e-6) {
                continue;
            }
            let dir = vector / length;
            let head_length = (ARROW_HEAD_LENGTH_FACTOR * a.radius).min(0.5 * length);
            let neck = origin + dir * (length - head_length);
            push(UnitMesh::Cylinder, origin, neck, a.radius, a.color);
            push(
                UnitMesh::Cone,
                neck,
                origin + vector,
                ARROW_HEAD_RADIUS_FACTOR * a.radius,
                a.color,
            );
        }

        let distance_from_eye = |i: &MeshInstance| {
            let mid =
                0.5 * (Vec3::from_slice(&i.start_radius[..3]) + Vec3::from_slice(&i.end[..3]));
            mid.distance_squared(eye)
        };
        self.instances_cpu.clear();
        for mesh in 0..MESH_COUNT {
            let first = to_u32(self.instances_cpu.len());
            self.instances_cpu
                .extend_from_slice(&self.groups_cpu[2 * mesh]);
            self.opaque_ranges[mesh] = first..to_u32(self.instances_cpu.len());
        }
        for mesh in 0..MESH_COUNT {
            let group = &mut self.groups_cpu[2 * mesh + 1];
            group.sort_by(|a, b| distance_from_eye(b).total_cmp(&distance_from_eye(a)));
            let first = to_u32(self.instances_cpu.len());
            self.instances_cpu.extend_from_slice(group);
            self.translucent_ranges[mesh] = first..to_u32(self.instances_cpu.len());
        }
    }

    /// Records one render pass into `encoder`: clears to the background, then draws what the
    /// last [`Self::prepare`] uploaded into the renderer's own textures. Does nothing for a
    /// renderer made [`Self::for_host_pass`] (use [`Self::draw`] in the host's pass).
    pub fn render(&self, encoder: &mut wgpu::CommandEncoder) {
        let Some(targets) = &self.targets else { return };
        let [r, g, b, a] = self.background;
        let clear = if self.color_format.is_srgb() {
            // The clear value of an sRGB target is linear.
            let lin = |c: f32| f64::from(srgb_to_linear(c));
            wgpu::Color {
                r: lin(r),
                g: lin(g),
                b: lin(b),
                a: f64::from(a),
            }
        } else {
            wgpu::Color {
                r: f64::from(r),
                g: f64::from(g),
                b: f64::from(b),
                a: f64::from(a),
            }
        };
        let (view, resolve_target, store) = match &targets.msaa_view {
            Some(msaa) => (msaa, Some(&targets.color_view), wgpu::StoreOp::Discard),
            None => (&targets.color_view, None, wgpu::StoreOp::Store),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("viewport_pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear),
                    store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth_view,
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
        self.draw(&mut pass);
    }

    /// Draws what the last [`Self::prepare`] uploaded into `pass`, over its current viewport:
    /// the opaque meshes, the lines, then the translucent meshes. Nothing clears: in a host
    /// pass, the host's clear colour is the background.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_bind_group(0, &self.frame_bind_group, &[]);

        let draw_meshes = |pass: &mut wgpu::RenderPass<'_>,
                           pipeline: &wgpu::RenderPipeline,
                           ranges: &[Range<u32>; MESH_COUNT]| {
            if ranges.iter().all(Range::is_empty) {
                return;
            }
            pass.set_pipeline(pipeline);
            pass.set_vertex_buffer(0, self.mesh_vertices.slice(..));
            pass.set_vertex_buffer(1, self.instances.buffer.slice(..));
            pass.set_index_buffer(self.mesh_indices.slice(..), wgpu::IndexFormat::Uint32);
            for (mesh, instances) in self.meshes.iter().zip(ranges) {
                if !instances.is_empty() {
                    pass.draw_indexed(mesh.indices.clone(), mesh.base_vertex, instances.clone());
                }
            }
        };
        draw_meshes(pass, &self.opaque_mesh_pipeline, &self.opaque_ranges);
        if self.line_vertex_count > 0 {
            pass.set_pipeline(&self.line_pipeline);
            pass.set_vertex_buffer(0, self.line_vertices.buffer.slice(..));
            pass.draw(0..self.line_vertex_count, 0..1);
        }
        draw_meshes(
            pass,
            &self.translucent_mesh_pipeline,
            &self.translucent_ranges,
        );
    }

    /// The single-sampled colour texture's view, to show with egui (`None` for a renderer
    /// that draws into a host pass).
    pub fn color_view(&self) -> Option<&wgpu::TextureView> {
        self.targets.as_ref().map(|t| &t.color_view)
    }

    /// The single-sampled colour texture (`COPY_SRC`, for read-back in tests and screenshots;
    /// `None` for a renderer that draws into a host pass).
    pub fn color_texture(&self) -> Option<&wgpu::Texture> {
        self.targets.as_ref().map(|t| &t.color)
    }

    /// Format of the colour texture.
    pub fn color_format(&self) -> wgpu::TextureFormat {
        self.color_format
    }

    /// Size of the viewport (pixels), as set by the last [`Self::prepare`].
    pub fn size_px(&self) -> [u32; 2] {
        self.size_px
    }

    /// Changes whenever the colour texture is re-created (size change): the UI must then
    /// re-register [`Self::color_view`] with egui.
    pub fn target_generation(&self) -> u64 {
        self.target_generation
    }

    /// Mesh instances uploaded by the last [`Self::prepare`] (an arrow counts two).
    pub fn instance_count(&self) -> usize {
        self.instances_cpu.len()
    }

    /// How many mesh instances the GPU instance buffer holds before it must grow.
    pub fn instance_capacity(&self) -> usize {
        (self.instances.buffer.size() / std::mem::size_of::<MeshInstance>() as u64) as usize
    }

    /// Line segments uploaded by the last [`Self::prepare`].
    pub fn line_count(&self) -> usize {
        self.lines_cpu.len() / 2
    }

    /// Multisample count of the pass (1 or 4).
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }
}

fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

fn is_finite3(p: [f32; 3]) -> bool {
    p.iter().all(|c| c.is_finite())
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The colour and depth targets the pipelines draw into, and their multisampling.
struct PipelineTargets {
    color_format: wgpu::TextureFormat,
    depth_format: wgpu::TextureFormat,
    sample_count: u32,
}

/// What differs between the viewport's pipelines.
struct PipelineSpec<'a> {
    label: &'static str,
    shader: &'a wgpu::ShaderModule,
    buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    topology: wgpu::PrimitiveTopology,
    blend: wgpu::BlendState,
    depth_write: bool,
    depth_compare: wgpu::CompareFunction,
}

/// One of the viewport's pipelines (`vs_main` and `fs_main` of its shader; back faces culled
/// for triangles).
fn render_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    targets: &PipelineTargets,
    spec: &PipelineSpec<'_>,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: spec.shader,
            entry_point: Some("vs_main"),
            buffers: spec.buffers,
            compilation_options: wgpu::PipelineCompilationOptions::default(),
        },
        primitive: wgpu::PrimitiveState {
            topology: spec.topology,
            strip_index_format: None,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: (spec.topology == wgpu::PrimitiveTopology::TriangleList)
                .then_some(wgpu::Face::Back),
            unclipped_depth: false,
            polygon_mode: wgpu::PolygonMode::Fill,
            conservative: false,
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: targets.depth_format,
            depth_write_enabled: Some(spec.depth_write),
            depth_compare: Some(spec.depth_compare),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: targets.sample_count,
            mask: !0,
            alpha_to_coverage_enabled: false,
        },
        fragment: Some(wgpu::FragmentState {
            module: spec.shader,
            entry_point: Some("fs_main"),
            targets: &[Some(wgpu::ColorTargetState {
                format: targets.color_format,
                blend: Some(spec.blend),
                write_mask: wgpu::ColorWrites::ALL,
            })],
            compilation_options: wgpu::PipelineCompilationOptions::default(),
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The per-frame uniforms' buffer, its layout and its bind group.
fn frame_binding(device: &wgpu::Device) -> (wgpu::Buffer, wgpu::BindGroupLayout, wgpu::BindGroup) {
    let frame_uniforms = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("viewport_frame_uniforms"),
        size: std::mem::size_of::<FrameUniforms>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let frame_layout =
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("viewport_frame_layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(
                        std::mem::size_of::<FrameUniforms>() as u64
                    ),
                },
                count: None,
            }],
        });
    let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("viewport_frame_bind_group"),
        layout: &frame_layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: frame_uniforms.as_entire_binding(),
        }],
    });
    (frame_uniforms, frame_layout, frame_bind_group)
}

/// The four unit meshes in one vertex and one index buffer, and each one's range.
fn unit_mesh_buffers(device: &wgpu::Device) -> (wgpu::Buffer, wgpu::Buffer, [MeshRange; 4]) {
    // The four unit meshes share one vertex and one index buffer.
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    let meshes = [
        unit_meshes::cylinder(),
        unit_meshes::cone(),
        unit_meshes::sphere(),
        unit_meshes::small_sphere(),
    ]
    .map(|mesh| {
        let base_vertex = i32::try_from(vertices.len()).unwrap_or(i32::MAX);
        let first = u32::try_from(indices.len()).unwrap_or(u32::MAX);
        vertices.extend_from_slice(&mesh.vertices);
        indices.extend_from_slice(&mesh.indices);
        let last = u32::try_from(indices.len()).unwrap_or(u32::MAX);
        MeshRange {
            indices: first..last,
            base_vertex,
        }
    });
    let mesh_vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("viewport_unit_mesh_vertices"),
        contents: bytemuck::cast_slice(&vertices),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let mesh_indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("viewport_unit_mesh_indices"),
        contents: bytemuck::cast_slice(&indices),
        usage: wgpu::BufferUsages::INDEX,
    });
    (mesh_vertices, mesh_indices, meshes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_grid_lies_on_the_floor_plane() {
        for (up, axis) in [(UpAxis::Z, 2), (UpAxis::Y, 1)] {
            let grid = floor_grid(up, 2.0, 0.5);
            assert_eq!(grid.len(), 2 * 9);
            for line in &grid {
                assert_eq!(line.a[axis], 0.0);
                assert_eq!(line.b[axis], 0.0);
            }
        }
        assert!(floor_grid(UpAxis::Z, 2.0, 0.0).is_empty());
        assert!(floor_grid(UpAxis::Z, f32::NAN, 0.5).is_empty());
        assert_eq!(floor_grid(UpAxis::Z, 1e9, 1e-9).len(), 2 * 1001);
    }

    #[test]
    fn outline_is_closed() {
        let corners = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let lines = outline_lines(&corners, [1.0; 4]);
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[3].b, corners[0]);
    }
}
