// Instanced, lit unit meshes: cylinders, cones (arrow heads) and spheres.
//
// Each instance carries (start, radius, end, colour). The unit mesh's local z axis is mapped onto
// `end - start` (z = 0 at start, z = 1 at end) and local x, y are scaled by `radius`, in an
// orthonormal right-handed basis (u, v, w) built around w = normalize(end - start), so the
// triangle winding (counter-clockwise outside) is preserved. Spheres are sent as
// end = centre + radius * z, which makes the axial scale equal to the radius.
//
// Normals use the inverse transpose of diag(r, r, L), i.e. diag(L, L, r) up to a scale.
// Lighting: Lambert from a headlight attached to the camera, plus ambient, in linear space.
// Colours arrive sRGB-encoded; the output is re-encoded when the target is not sRGB-aware.

struct Frame {
    clip_from_world: mat4x4<f32>,
    eye_in_world: vec4<f32>,
    light_dir_in_world: vec4<f32>,
    // x: 1 to gamma-encode the output, y: ambient, z/w unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) start_radius: vec4<f32>,
    @location(3) end: vec4<f32>,
    @location(4) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) position: vec4<f32>,
    @location(0) normal_in_world: vec3<f32>,
    @location(1) point_in_world: vec3<f32>,
    // Linear (decoded from the instance's sRGB colour in the vertex stage).
    @location(2) color: vec4<f32>,
};

@vertex
fn vs_main(in: VertexIn) -> VertexOut {
    let start = in.start_radius.xyz;
    let radius = in.start_radius.w;
    let axis = in.end.xyz - start;
    let len = length(axis);
    var w = vec3<f32>(0.0, 0.0, 1.0);
    if len > 1e-12 {
        w = axis / len;
    }
    var helper = vec3<f32>(0.0, 0.0, 1.0);
    if abs(w.z) > 0.9 {
        helper = vec3<f32>(1.0, 0.0, 0.0);
    }
    let u = normalize(cross(helper, w));
    let v = cross(w, u);

    let p = in.position;
    let point_in_world = start + radius * (p.x * u + p.y * v) + (p.z * len) * w;
    let n = in.normal;
    let normal_in_world = n.x * len * u + n.y * len * v + n.z * radius * w;

    var out: VertexOut;
    out.position = frame.clip_from_world * vec4<f32>(point_in_world, 1.0);
    out.normal_in_world = normal_in_world;
    out.point_in_world = point_in_world;
    // Decoded once per vertex, not per fragment: the colour is constant over an instance.
    out.color = vec4<f32>(linear_from_srgb(clamp(in.color.rgb, vec3<f32>(0.0), vec3<f32>(1.0))), in.color.a);
    return out;
}

fn linear_from_srgb(srgb: vec3<f32>) -> vec3<f32> {
    let cutoff = srgb < vec3<f32>(0.04045);
    let lower = srgb / vec3<f32>(12.92);
    let higher = pow((srgb + vec3<f32>(0.055)) / vec3<f32>(1.055), vec3<f32>(2.4));
    return select(higher, lower, cutoff);
}

fn srgb_from_linear(rgb: vec3<f32>) -> vec3<f32> {
    let cutoff = rgb < vec3<f32>(0.0031308);
    let lower = rgb * vec3<f32>(12.92);
    let higher = vec3<f32>(1.055) * pow(rgb, vec3<f32>(1.0 / 2.4)) - vec3<f32>(0.055);
    return select(higher, lower, cutoff);
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let len2 = dot(in.normal_in_world, in.normal_in_world);
    var n = vec3<f32>(0.0, 0.0, 1.0);
    if len2 > 0.0 {
        n = in.normal_in_world * inverseSqrt(len2);
    }
    let light = frame.light_dir_in_world.xyz;
    let to_eye = normalize(frame.eye_in_world.xyz - in.point_in_world);
    let ambient = frame.params.y;
    let diffuse = max(dot(n, light), 0.0);
    // A faint rim toward the eye keeps silhouettes of dark parts readable.
    let facing = max(dot(n, to_eye), 0.0);
    let albedo = in.color.rgb;
    let lit = albedo * (ambient + (1.0 - ambient) * diffuse) + vec3<f32>(0.04) * pow(1.0 - facing, 3.0);
    var rgb = lit;
    if frame.params.x > 0.5 {
        rgb = srgb_from_linear(clamp(lit, vec3<f32>(0.0), vec3<f32>(1.0)));
    }
    return vec4<f32>(rgb, in.color.a);
}
