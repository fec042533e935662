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
//! reconstruction error — the cost of a 26-dof skeleton. A universal joint is a Cardan joint:
//! about the parent's x, then about the new z. Forward kinematics from the angles rebuilds the
//! centres with the mean lengths.
//!
//! The same chain in the modified Denavit–Hartenberg notation of Khalil & Kleinfinger (1986),
//! for a tree: [`Posture::kk`] has one row per revolute axis (σ = 0: x then z then y of a
//! spherical joint, x then z of a universal one, x of a pin) and one fixed frame (σ = 2) per
//! chain end, each with its antecedent and (γ, b, α, d, θ, r): the frame is
//! `Rz(γ)·Tz(b)·Rx(α)·Tx(d)·Rz(θ + q)·Tz(r)` from its antecedent's. The lengths are the
//! motion's mean offsets and bone lengths; α, θ (and γ) follow from the axes the mechanics file
//! gives each joint kind. [`kk_forward`] rebuilds the centres from the table and the joint
//! variables ([`kk_variables`]) exactly as the chain does (test
//! `kk_table_rebuilds_the_posture`).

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
    /// The chain as a Khalil–Kleinfinger table (see the module documentation).
    pub kk: Vec<KkRow>,
    /// Each joint's segment orientation per frame (`[joint][frame]`, NaN: unknown), kept only
    /// by [`reconstruct_keeping_orientations`] (an hour of capture would carry 20 of these).
    pub orientations: Vec<Vec<DQuat>>,
    /// The joints behind `orientations`, in the chain's order: (parent joint, kind); `None`
    /// parent: the root.
    pub joint_tree: Vec<(Option<usize>, JointKind)>,
}

/// One frame of the Khalil–Kleinfinger table.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct KkRow {
    /// The joint, and the axis of the segment frame it turns about ("x", "z", "y"), or "end".
    pub joint: String,
    pub axis: &'static str,
    /// The row this frame is placed from; `None`: the root (pelvis) frame.
    pub antecedent: Option<usize>,
    /// 0: revolute; 2: fixed (a chain end).
    pub sigma: u8,
    pub gamma_rad: f64,
    pub b_m: f64,
    pub alpha_rad: f64,
    pub d_m: f64,
    /// θ at zero joint variable.
    pub theta_rad: f64,
    pub r_m: f64,
    /// The centre the frame's origin sits on, where it is the first of its joint or an end.
    pub origin: Option<String>,
    /// The joint (index in [`Posture::joint_tree`]) and its axis whose variable turns this frame;
    /// `None` for a fixed frame.
    #[serde(skip)]
    pub variable: Option<(usize, usize)>,
}

impl KkRow {
    /// A row from the parameters [`kk_parameters`] gives.
    /// `variable`: the joint's index and the axis's (a revolute row), or `None` (a fixed frame).
    fn new(
        joint: &JointDef,
        axis: &'static str,
        antecedent: Option<usize>,
        variable: Option<(usize, usize)>,
        [gamma_rad, b_m, alpha_rad, d_m, theta_rad, r_m]: [f64; 6],
        origin: Option<String>,
    ) -> KkRow {
        KkRow {
            joint: joint.name.clone(),
            axis,
            antecedent,
            sigma: if variable.is_some() { 0 } else { 2 },
            variable,
            gamma_rad,
            b_m,
            alpha_rad,
            d_m,
            theta_rad,
            r_m,
            origin,
        }
    }

    /// The frame from its antecedent's for joint variable `q` (rad; 0 for a fixed frame).
    pub fn transform(&self, q: f64) -> (DMat3, DVec3) {
        let (rz_g, rx_a, rz_t) = (
            DMat3::from_rotation_z(self.gamma_rad),
            DMat3::from_rotation_x(self.alpha_rad),
            DMat3::from_rotation_z(self.theta_rad + q),
        );
        let rot = rz_g * rx_a * rz_t;
        let t = DVec3::Z * self.b_m + rz_g * DVec3::X * self.d_m + rot * DVec3::Z * self.r_m;
        (rot, t)
    }
}

