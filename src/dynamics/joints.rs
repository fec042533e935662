//! Forces and moments at every joint of the model (eq. 7), in the lab frame and in the joint
//! frame.
//!
//! Each limb is a chain solved from its free end: the legs from the foot (with its ground
//! reaction, zero in swing), the arms from the hand, the head alone. For each segment of a chain,
//! Newton and Euler about its COM give the load that the proximal segment exerts on it at its
//! proximal centre:
//!
//! F_p = m (a − g) − F_d,   M_p = dH/dt − M_d − (r_d − c) × F_d − (r_p − c) × F_p,
//!
//! where (F_d, M_d) is the load applied at the distal point r_d (the ground reaction at the COP
//! with its free moment for the foot; minus the child's proximal load for the others). What
//! remains on the trunk (the root) is the whole-body residual that `analysis` reports.
//!
//! Joint frames: a load is resolved in the frame of the joint's proximal segment, as gait
//! laboratories and OpenSim's hip/knee/ankle coordinates do: x anterior, y along the segment
//! toward its proximal end (up for the trunk), z to the right. The trunk's z runs from the left
//! hip centre to the right; a limb's z is its parent's z made perpendicular to the limb's axis
//! (two centres fix only the long axis: the spin of a limb about it is not observed).

use std::sync::Arc;

use glam::{DMat3, DVec3};
use serde::Serialize;

use crate::dynamics::{SegmentMotion, GRAVITY_M_S2};
use crate::model::pipeline::Model;

/// A load applied at the free end of a chain: force at a point, plus a free moment about `up`.
#[derive(Clone, Copy)]
pub struct EndLoad<'a> {
    pub force_n: &'a [DVec3],
    pub point_m: &'a [DVec3],
    pub free_nm: &'a [f64],
}

/// The load at one joint: what the proximal segment exerts on the distal one.
#[derive(Clone, Debug, Default, Serialize)]
pub struct JointLoad {
    pub name: String,
    /// The segment whose frame resolves the load.
    pub proximal: String,
    pub distal: String,
    pub force_n: Vec<DVec3>,
    /// About the joint centre.
    pub moment_nm: Vec<DVec3>,
}

impl JointLoad {
    /// Force and moment in the joint frame (the proximal segment's, from `frames`), per frame;
    /// NaN where that frame is unknown.
    pub fn in_joint_frame(&self, frames: &SegmentFrames) -> (Vec<DVec3>, Vec<DVec3>) {
        let frame = frames.get(&self.proximal);
        let tr = |v: &[DVec3]| -> Vec<DVec3> {
            match &frame {
                Some(f) => v
                    .iter()
                    .zip(f.iter())
                    .map(|(v, r)| r.transpose() * *v)
                    .collect(),
                None => vec![DVec3::NAN; v.len()],
            }
        };
        (tr(&self.force_n), tr(&self.moment_nm))
    }
}

/// One link of a chain: a segment and the centre where it hangs from its parent.
struct Link<'a> {
    motion: &'a SegmentMotion<'a>,
    proximal_m: &'a [DVec3],
}

/// Proximal loads of every link of a chain, from its free end.
fn solve_chain(links: &[Link], end: Option<EndLoad>, up: DVec3) -> Vec<(Vec<DVec3>, Vec<DVec3>)> {
    let g = -up * GRAVITY_M_S2;
    let n = links.first().map_or(0, |l| l.motion.frames());
    let mut out: Vec<(Vec<DVec3>, Vec<DVec3>)> = links
        .iter()
        .map(|_| (Vec::with_capacity(n), Vec::with_capacity(n)))
        .collect();
    for i in 0..n {
        // The load applied on the current link at its distal point.
        let (mut fd, mut md, mut rd) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
        if let Some(e) = end {
            if e.force_n[i].length() > 1e-9 && e.point_m[i].is_finite() {
                let tz = if e.free_nm[i].is_finite() {
                    e.free_nm[i]
                } else {
                    0.0
                };
                (fd, md, rd) = (e.force_n[i], up * tz, e.point_m[i]);
            }
        }
        for (k, l) in links.iter().enumerate() {
            let m = l.motion;
            let c = m.com_m(i);
            let rp = l.proximal_m[i];
            let fp = (m.accel_m_s2[i] - g) * m.mass_kg - fd;
            let mp = m.dh_nm[i] - md - (rd - c).cross(fd) - (rp - c).cross(fp);
            out[k].0.push(fp);
            out[k].1.push(mp);
            (fd, md, rd) = (-fp, -mp, rp);
        }
    }
    out
}

