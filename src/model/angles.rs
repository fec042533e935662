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
//! adduction are.
//!
//! Out of the sagittal plane ([`three_planes`]), where the landmarks give the segments' axial
//! orientation ([`crate::model::axes`]): each joint's angles are a Cardan sequence of the distal
//! segment's frame in the proximal one, as Plug-in Gait's (Kadaba et al. 1990; Davis et al. 1991):
//! flexion about the proximal medio-lateral axis, then adduction about the floating
//! antero-posterior axis, then rotation about the distal segment's own long axis. The frames,
//! x forward, y along the segment toward its proximal end, z to the subject's right:
//! - pelvis: as for the hip's flexion (the ASIS and the posterior markers);
//! - femur: y hip centre − knee centre, z the knee's flexion axis made normal to y;
//! - tibia: y knee − ankle centre, z the ankle's flexion axis made normal to y: Plug-in Gait's
//!   torsioned tibia, which its ankle angles read. Its knee angles read the untorsioned tibia
//!   (that one rotated back by the subject's tibial torsion, a clinical measurement of the
//!   static session that the files do not carry): ours read the torsioned one, so our knee
//!   rotation is Plug-in Gait's plus the tibial torsion, a constant offset. Where only the knee's
//!   axis is known the tibia takes it (Plug-in Gait's untorsioned tibia without a torsion): the
//!   knee's adduction, which needs only the tibia's long axis, is there, its rotation is not
//!   (zero by construction);
//! - foot: its long axis y from the toe to the heel (the ankle centre without a heel marker), z the
//!   forefoot's lateral axis (fifth − first metatarsal head) made normal to y, else the tibia's
//!   ankle axis, as Plug-in Gait's foot: then the foot's rotation about its long axis is the
//!   tibia's, and its inversion is not observed (NaN, not a zero by construction).
//!
//! Signs, as Plug-in Gait's and OpenSim's, the same on both sides: positive for hip and knee
//! internal rotation (the distal segment's front turns toward the mid-line), knee adduction +
//! (varus: the ankle toward the mid-line of the thigh), ankle inversion + (the sole turns toward the mid-line),
//! ankle internal rotation + (the toes toward the mid-line, relative to the tibia; Plug-in
//! Gait's `AnkleAngles` Z; the foot's progression in the lab is another angle). A value that a
//! missing landmark leaves unknown is NaN, and [`SideAngles::missing`] says why.

use std::collections::BTreeMap;

use glam::{DMat3, DVec3};
use serde::Serialize;

use crate::model::axes::JointAxes;
use crate::model::markerset::{pelvis_frame, Centres};

#[derive(Clone, Debug, Default, Serialize)]
pub struct SideAngles {
    pub hip_flexion_deg: Vec<f64>,
    pub hip_adduction_deg: Vec<f64>,
    pub knee_flexion_deg: Vec<f64>,
    pub ankle_dorsiflexion_deg: Vec<f64>,
    pub hip_rotation_deg: Vec<f64>,
    pub knee_adduction_deg: Vec<f64>,
    pub knee_rotation_deg: Vec<f64>,
    pub ankle_inversion_deg: Vec<f64>,
    pub ankle_rotation_deg: Vec<f64>,
    /// Why an angle out of the sagittal plane is not there (field name → why), per angle that
    /// is NaN throughout.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub missing: BTreeMap<String, String>,
}

/// The angles out of the sagittal plane that need a segment's axial orientation.
pub const AXIAL: [&str; 5] = [
    "hip_rotation_deg",
    "knee_adduction_deg",
    "knee_rotation_deg",
    "ankle_inversion_deg",
    "ankle_rotation_deg",
];

impl SideAngles {
    /// The angle named by its field (`knee_flexion_deg` …), `None` for another name.
    pub fn by_name(&self, name: &str) -> Option<&[f64]> {
        Some(match name {
            "hip_flexion_deg" => &self.hip_flexion_deg,
            "hip_adduction_deg" => &self.hip_adduction_deg,
            "knee_flexion_deg" => &self.knee_flexion_deg,
            "ankle_dorsiflexion_deg" => &self.ankle_dorsiflexion_deg,
            "hip_rotation_deg" => &self.hip_rotation_deg,
            "knee_adduction_deg" => &self.knee_adduction_deg,
            "knee_rotation_deg" => &self.knee_rotation_deg,
            "ankle_inversion_deg" => &self.ankle_inversion_deg,
            "ankle_rotation_deg" => &self.ankle_rotation_deg,
            _ => return None,
        })
    }

