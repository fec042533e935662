//! Orbit camera around a target point, for Z-up (lab, C3D) or Y-up (OpenSim, BVH, glTF) worlds.
//!
//! The eye sits at `target + distance · dir(yaw, pitch)`, where `dir` is expressed in a
//! right-handed horizontal basis `(h1, h2, up)` of the world:
//!
//! | up  | h1  | h2  | yaw = 0, pitch = 0 looks from |
//! |-----|-----|-----|-------------------------------|
//! | Z   | −Y  | +X  | −Y, so +X points right        |
//! | Y   | +Z  | +X  | +Z, so +X points right        |
//!
//! so that with both conventions the default view is a side view of a walk along +X.
//! `dir = cos(pitch)·(cos(yaw)·h1 + sin(yaw)·h2) + sin(pitch)·up`; pitch is clamped just short
//! of ±90° so that the view matrix never degenerates.

use glam::{Mat4, Vec3};

/// Which world axis points up (against gravity).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum UpAxis {
    Y,
    #[default]
    Z,
}

impl UpAxis {
    /// Unit vector of the up axis.
    pub fn vector(self) -> Vec3 {
        match self {
            Self::Y => Vec3::Y,
            Self::Z => Vec3::Z,
        }
    }

    /// Right-handed horizontal basis `(h1, h2)` with `h1 × h2 = up` (see the module doc).
    pub fn horizontal_basis(self) -> (Vec3, Vec3) {
        match self {
            Self::Y => (Vec3::Z, Vec3::X),
            Self::Z => (Vec3::NEG_Y, Vec3::X),
        }
    }
}

/// Largest |pitch|: just short of straight up/down.
const MAX_PITCH_RAD: f32 = std::f32::consts::FRAC_PI_2 - 0.01;
const MIN_DISTANCE_M: f32 = 0.05;
const MAX_DISTANCE_M: f32 = 10_000.0;

/// A camera orbiting `target` at `distance` metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Point looked at and orbited around (world, metres).
    pub target: Vec3,
    /// Eye-to-target distance (metres).
    pub distance: f32,
    /// Azimuth around the up axis (radians), see the module doc.
    pub yaw_rad: f32,
    /// Elevation above the horizontal plane (radians), positive looks down on the target.
    pub pitch_rad: f32,
    /// Vertical field of view (radians).
    pub fov_y_rad: f32,
    pub up: UpAxis,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self::new(UpAxis::Z)
    }
}

impl OrbitCamera {
    /// A side view of a standing person (target 0.9 m above the origin), slightly from above.
    pub fn new(up: UpAxis) -> Self {
        Self {
            target: up.vector() * 0.9,
            distance: 4.0,
            yaw_rad: 0.5,
            pitch_rad: 0.3,
            fov_y_rad: 45_f32.to_radians(),
            up,
        }
    }

    /// Unit vector from the target toward the eye.
    pub fn target_to_eye_dir(&self) -> Vec3 {
        let (h1, h2) = self.up.horizontal_basis();
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        cp * (cy * h1 + sy * h2) + sp * self.up.vector()
    }

    /// Camera position in world coordinates.
    pub fn eye_in_world(&self) -> Vec3 {
        self.target + self.distance * self.target_to_eye_dir()
    }

    /// Unit vectors `(right, up)` of the image plane, in world coordinates.
    pub fn screen_axes_in_world(&self) -> (Vec3, Vec3) {
        let forward = -self.target_to_eye_dir();
        let right = forward
            .cross(self.up.vector())
            .try_normalize()
            .unwrap_or(Vec3::X);
        let up = right.cross(forward);
        (right, up)
    }