/// The Khalil–Kleinfinger parameters of a constant frame change (rotation `c`, translation `t`
/// of the new frame in the old one): `c = Rz(γ)·Rx(α)·Rz(θ)`, `t = b·z + d·n + r·z'` with
/// `n = Rz(γ)·x` the common normal of the two z axes.
pub fn kk_parameters(c: DMat3, t: DVec3) -> [f64; 6] {
    let zj = c * DVec3::Z;
    let xj = c * DVec3::X;
    let cross = DVec3::Z.cross(zj);
    let (n, alpha) = if cross.length() > 1e-9 {
        (cross.normalize(), cross.length().atan2(zj.z))
    } else {
        // Parallel z axes: the normal runs along the offset's part across them.
        let across = DVec3::new(t.x, t.y, 0.0);
        let n = if across.length() > 1e-12 {
            across.normalize()
        } else {
            DVec3::X
        };
        (
            n,
            if zj.z > 0.0 {
                0.0
            } else {
                std::f64::consts::PI
            },
        )
    };
    let gamma = n.y.atan2(n.x);
    let theta = n.cross(xj).dot(zj).atan2(n.dot(xj));
    let (b, d, r) = if cross.length() > 1e-9 {
        let m = DMat3::from_cols(DVec3::Z, n, zj);
        let x = m.inverse() * t;
        (x.x, x.y, x.z)
    } else {
        (t.z, DVec3::new(t.x, t.y, 0.0).length(), 0.0)
    };
    [gamma, b, alpha, d, theta, r]
}

/// The axes a joint kind turns about, in order, in its segment's frame.
fn joint_axes(kind: JointKind) -> &'static [&'static str] {
    match kind {
        JointKind::Pin => &["x"],
        JointKind::Universal => &["x", "z"],
        JointKind::Spherical => &["x", "z", "y"],
    }
}

/// The Denavit–Hartenberg frame of an axis in the segment frame: z along the axis (a cyclic
/// permutation, so right-handed).
fn axis_frame(axis: &str) -> DMat3 {
    match axis {
        "x" => DMat3::from_cols(DVec3::Y, DVec3::Z, DVec3::X),
        "y" => DMat3::from_cols(DVec3::Z, DVec3::X, DVec3::Y),
        _ => DMat3::IDENTITY,
    }
}

/// The joint variables of one joint (rad, one per axis of [`joint_axes`]) from its segment's
/// rotation relative to its parent's.
fn joint_variables(kind: JointKind, rel: DMat3) -> Vec<f64> {
    // rel.col(c)[r] is the (row r, column c) element.
    let e = |r: usize, c: usize| rel.col(c)[r];
    match kind {
        JointKind::Pin => vec![e(2, 1).atan2(e(1, 1))],
        JointKind::Universal => vec![e(2, 1).atan2(e(1, 1)), (-e(0, 1)).clamp(-1.0, 1.0).asin()],
        // Rx(a)·Rz(b)·Ry(c).
        JointKind::Spherical => vec![
            e(2, 1).atan2(e(1, 1)),
            (-e(0, 1)).clamp(-1.0, 1.0).asin(),
            e(0, 2).atan2(e(0, 0)),
        ],
    }
}

/// Every row's joint variable at frame `f` (rad; 0 for fixed frames), from the orientations
/// kept by [`reconstruct_keeping_orientations`]; `None` where a frame's pose is unknown.
pub fn kk_variables(p: &Posture, c: &Centres, f: usize) -> Option<Vec<f64>> {
    let root = root_frame(c, f)?.1;
    let rot = |k: usize| -> Option<DMat3> {
        let q = *p.orientations.get(k)?.get(f)?;
        q.is_finite().then(|| DMat3::from_quat(q))
    };
    let mut per_joint = Vec::with_capacity(p.joint_tree.len());
    for (k, &(parent, kind)) in p.joint_tree.iter().enumerate() {
        let rp = match parent {
            None => root,
            Some(j) => rot(j)?,
        };
        per_joint.push(joint_variables(kind, rp.transpose() * rot(k)?));
    }
    p.kk.iter()
        .map(|row| match row.variable {
            None => Some(0.0),
            Some((k, i)) => per_joint.get(k)?.get(i).copied(),
        })
        .collect()
}

