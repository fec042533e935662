//! The mechanical chain (Pronost & Dumont §4.1, §5.1, §6.2.3): a tree of pin (1 dof),
//! universal (2 dof) and spherical (3 dof) joints between articular centres, with segment
//! lengths and child offsets averaged over the motion, and the geometric reconstruction of the
//! joint-angle posture frame by frame.
//!
//! Presets (`assets/mechanics/*.json`): 38 dof (root 6, lumbar 2, hips, knees, ankles,
//! shoulders and elbows spherical) and 26 dof (knees, ankles and elbows pin), as the paper's
//! section 6.2.3. Each segment's frame has its y axis along the bone (joint → child centre) and
//! a pin joint turns about the parent segment's x axis (the modified Denavit–Hartenberg z axis
//! of that joint, with α = 0 between successive pins).
//!
//! Reconstruction (§5.1): a spherical joint aligns its bone exactly with the measured one; its
//! twist about the bone is chosen so that a following pin joint can reach the next centre (its
//! axis is made normal to the plane of the two bones), else it is the minimal rotation from the
//! previous frame. A pin joint takes the angle of the measured bone projected on its plane of
//! motion (the arc-cosine of the dot product, signed), so whatever lies out of that plane is the
//! reconstruction error — the cost of a 26-dof skeleton. A universal joint swings without twist.
//! Forward kinematics from the angles rebuilds the centres with the mean lengths.

use glam::{DMat3, DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::model::markerset::Centres;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    Pin,
    Universal,
    Spherical,
}