    fn axial_mut(&mut self) -> [&mut Vec<f64>; 5] {
        [
            &mut self.hip_rotation_deg,
            &mut self.knee_adduction_deg,
            &mut self.knee_rotation_deg,
            &mut self.ankle_inversion_deg,
            &mut self.ankle_rotation_deg,
        ]
    }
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

/// The pelvis's frame at frame `f` (x forward, y up, z to the right): from its landmarks, else
/// lateral from the hip centres and vertical from the lab.
fn pelvis_axes(pelvis: Option<&PelvisTrack>, f: usize, rh: DVec3, lh: DVec3, up: DVec3) -> DMat3 {
    match pelvis {
        Some(p) => pelvis_frame(p[f].0, p[f].1, p[f].2).1,
        None => {
            let z = (rh - lh).normalize_or_zero();
            let y = (up - z * up.dot(z)).normalize_or_zero();
            DMat3::from_cols(y.cross(z), y, z)
        }
    }
}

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
        let axes = pelvis_axes(pelvis, f, rh, lh, up);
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
        for v in sa.axial_mut() {
            *v = vec![f64::NAN; c.frames];
        }
        for name in AXIAL {
            sa.missing.insert(
                name.into(),
                "the centres alone (a skeleton's joints, a given or preset marker set, an adapted \
                 motion) give no segment's rotation about its long axis"
                    .into(),
            );
        }
    }
    out
}

/// A segment's frame: x forward, y along `long`, z toward `right` made normal to y; NaN when
/// either is missing.
fn segment(long: DVec3, right: DVec3) -> DMat3 {
    let y = long.normalize_or(DVec3::NAN);
    let z = (right - y * right.dot(y)).normalize_or(DVec3::NAN);
    DMat3::from_cols(y.cross(z), y, z)
}

/// The Cardan angles of the distal frame `d` in the proximal `p` (both x forward, y long, z
/// right), radians: [flexion about p's z, adduction about the floating x, rotation about d's
/// y], the rotation `p⁻¹ d = Rz(α) Rx(β) Ry(γ)`.
pub fn cardan_zxy(p: DMat3, d: DMat3) -> [f64; 3] {
    let r = p.transpose() * d;
    let (x, y, z) = (r.x_axis, r.y_axis, r.z_axis);
    [
        (-y.x).atan2(y.y),
        y.z.clamp(-1.0, 1.0).asin(),
        (-x.z).atan2(z.z),
    ]
}

/// One leg's tracks for [`three_planes`]: its centres and its axes (pointing laterally).
struct LegTracks<'a> {
    /// +1 for the right leg, −1 for the left (lateral is −right there; anatomical signs flip).
    sign: f64,
    centres: [Option<&'a [DVec3]>; 5],
    knee: Option<&'a [DVec3]>,
    ankle: Option<&'a [DVec3]>,
    foot: Option<&'a [DVec3]>,
    /// Labelled for the knee alignment device (its wands give no axis).
    device: bool,
}