/// The frames of the proximal segments, per frame (see the module notes).
fn trunk_frame(model: &Model, n: usize, up: DVec3) -> Vec<DMat3> {
    let c = &model.centres;
    let nan = vec![DVec3::NAN; n];
    let t = |s: &str| c.trajectory(s).unwrap_or(&nan);
    let (r, l, base, neck) = (t("r_hip"), t("l_hip"), t("mid_hip"), t("neck"));
    (0..n)
        .map(|i| {
            let z = (r[i] - l[i]).normalize_or(DVec3::NAN);
            let long = if neck[i].is_finite() && base[i].is_finite() {
                neck[i] - base[i]
            } else {
                up
            };
            frame_from(long, z)
        })
        .collect()
}

/// x = y × z with y along `long` and z the reference made perpendicular to y.
fn frame_from(long: DVec3, z_ref: DVec3) -> DMat3 {
    let y = long.normalize_or(DVec3::NAN);
    let z = (z_ref - y * z_ref.dot(y)).normalize_or(DVec3::NAN);
    DMat3::from_cols(y.cross(z), y, z)
}

fn limb_frames(parent: &[DMat3], proximal: &[DVec3], distal: &[DVec3]) -> Vec<DMat3> {
    parent
        .iter()
        .zip(proximal.iter().zip(distal))
        .map(|(p, (a, b))| frame_from(*a - *b, p.z_axis))
        .collect()
}

/// The frames of the segments that resolve joint loads, per frame: the trunk and the limbs
/// (see the module notes). Made from the model when a joint-frame output is asked for (they
/// are not kept with the loads: an hour of capture would carry a quarter of a gigabyte).
#[derive(Clone, Debug, Default)]
pub struct SegmentFrames {
    pub by_segment: Vec<(String, Arc<Vec<DMat3>>)>,
}

impl SegmentFrames {
    pub fn new(model: &Model, up: DVec3) -> SegmentFrames {
        let n = model.centres.frames;
        let c = &model.centres;
        let trunk = Arc::new(trunk_frame(model, n, up));
        let mut by_segment = vec![("trunk".to_string(), trunk.clone())];
        for side in ["l", "r"] {
            for chain in [
                ["thigh", "hip", "knee", "shank", "ankle"],
                ["upper_arm", "shoulder", "elbow", "forearm", "wrist"],
            ] {
                let [s1, p1, d1, s2, d2] = chain;
                let name = |x: &str| format!("{side}_{x}");
                let (Some(a), Some(b)) = (c.trajectory(&name(p1)), c.trajectory(&name(d1))) else {
                    continue;
                };
                let upper = Arc::new(limb_frames(&trunk, a, b));
                by_segment.push((name(s1), upper.clone()));
                if let Some(e) = c.trajectory(&name(d2)) {
                    by_segment.push((name(s2), Arc::new(limb_frames(&upper, b, e))));
                }
            }
        }
        SegmentFrames { by_segment }
    }
    pub fn get(&self, segment: &str) -> Option<Arc<Vec<DMat3>>> {
        self.by_segment
            .iter()
            .find(|(s, _)| s == segment)
            .map(|(_, f)| f.clone())
    }
}

/// The frames of [`SegmentFrames`], made one frame at a time when asked (a writer that goes
/// through an hour of capture frame by frame needs no table of them).
pub struct LazyFrames<'a> {
    up: DVec3,
    /// The trunk's centres: right hip, left hip, mid-hip, neck.
    trunk: [Option<&'a [DVec3]>; 4],
    /// Each limb segment: its parent and its proximal and distal centres.
    limbs: std::collections::HashMap<String, (String, &'a [DVec3], &'a [DVec3])>,
}