/// Forward kinematics of the Khalil–Kleinfinger table from the root frame (origin, axes) and
/// the joint variables: every row's frame in the world (origin, axes).
pub fn kk_forward(rows: &[KkRow], root: (DVec3, DMat3), q: &[f64]) -> Vec<(DVec3, DMat3)> {
    let mut out: Vec<(DVec3, DMat3)> = Vec::with_capacity(rows.len());
    for (i, row) in rows.iter().enumerate() {
        let (o, r) = match row.antecedent {
            None => root,
            Some(a) => out[a],
        };
        let (c, t) = row.transform(q.get(i).copied().unwrap_or(0.0));
        out.push((o + r * t, r * c));
    }
    out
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

/// The root (pelvis) frame at frame `f`: origin between the hips, x toward the right hip, y up
/// toward the neck.
pub fn root_frame(c: &Centres, f: usize) -> Option<(DVec3, DMat3)> {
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
    reconstruct_with(mech, c, false)
}

/// [`reconstruct`], keeping every segment's orientation (for [`kk_variables`]).
pub fn reconstruct_keeping_orientations(mech: &Mechanics, c: &Centres) -> Posture {
    reconstruct_with(mech, c, true)
}

/// A chain resolved on a motion's centres, once: the joints whose centres exist, each one's
/// centre and child tracks, its parent joint (`Some(None)`: the root; `None`: a parent not
/// there), the child track of a following pin joint, the mean bone lengths and the root frames.
struct Resolved<'a> {
    joints: Vec<&'a JointDef>,
    centre_t: Vec<&'a [DVec3]>,
    child_t: Vec<&'a [DVec3]>,
    parent_of: Vec<Option<Option<usize>>>,
    next_pin_t: Vec<Option<&'a [DVec3]>>,
    lengths: Vec<f64>,
    roots: Vec<Option<(DVec3, DMat3)>>,
    frames: usize,
}

fn finite(t: &[DVec3], f: usize) -> Option<DVec3> {
    t.get(f).copied().filter(|p| p.is_finite())
}

/// A segment's orientation, stored as a quaternion (NaN: unknown), as a matrix.
fn world(fw: &[Vec<DQuat>], k: usize, f: usize) -> Option<DMat3> {
    let q = fw[k][f];
    q.is_finite().then(|| DMat3::from_quat(q))
}