    /// Puts the eye in the direction `dir` from the target (the distance kept): a view preset.
    /// A direction along the up axis keeps the yaw (and is clamped just short of straight
    /// down); a zero or non-finite direction changes nothing.
    pub fn look_from(&mut self, dir: Vec3) {
        let Some(d) = dir.try_normalize() else {
            return;
        };
        let (h1, h2) = self.up.horizontal_basis();
        let (x, y) = (d.dot(h1), d.dot(h2));
        if x.abs() + y.abs() > 1e-4 {
            self.yaw_rad = y.atan2(x).rem_euclid(std::f32::consts::TAU);
        }
        self.pitch_rad = d
            .dot(self.up.vector())
            .clamp(-1.0, 1.0)
            .asin()
            .clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD);
    }

    /// Rotates the eye around the target: `delta_yaw_rad` around the up axis,
    /// `delta_pitch_rad` in elevation (clamped just short of ±90°). The distance is kept.
    pub fn orbit(&mut self, delta_yaw_rad: f32, delta_pitch_rad: f32) {
        self.yaw_rad = (self.yaw_rad + delta_yaw_rad).rem_euclid(std::f32::consts::TAU);
        self.pitch_rad = (self.pitch_rad + delta_pitch_rad).clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD);
    }

    /// Moves the target (and the eye with it) in the image plane so that the scene follows the
    /// pointer. `dx`, `dy` are in screen convention (x right, y down) and in units of the
    /// viewport height: `dy = 1` moves the scene by one full visible height at the target.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let visible_height_m = 2.0 * self.distance * (0.5 * self.fov_y_rad).tan();
        let (right, up) = self.screen_axes_in_world();
        self.target += visible_height_m * (-dx * right + dy * up);
    }

    /// Multiplies the distance by `factor` (> 1 moves away, < 1 moves closer), clamped to
    /// 5 cm .. 10 km. Non-positive or non-finite factors are ignored.
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).clamp(MIN_DISTANCE_M, MAX_DISTANCE_M);
        }
    }

    /// Near and far clip distances (metres), scaled with the orbit distance.
    pub fn near_far_m(&self) -> (f32, f32) {
        let near = (0.01 * self.distance).max(0.005);
        (near, near * 100_000.0)
    }

    /// World → view (right-handed, view looks down −Z, Y up).
    pub fn view_from_world(&self) -> Mat4 {
        let (_, screen_up) = self.screen_axes_in_world();
        glam::camera::rh::view::look_at_mat4(self.eye_in_world(), self.target, screen_up)
    }

    /// View → clip (WebGPU: depth 0..1, NDC y up).
    pub fn clip_from_view(&self, aspect_ratio: f32) -> Mat4 {
        let (near, far) = self.near_far_m();
        let aspect = if aspect_ratio.is_finite() && aspect_ratio > 0.0 {
            aspect_ratio
        } else {
            1.0
        };
        glam::camera::rh::proj::directx::perspective(self.fov_y_rad, aspect, near, far)
    }

    /// World → clip (WebGPU conventions), `aspect_ratio` = width / height.
    pub fn clip_from_world(&self, aspect_ratio: f32) -> Mat4 {
        self.clip_from_view(aspect_ratio) * self.view_from_world()
    }

    /// Projects a world point to normalised device coordinates (x right, y up, both −1..1 in the
    /// viewport; z depth 0..1). `None` when the point is behind the eye.
    pub fn project_to_ndc(&self, point_in_world: Vec3, aspect_ratio: f32) -> Option<Vec3> {
        let clip = self.clip_from_world(aspect_ratio) * point_in_world.extend(1.0);
        (clip.w > 0.0).then(|| clip.truncate() / clip.w)
    }

    /// Direction toward the headlight: from the camera, tilted up and to the left so that tops
    /// and one side of the cylinders read brighter than a pure headlight would make them.
    pub fn headlight_dir_in_world(&self) -> Vec3 {
        let (right, up) = self.screen_axes_in_world();
        (self.target_to_eye_dir() + 0.5 * up - 0.3 * right)
            .try_normalize()
            .unwrap_or(self.target_to_eye_dir())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A view preset puts the eye where it was asked, for both up axes; straight above keeps the
    /// yaw and stays just short of the pole.
    #[test]
    fn look_from_puts_the_eye_in_the_direction() {
        for up in [UpAxis::Z, UpAxis::Y] {
            let mut c = OrbitCamera::new(up);
            for d in [Vec3::X, Vec3::NEG_Y, Vec3::new(0.3, -0.8, 0.5), Vec3::NEG_Z] {
                let want = d.normalize();
                if want.dot(up.vector()).abs() > 0.99 {
                    continue;
                }
                c.look_from(d);
                assert!(
                    (c.target_to_eye_dir() - want).length() < 1e-4,
                    "{up:?} {d:?}"
                );
            }
            let yaw = c.yaw_rad;
            c.look_from(up.vector());
            assert_eq!(c.yaw_rad, yaw);
            assert!(c.pitch_rad < std::f32::consts::FRAC_PI_2 && c.pitch_rad > 1.5);
            c.look_from(Vec3::ZERO);
            assert_eq!(c.yaw_rad, yaw);
        }
    }

    const ASPECT: f32 = 16.0 / 9.0;

    /// Catches a wrong up vector or a flipped projection: with either up axis, and from several
    /// viewpoints, a point above the target must appear above it on screen.
    #[test]
    fn point_above_target_is_higher_on_screen_for_both_up_axes() {
        for up in [UpAxis::Z, UpAxis::Y] {
            for (yaw, pitch) in [
                (0.0, 0.0),
                (0.5, 0.3),
                (2.0, -0.4),
                (4.0, 1.2),
                (-1.0, -1.5),
            ] {
                let cam = OrbitCamera {
                    yaw_rad: yaw,
                    pitch_rad: pitch,
                    ..OrbitCamera::new(up)
                };
                let target = cam.project_to_ndc(cam.target, ASPECT).unwrap();
                let above = cam
                    .project_to_ndc(cam.target + 0.3 * up.vector(), ASPECT)
                    .unwrap();
                assert!(target.x.abs() < 1e-4 && target.y.abs() < 1e-4, "{target}");
                assert!(
                    above.y > target.y + 0.01,
                    "{up:?} yaw {yaw} pitch {pitch}: above {above} target {target}"
                );
                assert!((0.0..=1.0).contains(&target.z));
            }
        }
    }

    /// The default views of both conventions are side views with +X to the right.
    #[test]
    fn default_side_view_has_x_to_the_right() {
        for up in [UpAxis::Z, UpAxis::Y] {
            let cam = OrbitCamera {
                yaw_rad: 0.0,
                pitch_rad: 0.0,
                ..OrbitCamera::new(up)
            };
            let right = cam.project_to_ndc(cam.target + Vec3::X, ASPECT).unwrap();
            assert!(right.x > 0.1 && right.y.abs() < 1e-4, "{up:?}: {right}");
        }
    }

    /// Catches an orbit that drifts in or out, or a pitch that flips over the pole.
    #[test]
    fn orbit_keeps_distance_and_clamps_pitch() {
        for up in [UpAxis::Z, UpAxis::Y] {
            let mut cam = OrbitCamera::new(up);
            for step in 0..100 {
                cam.orbit(0.37, if step < 50 { 0.2 } else { -0.25 });
                let d = cam.eye_in_world().distance(cam.target);
                assert!((d - cam.distance).abs() < 1e-4 * cam.distance, "{d}");
                assert!(cam.pitch_rad.abs() < std::f32::consts::FRAC_PI_2);
                assert!(cam.view_from_world().is_finite());
            }
        }
    }

    #[test]
    fn pan_moves_target_in_image_plane_and_zoom_scales_distance() {
        let mut cam = OrbitCamera::new(UpAxis::Z);
        let eye_to_target = cam.target - cam.eye_in_world();
        let before = cam.target;
        cam.pan(0.1, -0.2);
        let moved = cam.target - before;
        assert!(moved.length() > 0.1);
        assert!(moved.dot(eye_to_target).abs() < 1e-4);
        // Dragging up (dy < 0) moves the scene up, so the target moves down in the image.
        assert!(moved.dot(cam.screen_axes_in_world().1) < 0.0);

        cam.zoom(2.0);
        assert!((cam.distance - 8.0).abs() < 1e-5);
        cam.zoom(0.0);
        cam.zoom(f32::NAN);
        assert!((cam.distance - 8.0).abs() < 1e-5);
        cam.zoom(1e-9);
        assert!((cam.distance - MIN_DISTANCE_M).abs() < 1e-6);
    }
}