impl JointKind {
    pub fn dof(self) -> usize {
        match self {
            JointKind::Pin => 1,
            JointKind::Universal => 2,
            JointKind::Spherical => 3,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct JointDef {
    pub name: String,
    /// The joint's centre and the centre at the end of the segment it drives.
    pub centre: String,
    pub child: String,
    /// The joint whose segment carries this joint's centre (`root` for the pelvis).
    pub parent: String,
    pub kind: JointKind,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Mechanics {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub joints: Vec<JointDef>,
}

pub const PRESETS: [(&str, &str); 2] = [
    ("38", include_str!("../../assets/mechanics/38dof.json")),
    ("26", include_str!("../../assets/mechanics/26dof.json")),
];

impl Mechanics {
    pub fn preset(dof: usize) -> Option<Mechanics> {
        let key = dof.to_string();
        PRESETS
            .iter()
            .find(|(k, _)| *k == key)
            .and_then(|(_, j)| serde_json::from_str(j).ok())
    }
    /// Root (6) plus every joint's dof.
    pub fn dof(&self) -> usize {
        6 + self.joints.iter().map(|j| j.kind.dof()).sum::<usize>()
    }
}

/// Per-joint result of the reconstruction.
#[derive(Clone, Debug, Serialize)]
pub struct JointReport {
    pub name: String,
    pub dof: usize,
    /// RMS distance between the rebuilt and the measured child centre, m.
    pub reconstruction_rms_m: f64,
    /// Mean bone length used (joint → child), m.
    pub length_m: f64,
}

/// The rebuilt posture: every joint's segment orientation and the rebuilt centres.
#[derive(Clone, Debug, Default)]
pub struct Posture {
    /// Centre names in `rebuilt` order.
    pub names: Vec<String>,
    /// `rebuilt[centre][frame]`.
    pub rebuilt: Vec<Vec<DVec3>>,
    pub reports: Vec<JointReport>,
    pub dof: usize,
}

impl Posture {
    pub fn rebuilt(&self, name: &str) -> Option<&[DVec3]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.rebuilt[i].as_slice())
    }
}

/// Rotation taking unit vector `a` onto unit vector `b` by the shortest arc.
fn arc(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_quat(DQuat::from_rotation_arc(
        a.normalize_or_zero(),
        b.normalize_or_zero(),
    ))
}

fn root_frame(c: &Centres, f: usize) -> Option<(DVec3, DMat3)> {
    let (r, l) = (c.get(f, "r_hip")?, c.get(f, "l_hip")?);
    let o = (r + l) / 2.0;
    let up = c.get(f, "neck").map_or(DVec3::NAN, |n| n - o);
    let x = (r - l).normalize_or_zero();
    let y = (up - x * up.dot(x)).normalize_or_zero();
    let z = x.cross(y);
    let m = DMat3::from_cols(x, y, z);
    (o.is_finite() && m.is_finite() && x != DVec3::ZERO && y != DVec3::ZERO).then_some((o, m))
}

/// Reconstructs the posture of every frame with the chain and reports the cost per joint.
pub fn reconstruct(mech: &Mechanics, c: &Centres) -> Posture {
    let n = c.frames;
    // Joints whose centres exist.
    let joints: Vec<&JointDef> = mech
        .joints
        .iter()
        .filter(|j| c.index(&j.centre).is_some() && c.index(&j.child).is_some())
        .collect();
    // Resolved once: each joint's centre and child tracks, its parent joint (None: the root) and
    // the child track of a following pin joint.
    let track = |name: &str| c.trajectory(name).unwrap_or(&[]);
    let centre_t: Vec<&[DVec3]> = joints.iter().map(|j| track(&j.centre)).collect();
    let child_t: Vec<&[DVec3]> = joints.iter().map(|j| track(&j.child)).collect();
    let parent_of: Vec<Option<Option<usize>>> = joints
        .iter()
        .map(|j| {
            if j.parent == "root" {
                Some(None)
            } else {
                joints.iter().position(|x| x.name == j.parent).map(Some)
            }
        })
        .collect();
    let next_pin_t: Vec<Option<&[DVec3]>> = joints
        .iter()
        .map(|j| {
            joints
                .iter()
                .find(|x| x.parent == j.name && x.kind == JointKind::Pin)
                .map(|np| track(&np.child))
        })
        .collect();
    let finite = |t: &[DVec3], f: usize| t.get(f).copied().filter(|p| p.is_finite());
    // Mean offset of each joint centre in its parent's segment frame, and mean bone lengths.
    // Segment orientations, stored as quaternions (NaN: unknown) to keep an hour of capture
    // small; `world(k, f)` gives the matrix back.
    let mut frames_world: Vec<Vec<DQuat>> = vec![vec![DQuat::NAN; n]; joints.len()];
    fn world(fw: &[Vec<DQuat>], k: usize, f: usize) -> Option<DMat3> {
        let q = fw[k][f];
        q.is_finite().then(|| DMat3::from_quat(q))
    }
    let lengths: Vec<f64> = joints
        .iter()
        .map(|j| {
            crate::model::body::mean_distance(
                c.trajectory(&j.centre).unwrap_or(&[]),
                c.trajectory(&j.child).unwrap_or(&[]),
            )
            .unwrap_or(0.0)
        })
        .collect();
    let roots: Vec<Option<(DVec3, DMat3)>> = (0..n).map(|f| root_frame(c, f)).collect();
    // Orientation of each segment, frame by frame, parents first (the file lists parents first).
    for (k, j) in joints.iter().enumerate() {
        let next_pin = next_pin_t[k];
        let mut previous: Option<DMat3> = None;
        for f in 0..n {
            let parent_rot = match parent_of[k] {
                Some(None) => roots[f].map(|r| r.1),
                Some(Some(p)) => world(&frames_world, p, f),
                None => None,
            };
            let (Some(rp), Some(a), Some(b)) =
                (parent_rot, finite(centre_t[k], f), finite(child_t[k], f))
            else {
                continue;
            };
            let bone = (b - a).normalize_or_zero();
            if !bone.is_finite() || bone == DVec3::ZERO {
                continue;
            }
            let rot = match j.kind {
                JointKind::Pin => {
                    // Turn about the parent's x axis: project the bone on the parent's y–z plane.
                    let local = rp.transpose() * bone;
                    let theta = (-local.z).atan2(local.y);
                    rp * DMat3::from_rotation_x(-theta)
                }
                JointKind::Universal => arc(rp.y_axis, bone) * rp,
                JointKind::Spherical => {
                    let base = match previous {
                        Some(prev) => arc(prev.y_axis, bone) * prev,
                        None => arc(rp.y_axis, bone) * rp,
                    };
                    let normal = next_pin.and_then(|np| {
                        let g = finite(np, f)?;
                        let next = (g - b).normalize_or_zero();
                        let nrm = bone.cross(next);
                        (nrm.length() > 0.05).then(|| nrm.normalize())
                    });
                    match normal {
                        Some(nrm) => {
                            // Twist about the bone so that x lines up with ±normal (the sign
                            // nearest the previous orientation keeps angles continuous).
                            let x = if nrm.dot(base.x_axis) < 0.0 {
                                -nrm
                            } else {
                                nrm
                            };
                            DMat3::from_cols(x, bone, x.cross(bone))
                        }
                        None => base,
                    }
                }
            };
            frames_world[k][f] = DQuat::from_mat3(&rot);
            previous = Some(rot);
        }
    }
    // Forward kinematics with the mean lengths and mean child offsets.
    // Offsets of joint centres carried by a segment (e.g. hips on the pelvis, shoulders on the
    // trunk), in that segment's frame, averaged over the motion.
    let carrier = |k: usize, f: usize| -> Option<(DVec3, DMat3)> {
        match parent_of[k]? {
            None => roots[f],
            Some(p) => {
                let r = world(&frames_world, p, f)?;
                Some((finite(centre_t[p], f)?, r))
            }
        }
    };
    let mut offsets = Vec::with_capacity(joints.len());
    for (k, centre) in centre_t.iter().enumerate() {
        let (mut s, mut m) = (DVec3::ZERO, 0);
        for f in 0..n {
            if let (Some((o, r)), Some(p)) = (carrier(k, f), finite(centre, f)) {
                let l = r.transpose() * (p - o);
                if l.is_finite() {
                    s += l;
                    m += 1;
                }
            }
        }
        offsets.push(if m > 0 { s / m as f64 } else { DVec3::NAN });
    }
    let mut pos: Vec<Vec<DVec3>> = vec![vec![DVec3::NAN; n]; joints.len()];
    let mut child_pos: Vec<Vec<DVec3>> = vec![vec![DVec3::NAN; n]; joints.len()];
    for f in 0..n {
        for k in 0..joints.len() {
            let base = match parent_of[k] {
                Some(None) => roots[f].map(|(o, r)| o + r * offsets[k]),
                Some(Some(p)) => world(&frames_world, p, f).map(|r| pos[p][f] + r * offsets[k]),
                None => None,
            };
            let (Some(p), Some(r)) = (base, world(&frames_world, k, f)) else {
                continue;
            };
            pos[k][f] = p;
            child_pos[k][f] = p + r.y_axis * lengths[k];
        }
    }
    let mut posture = Posture {
        dof: 6 + joints.iter().map(|j| j.kind.dof()).sum::<usize>(),
        ..Default::default()
    };
    for (k, j) in joints.iter().enumerate() {
        let measured = c.trajectory(&j.child).unwrap_or(&[]);
        let (mut s, mut m) = (0.0, 0);
        for f in 0..n {
            let d = (child_pos[k][f] - measured[f]).length_squared();
            if d.is_finite() {
                s += d;
                m += 1;
            }
        }
        posture.reports.push(JointReport {
            name: j.name.clone(),
            dof: j.kind.dof(),
            reconstruction_rms_m: if m > 0 {
                (s / m as f64).sqrt()
            } else {
                f64::NAN
            },
            length_m: lengths[k],
        });
        // Moved, not copied: an hour of capture carries 20 of these.
        for (name, t) in [(&j.centre, &mut pos[k]), (&j.child, &mut child_pos[k])] {
            if !posture.names.contains(name) {
                posture.names.push(name.clone());
                posture.rebuilt.push(std::mem::take(t));
            }
        }
    }
    posture
}

/// Per frame, the summed distance between the centres of gravity of the limbs of two rebuilt
/// postures of the same body (the paper's figure 7, 38 vs 26 dof). A limb counts when both
/// postures rebuilt its two centres.
pub fn limb_cog_distance(body: &crate::model::body::Body, a: &Posture, b: &Posture) -> Vec<f64> {
    let n = a.rebuilt.first().map_or(0, Vec::len);
    let mut out = vec![0.0; n];
    for s in &body.segments {
        // A segment whose proximal centre is not a chain centre (the foot runs heel → toe) is
        // measured from the chain joint that carries it (the ankle).
        let prox = |p: &'_ Posture| -> Option<Vec<DVec3>> {
            p.rebuilt(&s.proximal)
                .or_else(|| {
                    s.name
                        .strip_suffix("foot")
                        .and_then(|side| p.rebuilt(&format!("{side}ankle")))
                })
                .map(<[DVec3]>::to_vec)
        };
        let (Some(ap), Some(ad), Some(bp), Some(bd)) =
            (prox(a), a.rebuilt(&s.distal), prox(b), b.rebuilt(&s.distal))
        else {
            continue;
        };
        for f in 0..n {
            let ca = ap[f] + (ad[f] - ap[f]) * s.com_from_proximal;
            let cb = bp[f] + (bd[f] - bp[f]) * s.com_from_proximal;
            let d = (ca - cb).length();
            if d.is_finite() {
                out[f] += d;
            }
        }
    }
    out
}
