//! The four unit meshes every mesh instance is drawn from, in their local frame.
//!
//! All are closed, wound counter-clockwise seen from outside, and aligned on the local `z` axis,
//! which the shader maps onto an instance's `end - start`:
//! - cylinder: radius 1, `z` from 0 to 1, with flat caps;
//! - cone: base radius 1 at `z = 0`, apex at `z = 1`, with a flat base;
//! - sphere and small (coarse) sphere: radius 1 centred at the origin (`z` from −1 to 1).

use std::f32::consts::{PI, TAU};

use super::gpu_data::MeshVertex;

/// Segments around the axis of the cylinder and the cone.
const SEGMENTS: u32 = 24;
/// Meridians and parallels of the sphere (joints and centres of mass are 10–30 px across).
const SPHERE_SEGMENTS: u32 = 16;
const SPHERE_STACKS: u32 = 8;
/// Meridians and parallels of the coarse sphere, for spheres a few pixels across (markers):
/// on a software renderer the triangle count, not the pixels, is what a 3D frame costs.
const SMALL_SPHERE_SEGMENTS: u32 = 10;
const SMALL_SPHERE_STACKS: u32 = 5;

/// Vertices and triangle-list indices of one mesh.
#[derive(Default)]
pub struct MeshData {
    pub vertices: Vec<MeshVertex>,
    pub indices: Vec<u32>,
}

impl MeshData {
    fn push(&mut self, position: [f32; 3], normal: [f32; 3]) -> u32 {
        let index = u32::try_from(self.vertices.len()).unwrap_or(u32::MAX);
        self.vertices.push(MeshVertex { position, normal });
        index
    }

    /// A flat disc of radius 1 at height `z`, facing +z (`up`) or −z.
    fn disc(&mut self, z: f32, up: bool) {
        let normal = [0.0, 0.0, if up { 1.0 } else { -1.0 }];
        let centre = self.push([0.0, 0.0, z], normal);
        let first = centre + 1;
        for i in 0..=SEGMENTS {
            let (s, c) = angle(i).sin_cos();
            self.push([c, s, z], normal);
        }
        for i in 0..SEGMENTS {
            let (a, b) = (first + i, first + i + 1);
            if up {
                self.indices.extend([centre, a, b]);
            } else {
                self.indices.extend([centre, b, a]);
            }
        }
    }
}

fn angle(i: u32) -> f32 {
    TAU * i as f32 / SEGMENTS as f32
}

pub fn cylinder() -> MeshData {
    let mut mesh = MeshData::default();
    let first = 0;
    for i in 0..=SEGMENTS {
        let (s, c) = angle(i).sin_cos();
        mesh.push([c, s, 0.0], [c, s, 0.0]);
        mesh.push([c, s, 1.0], [c, s, 0.0]);
    }
    for i in 0..SEGMENTS {
        let (b0, t0) = (first + 2 * i, first + 2 * i + 1);
        let (b1, t1) = (b0 + 2, t0 + 2);
        mesh.indices.extend([b0, b1, t1, b0, t1, t0]);
    }
    mesh.disc(0.0, false);
    mesh.disc(1.0, true);
    mesh
}

pub fn cone() -> MeshData {
    let mut mesh = MeshData::default();
    // Outward normal of the surface r = 1 − z is (cos φ, sin φ, 1) / √2.
    let k = std::f32::consts::FRAC_1_SQRT_2;
    for i in 0..SEGMENTS {
        let (s0, c0) = angle(i).sin_cos();
        let (s1, c1) = angle(i + 1).sin_cos();
        let (sm, cm) = (0.5 * (angle(i) + angle(i + 1))).sin_cos();
        let a = mesh.push([c0, s0, 0.0], [k * c0, k * s0, k]);
        let b = mesh.push([c1, s1, 0.0], [k * c1, k * s1, k]);
        let apex = mesh.push([0.0, 0.0, 1.0], [k * cm, k * sm, k]);
        mesh.indices.extend([a, b, apex]);
    }
    mesh.disc(0.0, false);
    mesh
}

pub fn sphere() -> MeshData {
    sphere_with(SPHERE_SEGMENTS, SPHERE_STACKS)
}

/// The coarse sphere (10 meridians, 5 parallels), for spheres seen small.
pub fn small_sphere() -> MeshData {
    sphere_with(SMALL_SPHERE_SEGMENTS, SMALL_SPHERE_STACKS)
}

fn sphere_with(segments: u32, stacks: u32) -> MeshData {
    let mut mesh = MeshData::default();
    let row = segments + 1;
    for j in 0..=stacks {
        let (st, ct) = (PI * j as f32 / stacks as f32).sin_cos();
        for i in 0..=segments {
            let (sp, cp) = (TAU * i as f32 / segments as f32).sin_cos();
            let p = [st * cp, st * sp, ct];
            mesh.push(p, p);
        }
    }
    for j in 0..stacks {
        for i in 0..segments {
            let v00 = j * row + i;
            let (v01, v10) = (v00 + 1, v00 + row);
            let v11 = v10 + 1;
            mesh.indices.extend([v00, v10, v11, v00, v11, v01]);
        }
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// Catches a flipped triangle, which back-face culling would silently remove: every face's
    /// geometric normal (from its counter-clockwise winding) must point away from the axis/centre.
    #[test]
    fn all_triangles_wind_counter_clockwise_seen_from_outside() {
        for (name, mesh, centre) in [
            ("cylinder", cylinder(), Vec3::new(0.0, 0.0, 0.5)),
            ("cone", cone(), Vec3::new(0.0, 0.0, 0.3)),
            ("sphere", sphere(), Vec3::ZERO),
            ("small sphere", small_sphere(), Vec3::ZERO),
        ] {
            assert_eq!(mesh.indices.len() % 3, 0);
            for tri in mesh.indices.chunks_exact(3) {
                let [a, b, c] = [tri[0], tri[1], tri[2]]
                    .map(|i| Vec3::from(mesh.vertices[i as usize].position));
                let face_normal = (b - a).cross(c - a);
                if face_normal.length() < 1e-7 {
                    continue; // degenerate triangles at the sphere's poles
                }
                let mid = (a + b + c) / 3.0;
                assert!(
                    face_normal.dot(mid - centre) > 0.0,
                    "{name}: inward triangle {tri:?}"
                );
            }
        }
    }
}
