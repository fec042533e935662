//! The segments' axial orientation: per leg, the knee's and the ankle's flexion axes and the
//! forefoot's lateral axis, per frame, from the landmarks that give them (the articular centres
//! alone give each segment's long axis, not its rotation about it). The angles out of the
//! sagittal plane ([`crate::model::angles::three_planes`]) read them.
//!
//! Each axis is a unit vector pointing laterally (away from the mid-line), NaN in a frame where a
//! landmark it needs is missing; the first source the trial has, in this order:
//! - knee: the lateral epicondyle − the medial one; else the lateral knee marker − the file's knee
//!   joint centre (KJC); else Plug-in Gait's thigh plane: the one thigh wand marker (THI), the
//!   lateral knee marker (KNE) and the hip centre span the femur's frontal plane (Davis et al.
//!   1991; Plug-in Gait places its knee centre in it by the chord function), the axis is the
//!   plane's direction normal to the femur's long axis (hip − knee centre). A lateral marker alone
//!   gives no axis: its knee centre is the marker moved along the pelvis's lateral axis, which
//!   would make the femur's rotation the pelvis's.
//! - ankle: likewise, the malleoli; else the lateral ankle marker − the file's AJC; else the
//!   shank plane of the one tibia wand marker (TIB), the lateral ankle marker (ANK) and the knee
//!   centre: Plug-in Gait's "torsioned" tibia, whose flexion axis is the ankle's.
//! - forefoot: the fifth metatarsal head − the first (both needed).
//!
//! The wands' planes are not used on a side labelled for Plug-in Gait's knee alignment device
//! (`KAX`, `KD1`, `KD2`, as sub_labels' trials): with the device the wands are placed freely, and
//! the thigh's and shank's rotation offsets come from its static trial, which the walk does not
//! carry (on sub_labels the wands' planes put the left hip's rotation 47° from Plug-in Gait's).
//!
//! Only sets made from the trial's anatomy ([`crate::model::landmarks::resolve`]) have them: a
//! given `--markerset`, a preset, a skeleton's joints (BVH, glTF) and an adapted motion have
//! centres only, so no axis (and their angles out of the sagittal plane are NaN, with why).

use glam::DVec3;

use crate::model::landmarks::Found;
use crate::model::markerset::Centres;
use crate::trial::{Markers, Side};

/// One axis of one leg: per frame, a unit vector pointing laterally (NaN where it is not
/// observed), and how it was found.
#[derive(Clone, Debug, Default)]
pub struct AxisTrack {
    pub lateral: Vec<DVec3>,
    pub how: String,
}

/// A leg's axes, `None` where the trial's landmarks give none.
#[derive(Clone, Debug, Default)]
pub struct LegAxes {
    /// The knee's flexion axis (the femur's medio-lateral axis).
    pub knee: Option<AxisTrack>,
    /// The ankle's flexion axis (Plug-in Gait's torsioned tibia's medio-lateral axis).
    pub ankle: Option<AxisTrack>,
    /// The forefoot's lateral axis (fifth − first metatarsal head).
    pub foot: Option<AxisTrack>,
    /// The side is labelled for the knee alignment device: its wands give no axis.
    pub alignment_device: bool,
}

/// Both legs' axes (per frame; the three-plane angles read them as the model is made).
#[derive(Clone, Debug, Default)]
pub struct JointAxes {
    pub right: LegAxes,
    pub left: LegAxes,
}

impl JointAxes {
    /// Every axis found, to filter them.
    pub fn tracks_mut(&mut self) -> Vec<&mut AxisTrack> {
        [&mut self.right, &mut self.left]
            .into_iter()
            .flat_map(|l| [&mut l.knee, &mut l.ankle, &mut l.foot])
            .filter_map(|a| a.as_mut())
            .collect()
    }

    /// One line per axis found ("r knee axis: …"), for the model's notes.
    pub fn notes(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (p, leg) in [("r", &self.right), ("l", &self.left)] {
            for (what, a) in [
                ("knee", &leg.knee),
                ("ankle", &leg.ankle),
                ("forefoot", &leg.foot),
            ] {
                if let Some(a) = a {
                    out.push(format!("{p}_{what} axis: {}", a.how));
                }
            }
        }
        out
    }
}

/// The roles that give one joint's axis: lateral landmark, medial landmark, the file's joint
/// centre, the segment's wand.
struct Roles {
    lateral: &'static str,
    medial: &'static str,
    centre: &'static str,
    wand: &'static str,
}

const KNEE: Roles = Roles {
    lateral: "knee_lat",
    medial: "knee_med",
    centre: "kjc",
    wand: "thigh",
};

const ANKLE: Roles = Roles {
    lateral: "ankle_lat",
    medial: "ankle_med",
    centre: "ajc",
    wand: "shank",
};

/// One side's landmarks as tracks.
struct Leg<'a> {
    found: &'a Found,
    markers: &'a Markers,
    side: Side,
    /// Labelled for the knee alignment device: the wands' planes are not the joints'.
    device: bool,
}