impl<'a> Resolved<'a> {
    fn new(mech: &'a Mechanics, c: &'a Centres) -> Resolved<'a> {
        let joints: Vec<&JointDef> = mech
            .joints
            .iter()
            .filter(|j| c.index(&j.centre).is_some() && c.index(&j.child).is_some())
            .collect();
        let track = |name: &str| c.trajectory(name).unwrap_or(&[]);
        let parent_of = joints
            .iter()
            .map(|j| {
                if j.parent == "root" {
                    Some(None)
                } else {
                    joints.iter().position(|x| x.name == j.parent).map(Some)
                }
            })
            .collect();
        let next_pin_t = joints
            .iter()
            .map(|j| {
                joints
                    .iter()
                    .find(|x| x.parent == j.name && x.kind == JointKind::Pin)
                    .map(|np| track(&np.child))
            })
            .collect();
        let lengths = joints
            .iter()
            .map(|j| {
                crate::model::body::mean_distance(track(&j.centre), track(&j.child)).unwrap_or(0.0)
            })
            .collect();
        Resolved {
            centre_t: joints.iter().map(|j| track(&j.centre)).collect(),
            child_t: joints.iter().map(|j| track(&j.child)).collect(),
            parent_of,
            next_pin_t,
            lengths,
            roots: (0..c.frames).map(|f| root_frame(c, f)).collect(),
            frames: c.frames,
            joints,
        }
    }

    /// Every segment's orientation, frame by frame, parents first (the file lists parents
    /// first), as quaternions (NaN: unknown) to keep an hour of capture small.
    fn orientations(&self) -> Vec<Vec<DQuat>> {
        let n = self.frames;
        let mut frames_world: Vec<Vec<DQuat>> = vec![vec![DQuat::NAN; n]; self.joints.len()];
        for (k, j) in self.joints.iter().enumerate() {
            let mut previous: Option<DMat3> = None;
            for f in 0..n {
                let parent_rot = match self.parent_of[k] {
                    Some(None) => self.roots[f].map(|r| r.1),
                    Some(Some(p)) => world(&frames_world, p, f),
                    None => None,
                };
                let (Some(rp), Some(a), Some(b)) = (
                    parent_rot,
                    finite(self.centre_t[k], f),
                    finite(self.child_t[k], f),
                ) else {
                    continue;
                };
                let bone = (b - a).normalize_or_zero();
                if !bone.is_finite() || bone == DVec3::ZERO {
                    continue;
                }
                let next = self.next_pin_t[k].and_then(|np| finite(np, f));
                let rot = joint_rotation(j.kind, rp, bone, b, previous, next);
                frames_world[k][f] = DQuat::from_mat3(&rot);
                previous = Some(rot);
            }
        }
        frames_world
    }

    /// The mean offset of each joint centre in the frame of the segment that carries it (hips
    /// on the pelvis, shoulders on the trunk), averaged over the motion.
    fn mean_offsets(&self, frames_world: &[Vec<DQuat>]) -> Vec<DVec3> {
        let carrier = |k: usize, f: usize| -> Option<(DVec3, DMat3)> {
            match self.parent_of[k]? {
                None => self.roots[f],
                Some(p) => {
                    let r = world(frames_world, p, f)?;
                    Some((finite(self.centre_t[p], f)?, r))
                }
            }
        };
        let mut offsets = Vec::with_capacity(self.joints.len());
        for (k, centre) in self.centre_t.iter().enumerate() {
            let (mut s, mut m) = (DVec3::ZERO, 0);
            for f in 0..self.frames {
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
        offsets
    }

    /// Forward kinematics with the mean lengths and mean offsets: each joint's centre and its
    /// child's, per frame.
    fn forward(
        &self,
        frames_world: &[Vec<DQuat>],
        offsets: &[DVec3],
    ) -> (Vec<Vec<DVec3>>, Vec<Vec<DVec3>>) {
        let n = self.frames;
        let mut pos: Vec<Vec<DVec3>> = vec![vec![DVec3::NAN; n]; self.joints.len()];
        let mut child_pos: Vec<Vec<DVec3>> = vec![vec![DVec3::NAN; n]; self.joints.len()];
        for f in 0..n {
            for k in 0..self.joints.len() {
                let base = match self.parent_of[k] {
                    Some(None) => self.roots[f].map(|(o, r)| o + r * offsets[k]),
                    Some(Some(p)) => world(frames_world, p, f).map(|r| pos[p][f] + r * offsets[k]),
                    None => None,
                };
                let (Some(p), Some(r)) = (base, world(frames_world, k, f)) else {
                    continue;
                };
                pos[k][f] = p;
                child_pos[k][f] = p + r.y_axis * self.lengths[k];
            }
        }
        (pos, child_pos)
    }

    /// The Khalil–Kleinfinger table: rows per joint, parents first; a joint's last row is the
    /// frame its children are placed from.
    fn kk_table(&self, offsets: &[DVec3]) -> Vec<KkRow> {
        let mut kk: Vec<KkRow> = Vec::new();
        let mut last_row: Vec<Option<(usize, DMat3)>> = vec![None; self.joints.len()];
        for (k, j) in self.joints.iter().enumerate() {
            let (mut ante, mut ante_frame) = match self.parent_of[k] {
                Some(None) => (None, DMat3::IDENTITY),
                Some(Some(p)) => match last_row[p] {
                    Some((row, frame)) => (Some(row), frame),
                    None => continue,
                },
                None => continue,
            };
            if !offsets[k].is_finite() {
                continue;
            }
            for (i, axis) in joint_axes(j.kind).iter().enumerate() {
                let frame = axis_frame(axis);
                let t = if i == 0 {
                    ante_frame.transpose() * offsets[k]
                } else {
                    DVec3::ZERO
                };
                kk.push(KkRow::new(
                    j,
                    axis,
                    ante,
                    Some((k, i)),
                    kk_parameters(ante_frame.transpose() * frame, t),
                    (i == 0).then(|| j.centre.clone()),
                ));
                ante = Some(kk.len() - 1);
                ante_frame = frame;
            }
            last_row[k] = ante.map(|row| (row, ante_frame));
            // A chain end: the child centre no joint sits on.
            if !self.joints.iter().any(|x| x.centre == j.child) {
                let t = ante_frame.transpose() * DVec3::Y * self.lengths[k];
                kk.push(KkRow::new(
                    j,
                    "end",
                    ante,
                    None,
                    kk_parameters(DMat3::IDENTITY, t),
                    Some(j.child.clone()),
                ));
            }
        }
        kk
    }

    /// Each joint's reconstruction cost: the RMS distance of its rebuilt child from the measured
    /// one. A child that is another joint's centre is where that joint's offset puts it (with a
    /// pin the mean offset keeps the out-of-plane part the bone direction loses).
    fn reports(
        &self,
        pos: &[Vec<DVec3>],
        child_pos: &[Vec<DVec3>],
        child_joint: &[Option<usize>],
    ) -> Vec<JointReport> {
        let mut reports = Vec::with_capacity(self.joints.len());
        for (k, j) in self.joints.iter().enumerate() {
            let measured = self.child_t[k];
            let rebuilt_child = match child_joint[k] {
                Some(m) => &pos[m],
                None => &child_pos[k],
            };
            let (mut s, mut m) = (0.0, 0);
            for f in 0..self.frames {
                let d = (rebuilt_child[f] - measured[f]).length_squared();
                if d.is_finite() {
                    s += d;
                    m += 1;
                }
            }
            reports.push(JointReport {
                name: j.name.clone(),
                dof: j.kind.dof(),
                reconstruction_rms_m: if m > 0 {
                    (s / m as f64).sqrt()
                } else {
                    f64::NAN
                },
                length_m: self.lengths[k],
            });
        }
        reports
    }
}

/// A segment's orientation from its parent's (`rp`) and its bone's direction (`bone`, ending at
/// `child`): a pin turns about the parent's x axis, a universal joint about x then the new z, a
/// spherical joint follows the bone by the shortest arc from its previous orientation and takes
/// its twist from the plane of the bone and the next pin's bone (`next`: that pin's child).
fn joint_rotation(
    kind: JointKind,
    rp: DMat3,
    bone: DVec3,
    child: DVec3,
    previous: Option<DMat3>,
    next: Option<DVec3>,
) -> DMat3 {
    match kind {
        JointKind::Pin => {
            // Turn about the parent's x axis: project the bone on the parent's y–z plane.
            let local = rp.transpose() * bone;
            let theta = (-local.z).atan2(local.y);
            rp * DMat3::from_rotation_x(-theta)
        }
        JointKind::Universal => {
            // A Cardan joint: about the parent's x, then about the new z (the bone's
            // twist follows from the two axes, as in a mechanical universal joint).
            let l = rp.transpose() * bone;
            let c = (-l.x).clamp(-1.0, 1.0).asin();
            let a = l.z.atan2(l.y);
            rp * DMat3::from_rotation_x(a) * DMat3::from_rotation_z(c)
        }
        JointKind::Spherical => {
            let base = match previous {
                Some(prev) => arc(prev.y_axis, bone) * prev,
                None => arc(rp.y_axis, bone) * rp,
            };
            let normal = next.and_then(|g| {
                let next = (g - child).normalize_or_zero();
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
    }
}

fn reconstruct_with(mech: &Mechanics, c: &Centres, keep_orientations: bool) -> Posture {
    let r = Resolved::new(mech, c);
    let frames_world = r.orientations();
    let offsets = r.mean_offsets(&frames_world);
    let (mut pos, mut child_pos) = r.forward(&frames_world, &offsets);
    let child_joint: Vec<Option<usize>> = r
        .joints
        .iter()
        .map(|j| r.joints.iter().position(|x| x.centre == j.child))
        .collect();
    let mut posture = Posture {
        dof: 6 + r.joints.iter().map(|j| j.kind.dof()).sum::<usize>(),
        joint_tree: r
            .joints
            .iter()
            .zip(&r.parent_of)
            .map(|(j, p)| (p.flatten(), j.kind))
            .collect(),
        kk: r.kk_table(&offsets),
        reports: r.reports(&pos, &child_pos, &child_joint),
        ..Default::default()
    };
    // Moved, not copied: an hour of capture carries 20 of these. Joint centres first, then the
    // chain ends.
    for (k, j) in r.joints.iter().enumerate() {
        if !posture.names.contains(&j.centre) {
            posture.names.push(j.centre.clone());
            posture.rebuilt.push(std::mem::take(&mut pos[k]));
        }
    }
    for (k, j) in r.joints.iter().enumerate() {
        if child_joint[k].is_none() && !posture.names.contains(&j.child) {
            posture.names.push(j.child.clone());
            posture.rebuilt.push(std::mem::take(&mut child_pos[k]));
        }
    }
    if keep_orientations {
        posture.orientations = frames_world;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Any frame change decomposes into (γ, b, α, d, θ, r) and recomposes to itself, including
    /// parallel and opposite z axes.
    #[test]
    fn kk_parameters_recompose() {
        let cases = [
            (
                DMat3::from_euler(glam::EulerRot::XYZ, 0.3, -0.7, 1.1),
                DVec3::new(0.1, -0.2, 0.3),
            ),
            (DMat3::from_rotation_z(0.4), DVec3::new(0.0, 0.35, 0.02)),
            (DMat3::IDENTITY, DVec3::ZERO),
            (
                DMat3::from_rotation_x(std::f64::consts::PI),
                DVec3::new(0.2, 0.0, -0.1),
            ),
            (axis_frame("x").transpose() * axis_frame("y"), DVec3::ZERO),
        ];
        let joint = JointDef {
            name: "j".into(),
            centre: "a".into(),
            child: "b".into(),
            parent: "root".into(),
            kind: JointKind::Pin,
        };
        for (c, t) in cases {
            let row = KkRow::new(&joint, "x", None, Some((0, 0)), kk_parameters(c, t), None);
            let (c2, t2) = row.transform(0.0);
            assert!(
                (c2 - c).abs().to_cols_array().iter().all(|e| *e < 1e-12),
                "{c} vs {c2}"
            );
            assert!((t2 - t).length() < 1e-12, "{t} vs {t2}");
        }
    }

    /// The joint variables of a joint rebuild its relative rotation.
    #[test]
    fn joint_variables_rebuild_the_rotation() {
        let rel = DMat3::from_rotation_x(0.5)
            * DMat3::from_rotation_z(-0.3)
            * DMat3::from_rotation_y(0.8);
        let q = joint_variables(JointKind::Spherical, rel);
        assert!((q[0] - 0.5).abs() < 1e-12 && (q[1] + 0.3).abs() < 1e-12);
        assert!((q[2] - 0.8).abs() < 1e-12);
        let q = joint_variables(JointKind::Pin, DMat3::from_rotation_x(-1.2));
        assert!((q[0] + 1.2).abs() < 1e-12);
        let rel = DMat3::from_rotation_x(0.2) * DMat3::from_rotation_z(0.1);
        let q = joint_variables(JointKind::Universal, rel);
        assert!((q[0] - 0.2).abs() < 1e-12 && (q[1] - 0.1).abs() < 1e-12);
    }
}