impl LegTracks<'_> {
    /// [hip rotation, knee adduction, knee rotation, ankle inversion, ankle rotation] at frame
    /// `f`, degrees, with anatomical signs; NaN where a needed axis is not observed.
    fn at(&self, f: usize, pelvis: DMat3) -> [f64; 5] {
        let get = |t: Option<&[DVec3]>| t.map_or(DVec3::NAN, |t| t[f]);
        let [hip, knee, ankle, heel, toe] = self.centres.map(get);
        let s = self.sign;
        let knee_r = get(self.knee) * s;
        let ankle_r = get(self.ankle) * s;
        let femur = segment(hip - knee, knee_r);
        let torsioned = self.ankle.is_some();
        let tibia = segment(knee - ankle, if torsioned { ankle_r } else { knee_r });
        let back = if heel.is_finite() {
            heel - toe
        } else {
            ankle - toe
        };
        let foot_r = match self.foot {
            Some(_) => get(self.foot) * s,
            None => ankle_r,
        };
        let foot = segment(back, foot_r);
        let h = cardan_zxy(pelvis, femur);
        let k = cardan_zxy(femur, tibia);
        let a = cardan_zxy(tibia, foot);
        let only = |ok: bool, v: f64| if ok { s * v.to_degrees() } else { f64::NAN };
        [
            only(true, h[2]),
            only(true, k[1]),
            only(torsioned, k[2]),
            only(torsioned && self.foot.is_some(), a[2]),
            only(torsioned, a[1]),
        ]
    }

    /// Why each angle of [`AXIAL`] is missing, for those the axes cannot give.
    fn missing(&self) -> Vec<(&'static str, &'static str)> {
        let (knee, ankle) = if self.device {
            (
                "no knee flexion axis: a knee alignment device session (KAX, KD1, KD2 labelled): \
                 its thigh wand is placed freely, the thigh's rotation offset is its static trial's",
                "no ankle flexion axis: a knee alignment device session (KAX, KD1, KD2 labelled): \
                 its tibia wand is placed freely, the shank's rotation offset is its static trial's",
            )
        } else {
            (
                "no knee flexion axis: it needs both epicondyles, a lateral knee marker with the \
                 file's knee joint centre, or Plug-in Gait's thigh wand (THI) with its knee marker \
                 (KNE)",
                "no ankle flexion axis: it needs both malleoli, a lateral ankle marker with the \
                 file's ankle joint centre, or Plug-in Gait's tibia wand (TIB) with its ankle \
                 marker (ANK)",
            )
        };
        let foot = "no forefoot lateral axis (the first and fifth metatarsal heads): the foot's \
                    rotation about its long axis is not observed";
        let mut out = Vec::new();
        if self.knee.is_none() {
            out.extend([(AXIAL[0], knee), (AXIAL[1], knee), (AXIAL[2], knee)]);
        }
        if self.ankle.is_none() {
            if self.knee.is_some() {
                out.push((AXIAL[2], ankle));
            }
            out.extend([(AXIAL[3], ankle), (AXIAL[4], ankle)]);
        } else if self.foot.is_none() {
            out.push((AXIAL[3], foot));
        }
        out
    }
}