impl Leg<'_> {
    /// The first label of a role and its track (`None` when the role or its data is absent).
    fn track(&self, role: &str) -> Option<(String, Vec<DVec3>)> {
        let f = self.found.get(role, self.side).into_iter().next()?;
        let i = self.markers.find(&f.label)?;
        let n = self.markers.frames;
        Some((
            f.label.clone(),
            (0..n).map(|k| self.markers.at(k, i)).collect(),
        ))
    }

    /// A joint's axis from its landmarks: condyles, lateral − centre, or the wand's plane
    /// through `proximal` (the segment's proximal centre) and normal to proximal − `joint`.
    fn axis(
        &self,
        r: &Roles,
        proximal: Option<&[DVec3]>,
        joint: Option<&[DVec3]>,
    ) -> Option<AxisTrack> {
        let (lat_label, lat) = self.track(r.lateral)?;
        let other = self.track(r.medial).map(|m| (m, "−")).or_else(|| {
            self.track(r.centre)
                .map(|c| (c, "− the file's joint centre"))
        });
        if let Some(((label, m), word)) = other {
            return Some(AxisTrack {
                lateral: lat.iter().zip(&m).map(|(l, m)| unit(*l - *m)).collect(),
                how: format!("{lat_label} {word} {label}"),
            });
        }
        // Plug-in Gait's wand: only one marker spans the plane (a cluster's would not).
        let wands = self.found.get(r.wand, self.side);
        let ([_], Some(p), Some(j), false) = (wands.as_slice(), proximal, joint, self.device)
        else {
            return None;
        };
        let (wand_label, w) = self.track(r.wand)?;
        let lateral = (0..lat.len())
            .map(|f| {
                let n = (w[f] - p[f]).cross(lat[f] - p[f]);
                let a = unit(n.cross(p[f] - j[f]));
                if a.dot(lat[f] - j[f]) < 0.0 {
                    -a
                } else {
                    a
                }
            })
            .collect();
        Some(AxisTrack {
            lateral,
            how: format!(
                "Plug-in Gait's plane of {wand_label}, {lat_label} and the proximal centre, normal to the long axis"
            ),
        })
    }

    fn forefoot(&self) -> Option<AxisTrack> {
        let (l5, m5) = self.track("mt5")?;
        let (l1, m1) = self.track("mt1")?;
        Some(AxisTrack {
            lateral: m5.iter().zip(&m1).map(|(a, b)| unit(*a - *b)).collect(),
            how: format!("{l5} − {l1}"),
        })
    }
}

fn unit(v: DVec3) -> DVec3 {
    v.normalize_or(DVec3::NAN)
}

/// Both legs' axes from the trial's landmarks (`found`: their roles) and the centres (the hips,
/// knees and ankles as made, before any low-pass).
pub fn find(found: &Found, markers: &Markers, centres: &Centres) -> JointAxes {
    let leg = |side: Side| {
        let p = if side == Side::Left { "l" } else { "r" };
        let c = |n: &str| centres.trajectory(&format!("{p}_{n}"));
        // The device's labels as the landmark table reads any label (prefix, case, separators).
        let device = markers.labels.iter().any(|l| {
            let n = crate::model::landmarks::normalise(l);
            ["kax", "kd1", "kd2"].iter().any(|k| n == format!("{p}{k}"))
        });
        let l = Leg {
            found,
            markers,
            side,
            device,
        };
        LegAxes {
            knee: l.axis(&KNEE, c("hip"), c("knee")),
            ankle: l.axis(&ANKLE, c("knee"), c("ankle")),
            foot: l.forefoot(),
            alignment_device: device,
        }
    };
    JointAxes {
        right: leg(Side::Right),
        left: leg(Side::Left),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Plug-in Gait's thigh plane gives the knee's axis of a femur turned about its long axis;
    /// labelled for the knee alignment device, the same wand gives none.
    #[test]
    fn the_thigh_wand_plane_gives_the_knee_axis() {
        let axis = glam::DMat3::from_rotation_y(0.3) * DVec3::Z;
        let (hip, knee) = (DVec3::new(0.0, 0.9, 0.1), DVec3::new(0.02, 0.5, 0.1));
        let make = |extra: &[&str]| {
            let mut labels = vec!["RTHI".to_string(), "RKNE".to_string()];
            labels.extend(extra.iter().map(|s| s.to_string()));
            let mut m = Markers::new(labels, 1);
            m.set(0, 0, (hip + knee) / 2.0 + axis * 0.08);
            m.set(0, 1, knee + axis * 0.06);
            for k in 2..m.count() {
                m.set(0, k, knee);
            }
            m
        };
        let mut c = Centres {
            frames: 1,
            ..Default::default()
        };
        c.push("r_hip", vec![hip]);
        c.push("r_knee", vec![knee]);
        let m = make(&[]);
        let a = find(&Found::of(&m), &m, &c);
        let k = a.right.knee.expect("the wand's plane");
        // The plane's direction normal to the femur's long axis.
        let long = (hip - knee).normalize();
        let want = (axis - long * axis.dot(long)).normalize();
        assert!((k.lateral[0] - want).length() < 1e-9, "{:?}", k.lateral);
        assert!(k.how.contains("RTHI"), "{}", k.how);
        assert!(a.left.knee.is_none() && a.right.ankle.is_none());
        let m = make(&["RKAX"]);
        let a = find(&Found::of(&m), &m, &c);
        assert!(a.right.knee.is_none() && a.right.alignment_device);
    }
}