impl<'a> LazyFrames<'a> {
    pub fn new(model: &'a Model, up: DVec3) -> LazyFrames<'a> {
        let c = &model.centres;
        let trunk = ["r_hip", "l_hip", "mid_hip", "neck"].map(|n| c.trajectory(n));
        let mut limbs = std::collections::HashMap::new();
        for side in ["l", "r"] {
            for (seg, parent, a, b) in [
                ("thigh", "trunk".to_string(), "hip", "knee"),
                ("shank", format!("{side}_thigh"), "knee", "ankle"),
                ("upper_arm", "trunk".to_string(), "shoulder", "elbow"),
                ("forearm", format!("{side}_upper_arm"), "elbow", "wrist"),
            ] {
                if let (Some(p), Some(d)) = (
                    c.trajectory(&format!("{side}_{a}")),
                    c.trajectory(&format!("{side}_{b}")),
                ) {
                    limbs.insert(format!("{side}_{seg}"), (parent, p, d));
                }
            }
        }
        LazyFrames { up, trunk, limbs }
    }
    /// The frame of `segment` at frame `i`; `None` for a segment without a frame.
    pub fn frame(&self, segment: &str, i: usize) -> Option<DMat3> {
        self.resolve(segment).map(|r| r.frame(i))
    }
    /// The chain of centres that gives `segment`'s frame, looked up once for a whole series:
    /// the trunk, then each limb segment from the trunk down to `segment`.
    pub fn resolve(&self, segment: &str) -> Option<ResolvedFrame<'_>> {
        let mut limbs = Vec::new();
        let mut at = segment;
        while at != "trunk" {
            let (parent, a, b) = self.limbs.get(at)?;
            limbs.push((*a, *b));
            at = parent;
            if limbs.len() > self.limbs.len() {
                return None;
            }
        }
        limbs.reverse();
        Some(ResolvedFrame {
            up: self.up,
            trunk: self.trunk,
            limbs,
        })
    }
}

/// A segment's frame source, resolved by [`LazyFrames::resolve`].
pub struct ResolvedFrame<'a> {
    up: DVec3,
    trunk: [Option<&'a [DVec3]>; 4],
    /// Proximal and distal centres of each limb segment, from the trunk down.
    limbs: Vec<(&'a [DVec3], &'a [DVec3])>,
}

impl ResolvedFrame<'_> {
    /// The frame at frame `i`.
    pub fn frame(&self, i: usize) -> DMat3 {
        let at = |t: &[DVec3]| t.get(i).copied().unwrap_or(DVec3::NAN);
        let mut f = trunk_frame_at(self.up, &self.trunk, i);
        for (a, b) in &self.limbs {
            f = frame_from(at(a) - at(b), f.z_axis);
        }
        f
    }
}

/// Frames of segments made by [`LazyFrames::series`], by segment, kept by the caller for the
/// segments below them.
pub type MadeFrames = Vec<(String, Arc<Vec<DMat3>>)>;

impl LazyFrames<'_> {
    /// `segment` and the segments above it, from the trunk down (as [`Self::resolve`] walks
    /// them); `None` for a segment without a frame.
    pub fn chain(&self, segment: &str) -> Option<Vec<String>> {
        let mut out = vec![segment.to_string()];
        let mut at = segment;
        while at != "trunk" {
            let (parent, _, _) = self.limbs.get(at)?;
            out.push(parent.clone());
            at = parent;
            if out.len() > self.limbs.len() + 1 {
                return None;
            }
        }
        out.reverse();
        Some(out)
    }

    /// The frames of `segment` at frames 0, `every`, 2·`every`, … (`n` of them), the values
    /// [`ResolvedFrame::frame`] gives, to the bit. A limb's frame is its parent's turned: each
    /// segment of the chain is taken from `made` when there, else made (in parallel over the
    /// frames) and put there, so that the joints below a segment make its frames once, not
    /// once per joint (an hour's ankle, knee and hip made the trunk's three times and the
    /// thigh's twice). `made` must hold only frames made with this `every` and `n`.
    pub fn series(
        &self,
        segment: &str,
        every: usize,
        n: usize,
        made: &mut MadeFrames,
    ) -> Option<Arc<Vec<DMat3>>> {
        use rayon::prelude::*;
        let at = |t: &[DVec3], i: usize| t.get(i).copied().unwrap_or(DVec3::NAN);
        let mut parent: Option<Arc<Vec<DMat3>>> = None;
        for s in self.chain(segment)? {
            if let Some((_, f)) = made.iter().find(|(m, _)| *m == s) {
                parent = Some(f.clone());
                continue;
            }
            let frames: Vec<DMat3> = match (&parent, self.limbs.get(&s)) {
                (Some(p), Some((_, a, b))) => (0..n)
                    .into_par_iter()
                    .map(|j| frame_from(at(a, j * every) - at(b, j * every), p[j].z_axis))
                    .collect(),
                _ => (0..n)
                    .into_par_iter()
                    .map(|j| trunk_frame_at(self.up, &self.trunk, j * every))
                    .collect(),
            };
            let frames = Arc::new(frames);
            made.push((s, frames.clone()));
            parent = Some(frames);
        }
        parent
    }
}