/// The angles out of the sagittal plane that need the segments' axial orientation (see the
/// module's documentation), into `out`, from the centres, the pelvis and the legs' axes.
pub fn three_planes(
    out: &mut Angles,
    c: &Centres,
    pelvis: Option<&PelvisTrack>,
    axes: &JointAxes,
    up: DVec3,
) {
    let legs = [("r", 1.0, &axes.right), ("l", -1.0, &axes.left)].map(|(p, sign, a)| {
        let t = |n: &str| c.trajectory(&format!("{p}_{n}"));
        let n = c.frames;
        fn lateral(x: &Option<crate::model::axes::AxisTrack>, n: usize) -> Option<&[DVec3]> {
            x.as_ref()
                .map(|x| x.lateral.as_slice())
                .filter(|l| l.len() == n)
        }
        LegTracks {
            sign,
            centres: [t("hip"), t("knee"), t("ankle"), t("heel"), t("toe")],
            knee: lateral(&a.knee, n),
            ankle: lateral(&a.ankle, n),
            foot: lateral(&a.foot, n),
            device: a.alignment_device,
        }
    });
    let (rh, lh) = (c.trajectory("r_hip"), c.trajectory("l_hip"));
    let per_frame = |f: usize| -> [[f64; 5]; 2] {
        let hip = |t: Option<&[DVec3]>| t.map_or(DVec3::NAN, |t| t[f]);
        let p = pelvis_axes(pelvis, f, hip(rh), hip(lh), up);
        [legs[0].at(f, p), legs[1].at(f, p)]
    };
    use rayon::prelude::*;
    let all: Vec<[[f64; 5]; 2]> = (0..c.frames).into_par_iter().map(per_frame).collect();
    for (k, sa) in [&mut out.right, &mut out.left].into_iter().enumerate() {
        for (j, v) in sa.axial_mut().into_iter().enumerate() {
            *v = all.iter().map(|x| x[k][j]).collect();
        }
        sa.missing.clear();
        for (name, why) in legs[k].missing() {
            sa.missing.insert(name.into(), why.into());
        }
        for name in AXIAL {
            let seen = sa
                .by_name(name)
                .is_some_and(|v| v.iter().any(|x| x.is_finite()));
            if !seen && !sa.missing.contains_key(name) {
                sa.missing.insert(
                    name.into(),
                    "its landmarks are missing in every frame".into(),
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::axes::{AxisTrack, LegAxes};

    fn rot(axis: DVec3, deg: f64) -> DMat3 {
        DMat3::from_axis_angle(axis, deg.to_radians())
    }

    #[test]
    fn cardan_recovers_its_sequence() {
        let p = rot(DVec3::new(0.3, 1.0, -0.2).normalize(), 25.0);
        let (a, b, g) = (35.0, -12.0, 20.0);
        let d = p * rot(DVec3::Z, a) * rot(DVec3::X, b) * rot(DVec3::Y, g);
        let got = cardan_zxy(p, d).map(f64::to_degrees);
        for (x, want) in got.iter().zip([a, b, g]) {
            assert!((x - want).abs() < 1e-9, "{got:?}");
        }
        assert!(cardan_zxy(p, segment(DVec3::NAN, DVec3::X))[1].is_nan());
    }

    /// A standing right leg (x forward, y up, z right) whose shank is turned and tilted by
    /// known angles: the knee's rotation and adduction read them with their anatomical signs,
    /// and the left leg, its mirror, reads the same.
    #[test]
    fn a_known_knee_posture_with_anatomical_signs() {
        let (internal, varus) = (15.0_f64, 6.0_f64);
        let names = ["hip", "knee", "ankle", "heel", "toe"];
        let mut c = Centres {
            names: Vec::new(),
            frames: 1,
            positions_m: Vec::new(),
        };
        let mut axes = JointAxes::default();
        for (p, s) in [("r", 1.0), ("l", -1.0)] {
            let knee = DVec3::new(0.0, 0.5, 0.1 * s);
            // The shank: varus tilts the ankle toward the mid-line (−z on the right), the
            // internal rotation turns its front toward the mid-line.
            let tilt = rot(DVec3::X, s * varus);
            let turn = rot(DVec3::Y, s * internal);
            let shank = tilt * turn;
            let ankle = knee - shank * DVec3::new(0.0, 0.45, 0.0);
            let heel = ankle + shank * DVec3::new(-0.05, -0.05, 0.0);
            let toe = ankle + shank * DVec3::new(0.15, -0.05, 0.0);
            let at = [DVec3::new(0.0, 0.95, 0.1 * s), knee, ankle, heel, toe];
            for (n, x) in names.iter().zip(at) {
                c.push(&format!("{p}_{n}"), vec![x]);
            }
            let track = |v: DVec3| {
                Some(AxisTrack {
                    lateral: vec![v * s],
                    how: String::new(),
                })
            };
            let leg = LegAxes {
                knee: track(DVec3::Z),
                ankle: track(shank * DVec3::Z),
                foot: None,
                alignment_device: false,
            };
            if s > 0.0 {
                axes.right = leg;
            } else {
                axes.left = leg;
            }
        }
        let mut out = sagittal(&c, None, DVec3::Y, vec![0.0]);
        three_planes(&mut out, &c, None, &axes, DVec3::Y);
        for sa in [&out.right, &out.left] {
            assert!((sa.knee_rotation_deg[0] - internal).abs() < 1e-6, "{sa:?}");
            assert!((sa.knee_adduction_deg[0] - varus).abs() < 1e-6, "{sa:?}");
            assert!(sa.hip_rotation_deg[0].abs() < 1e-9, "{sa:?}");
            // The foot rides with the shank: no ankle rotation; its inversion is not observed.
            assert!(sa.ankle_rotation_deg[0].abs() < 1e-6, "{sa:?}");
            assert!(sa.ankle_inversion_deg[0].is_nan());
            assert!(sa.missing.contains_key("ankle_inversion_deg"));
            assert!(!sa.missing.contains_key("knee_rotation_deg"));
        }
        // Without axes: NaN, and why.
        let mut bare = sagittal(&c, None, DVec3::Y, vec![0.0]);
        three_planes(&mut bare, &c, None, &JointAxes::default(), DVec3::Y);
        assert!(bare.right.hip_rotation_deg[0].is_nan());
        assert!(bare.right.missing["hip_rotation_deg"].contains("knee flexion axis"));
    }
}
