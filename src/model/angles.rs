//! Sagittal joint angles from articular centres (Pronost & Dumont §5.1). The knee and ankle are
//! pin joints: their angle is the arc-cosine of the dot product of the limb vectors. The hip is
//! spherical; its flexion is the thigh's angle in the pelvis's sagittal plane.
//!
//! Signs (as OpenSim's gait models): hip flexion + when the knee is in front of the hip, knee
//! flexion + when bent (0 straight), ankle dorsiflexion + when the toes rise toward the shank
//! (0 with the heel–toe line perpendicular to the shank).
//!
//! The hip's adduction (frontal plane) is the thigh's angle out of the pelvis's sagittal plane,
//! positive when the knee moves toward the mid-line: the second angle of a flexion-first Cardan
//! sequence of the thigh's long axis in the pelvis's frame, as Plug-in Gait's and OpenSim's hip
//! adduction are (its rotation needs the thigh's own axis, which a hip–knee line does not give).

use glam::DVec3;
use serde::Serialize;

use crate::model::markerset::{pelvis_frame, Centres};

#[derive(Clone, Debug, Default, Serialize)]
pub struct SideAngles {
    pub hip_flexion_deg: Vec<f64>,
    pub hip_adduction_deg: Vec<f64>,
    pub knee_flexion_deg: Vec<f64>,
    pub ankle_dorsiflexion_deg: Vec<f64>,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct Angles {
    pub time_s: Vec<f64>,
    pub left: SideAngles,
    pub right: SideAngles,
}

fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    // NaN (not 90°) when a centre is missing.
    let c = a
        .normalize_or(DVec3::NAN)
        .dot(b.normalize_or(DVec3::NAN))
        .clamp(-1.0, 1.0);
    c.acos().to_degrees()
}

/// Pelvis landmarks (right ASIS, left ASIS, sacrum) per frame, when the set has them.
pub type PelvisTrack = Vec<(DVec3, DVec3, DVec3)>;

/// Angles of both legs at every frame. `up` is the lab vertical (used for the pelvis frame
/// when there are no pelvis landmarks: lateral from the hip centres, vertical from the lab).
pub fn sagittal(c: &Centres, pelvis: Option<&PelvisTrack>, up: DVec3, time_s: Vec<f64>) -> Angles {
    let mut out = Angles {
        time_s,
        ..Default::default()
    };
    let idx = |n: &str| c.index(n);
    let get = |f: usize, i: Option<usize>| i.map_or(DVec3::NAN, |i| c.at(f, i));
    let names = |s: &str| {
        [
            idx(&format!("{s}_knee")),
            idx(&format!("{s}_ankle")),
            idx(&format!("{s}_heel")),
            idx(&format!("{s}_toe")),
        ]
    };
    let (ri, li) = (names("r"), names("l"));
    let (rhi, lhi) = (idx("r_hip"), idx("l_hip"));
    // Each frame on its own, in parallel (an hour is a third of a second of arc-cosines):
    // right hip, knee, ankle, hip adduction, then left.
    let per_frame = |f: usize| -> [f64; 8] {
        let (rh, lh) = (get(f, rhi), get(f, lhi));
        let axes = match pelvis {
            Some(p) => pelvis_frame(p[f].0, p[f].1, p[f].2).1,
            None => {
                let z = (rh - lh).normalize_or_zero();
                let y = (up - z * up.dot(z)).normalize_or_zero();
                glam::DMat3::from_cols(y.cross(z), y, z)
            }
        };
        let mut v = [0.0; 8];
        for (k, (ids, hip)) in [(&ri, rh), (&li, lh)].into_iter().enumerate() {
            let knee = get(f, ids[0]);
            let ankle = get(f, ids[1]);
            let heel = get(f, ids[2]);
            let toe = get(f, ids[3]);
            let thigh = knee - hip;
            let shank = ankle - knee;
            v[4 * k] = thigh
                .dot(axes.x_axis)
                .atan2(-thigh.dot(axes.y_axis))
                .to_degrees();
            v[4 * k + 1] = angle_deg(thigh, shank);
            v[4 * k + 2] = angle_deg(shank, toe - heel) - 90.0;
            // The pelvis's z points to the right: the right knee moves medially toward −z.
            let medial = if k == 0 { -axes.z_axis } else { axes.z_axis };
            let along = thigh.normalize_or(DVec3::NAN).dot(medial).clamp(-1.0, 1.0);
            v[4 * k + 3] = along.asin().to_degrees();
        }
        v
    };
    use rayon::prelude::*;
    let all: Vec<[f64; 8]> = (0..c.frames).into_par_iter().map(per_frame).collect();
    for (k, sa) in [&mut out.right, &mut out.left].into_iter().enumerate() {
        sa.hip_flexion_deg = all.iter().map(|v| v[4 * k]).collect();
        sa.knee_flexion_deg = all.iter().map(|v| v[4 * k + 1]).collect();
        sa.ankle_dorsiflexion_deg = all.iter().map(|v| v[4 * k + 2]).collect();
        sa.hip_adduction_deg = all.iter().map(|v| v[4 * k + 3]).collect();
    }
    out
}