/// The trunk's frame at frame `i` from its centres (right hip, left hip, mid-hip, neck): z
/// from the left hip to the right, y along mid-hip → neck (the lab's `up` without them).
fn trunk_frame_at(up: DVec3, trunk: &[Option<&[DVec3]>; 4], i: usize) -> DMat3 {
    let at = |t: &[DVec3]| t.get(i).copied().unwrap_or(DVec3::NAN);
    let [r, l, base, neck] = trunk.map(|t| t.map_or(DVec3::NAN, at));
    let z = (r - l).normalize_or(DVec3::NAN);
    let long = if neck.is_finite() && base.is_finite() {
        neck - base
    } else {
        up
    };
    frame_from(long, z)
}

/// Every joint of the model: ankles, knees, hips (legs loaded by `left`/`right`), wrists,
/// elbows, shoulders and the neck. Joints whose segments the model lacks are left out.
pub fn all_joints(
    model: &Model,
    motions: &[SegmentMotion],
    left: Option<EndLoad>,
    right: Option<EndLoad>,
    up: DVec3,
) -> Vec<JointLoad> {
    let c = &model.centres;
    let seg = |name: &str| motions.iter().find(|m| m.name == name);
    let mut out = Vec::new();
    // (segment, proximal centre, joint name) from the free end.
    type Chain = [(&'static str, &'static str); 3];
    let leg: Chain = [("foot", "ankle"), ("shank", "knee"), ("thigh", "hip")];
    let arm: Chain = [
        ("hand", "wrist"),
        ("forearm", "elbow"),
        ("upper_arm", "shoulder"),
    ];
    // The four limbs' chains, each solved on its own (in parallel), gathered in this order.
    let mut chains = Vec::new();
    for side in ["l", "r"] {
        let end = if side == "l" { left } else { right };
        for (chain, end) in [(&leg, end), (&arm, None)] {
            let name = |s: &str| format!("{side}_{s}");
            let links: Option<Vec<Link>> = chain
                .iter()
                .map(|(s, p)| {
                    Some(Link {
                        motion: seg(&name(s))?,
                        proximal_m: c.trajectory(&name(p))?,
                    })
                })
                .collect();
            if let Some(links) = links {
                chains.push((side, chain, end, links));
            }
        }
    }
    let solved: Vec<_> = {
        use rayon::prelude::*;
        chains
            .par_iter()
            .map(|(_, _, end, links)| solve_chain(links, *end, up))
            .collect()
    };
    for ((side, chain, _, _), loads) in chains.iter().zip(solved) {
        let name = |s: &str| format!("{side}_{s}");
        for (k, (f, m)) in loads.into_iter().enumerate() {
            // Link k hangs from link k + 1, the last from the trunk.
            let proximal = match chain.get(k + 1) {
                Some((s, _)) => name(s),
                None => "trunk".to_string(),
            };
            out.push(JointLoad {
                name: name(chain[k].1),
                proximal,
                distal: name(chain[k].0),
                force_n: f,
                moment_nm: m,
            });
        }
    }
    if let (Some(head), Some(neck)) = (seg("head"), c.trajectory("neck")) {
        let mut loads = solve_chain(
            &[Link {
                motion: head,
                proximal_m: neck,
            }],
            None,
            up,
        );
        let (f, m) = loads.remove(0);
        out.push(JointLoad {
            name: "neck".into(),
            proximal: "trunk".into(),
            distal: "head".into(),
            force_n: f,
            moment_nm: m,
        });
    }
    out
}
