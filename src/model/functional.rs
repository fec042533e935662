//! Functional joint centres: for a trial with clusters on the pelvis, thighs, shanks and feet
//! but no epicondyles, no malleoli and no static trial, the hip, knee and ankle centres from the
//! motion itself: the knees and ankles as virtual markers (`RKJC`, `RAJC` and the left ones)
//! that the anatomy then reads as the file's joint centres ([`crate::model::landmarks`]).
//!
//! Each segment's pose in every frame is the least-squares rigid fit of its cluster
//! ([`crate::model::cast`]: the reference shape from the trial's own frames, Horn's quaternion).
//! With `R₁, t₁` the proximal segment's pose and `R₂, t₂` the distal one's, a joint centre is the
//! point fixed in both: `c₁, c₂` minimising `Σ |R₁c₁ + t₁ − R₂c₂ − t₂|²` over the frames, a
//! linear least squares in six unknowns (SCoRE, Ehrig et al. 2006, J Biomech 39:2798), solved
//! here through the eigen-decomposition of its 6×6 normal matrix.
//!
//! - The hip (pelvis–thigh) is a ball joint: SCoRE's point, reported in the notes, not made a
//!   marker: a walk turns the hip mostly about one axis, and on walking2 (`tests/functional_centres.rs`)
//!   SCoRE's hip was 81–93 mm from Harrington's regression (15–26 mm on Hamner's run), so the
//!   pelvis's regression (Harrington, else Bell) stays the hip.
//! - The knee is a hinge: SCoRE's system is singular along the flexion axis (every point of
//!   the axis is fixed in both segments). SARA (Ehrig et al. 2007, J Biomech 40:2150) takes that
//!   axis as the eigenvector of the smallest eigenvalue; the point along it is the one nearest
//!   the ankle centre, i.e. on the tibia's mechanical axis (the line from the knee's centre to
//!   the ankle's, nearly perpendicular to the flexion axis), not the midpoint of the two
//!   clusters: thigh and shank clusters are both strapped on the lateral side, and a point at
//!   their medio-lateral place would sit a cluster's offset (5–8 cm) lateral of the knee. (A
//!   first rule, the point nearest the hip–ankle line, was 19–25 mm from the anatomical knees on
//!   Hamner's run but 32–51 mm on walking2, through SCoRE's poor hip on a walk: replaced after
//!   that measurement, so walking2 is in sample for this choice.)
//! - The ankle (shank–foot) is taken as a hinge too (the talocrural joint's flexion dominates a
//!   gait cycle, the subtalar's inversion is a few degrees): SARA's axis, the point nearest the
//!   foot cluster's centroid (heel, midfoot, metatarsal and toe markers spread across the foot,
//!   whose middle lies under the ankle medio-laterally).
//!
//! A joint needs [`MIN_RANGE_DEG`] of relative rotation over [`MIN_FRAMES`] frames or more: with
//! less the least squares are ill-posed in every direction, not only along an axis.

use glam::{DMat3, DVec3};
use thiserror::Error;

use crate::model::cast::{self, CastTrial, Cluster};
use crate::model::landmarks::Found;
use crate::trial::{Markers, Side, Trial};

/// The least relative rotation between two segments over the trial for their functional joint
/// centre, degrees. Set a priori: a third of a walk's knee flexion range and half its hip
/// flexion range, far above the rotation the markers' noise fakes (a millimetre over a
/// cluster's ten centimetres: under a degree).
pub const MIN_RANGE_DEG: f64 = 20.0;

/// The fewest frames where both segments' clusters are seen.
pub const MIN_FRAMES: usize = 20;

#[derive(Debug, Error)]
pub enum FunctionalError {
    #[error("{side} {segment}: no cluster ({why})")]
    NoCluster {
        side: String,
        segment: String,
        why: String,
    },
    #[error("{side} {joint}: {frames} frames see both clusters, {MIN_FRAMES} needed")]
    FewFrames {
        side: String,
        joint: String,
        frames: usize,
    },
    #[error("{side} {joint}: the segments turn {range_deg:.1}° about each other, {MIN_RANGE_DEG}° needed for a functional centre")]
    LittleMotion {
        side: String,
        joint: String,
        range_deg: f64,
    },
    #[error("the trial already has a marker labelled {0}")]
    Taken(String),
}

/// A segment's pose in every frame: rotation and translation of its cluster's rigid fit.
struct Poses {
    labels: Vec<String>,
    residual_m: f64,
    pose: Vec<Option<(DMat3, DVec3)>>,
}

impl Poses {
    fn of(c: &Cluster, m: &Markers) -> Poses {
        Poses {
            labels: c.labels.clone(),
            residual_m: c.residual_m,
            pose: (0..m.frames)
                .map(|f| cast::fit_frame(c, m, f).map(|(r, t, _)| (r, t)))
                .collect(),
        }
    }
    fn text(&self) -> String {
        self.labels.join(" ")
    }
}

/// The solution of one joint: the point in each segment's frame, per frame its place in the lab.
#[derive(Clone, Debug)]
pub struct JointFit {
    /// The centre in the proximal and the distal segment's frames.
    pub local_m: [DVec3; 2],
    /// The eigenvalues of the normal matrix, smallest first (the conditioning: a hinge has
    /// one near zero).
    pub eigenvalues: [f64; 6],
    /// Root-mean-square distance between the point carried by either segment, m.
    pub residual_m: f64,
    pub frames: usize,
    pub range_deg: f64,
}

/// The normal equations of SCoRE over the frames both poses are known: (N, g, frames, range).
fn normal(a: &Poses, b: &Poses) -> ([[f64; 6]; 6], [f64; 6], usize, f64) {
    let mut n = [[0.0f64; 6]; 6];
    let mut g = [0.0f64; 6];
    let mut frames = 0;
    let mut first: Option<DMat3> = None;
    let mut range = 0.0f64;
    for ((r1, t1), (r2, t2)) in a
        .pose
        .iter()
        .zip(&b.pose)
        .filter_map(|(p, q)| Some(((*p)?, (*q)?)))
    {
        let rel = r1.transpose() * r2;
        let q0 = *first.get_or_insert(rel);
        let c = ((q0.transpose() * rel)
            .to_cols_array()
            .iter()
            .step_by(4)
            .sum::<f64>()
            - 1.0)
            / 2.0;
        range = range.max(c.clamp(-1.0, 1.0).acos());
        // A = [R1 | −R2], b = t2 − t1: AᵀA = [[I, −R1ᵀR2], [−R2ᵀR1, I]], Aᵀb = [R1ᵀb; −R2ᵀb].
        let cross = -(r1.transpose() * r2);
        for i in 0..3 {
            n[i][i] += 1.0;
            n[i + 3][i + 3] += 1.0;
            for j in 0..3 {
                n[i][j + 3] += cross.col(j)[i];
                n[j + 3][i] += cross.col(j)[i];
            }
        }
        let d = t2 - t1;
        let (u, v) = (r1.transpose() * d, -(r2.transpose() * d));
        for i in 0..3 {
            g[i] += u[i];
            g[i + 3] += v[i];
        }
        frames += 1;
    }
    (n, g, frames, range.to_degrees())
}

fn split(x: &[f64; 6]) -> [DVec3; 2] {
    [DVec3::new(x[0], x[1], x[2]), DVec3::new(x[3], x[4], x[5])]
}

/// The least-squares solution restricted to the eigenvectors `from..6` (0: SCoRE's full
/// solution; 1: SARA's, the axis direction left out), with the axis (the smallest eigenvalue's
/// eigenvector).
fn solve(values: &[f64; 6], vectors: &[[f64; 6]; 6], g: &[f64; 6], from: usize) -> [f64; 6] {
    let mut x = [0.0; 6];
    for k in from..6 {
        let w = vectors[k].iter().zip(g).map(|(a, b)| a * b).sum::<f64>() / values[k];
        for (xi, vi) in x.iter_mut().zip(&vectors[k]) {
            *xi += w * vi;
        }
    }
    x
}

/// The centre's place in the lab in every frame: the mean of its places carried by either
/// segment where both are seen, else the one seen.
fn track(a: &Poses, b: &Poses, local: [DVec3; 2]) -> Vec<DVec3> {
    a.pose
        .iter()
        .zip(&b.pose)
        .map(|(p, q)| match (p, q) {
            (Some((r1, t1)), Some((r2, t2))) => (*r1 * local[0] + *t1 + *r2 * local[1] + *t2) / 2.0,
            (Some((r, t)), None) => *r * local[0] + *t,
            (None, Some((r, t))) => *r * local[1] + *t,
            (None, None) => DVec3::NAN,
        })
        .collect()
}

/// Root-mean-square distance between the centre carried by either segment.
fn residual(a: &Poses, b: &Poses, local: [DVec3; 2]) -> f64 {
    let d: Vec<f64> = a
        .pose
        .iter()
        .zip(&b.pose)
        .filter_map(|(p, q)| {
            let ((r1, t1), (r2, t2)) = ((*p)?, (*q)?);
            Some((r1 * local[0] + t1 - r2 * local[1] - t2).length_squared())
        })
        .collect();
    (d.iter().sum::<f64>() / d.len().max(1) as f64).sqrt()
}

/// SCoRE (`nearest` None), or SARA with the point of the axis nearest, over the frames, the
/// track `nearest` (the ankle centre for the knee, the foot cluster's centroid for the ankle).
fn joint(
    a: &Poses,
    b: &Poses,
    (side, name): (Side, &str),
    nearest: Option<&[DVec3]>,
) -> Result<JointFit, FunctionalError> {
    let side_text = format!("{side:?}").to_lowercase();
    let (n, g, frames, range_deg) = normal(a, b);
    if frames < MIN_FRAMES {
        return Err(FunctionalError::FewFrames {
            side: side_text,
            joint: name.into(),
            frames,
        });
    }
    if range_deg < MIN_RANGE_DEG {
        return Err(FunctionalError::LittleMotion {
            side: side_text,
            joint: name.into(),
            range_deg,
        });
    }
    let (values, vectors) = crate::kinematics::eigen::symmetric(n);
    let x = match nearest {
        None => solve(&values, &vectors, &g, 0),
        Some(q) => {
            let x0 = solve(&values, &vectors, &g, 1);
            let base = track(a, b, split(&x0));
            let axis = split(&vectors[0]);
            let dir: Vec<DVec3> = track(a, b, axis)
                .iter()
                .zip(track(a, b, [DVec3::ZERO; 2]))
                .map(|(p, o)| *p - o)
                .collect();
            let (mut num, mut den) = (0.0, 0.0);
            for ((p0, d), q) in base.iter().zip(&dir).zip(q) {
                let w0 = *p0 - *q;
                if w0.is_finite() && d.is_finite() {
                    num += d.dot(w0);
                    den += d.length_squared();
                }
            }
            let lambda = if den > 0.0 { -num / den } else { 0.0 };
            let mut x = x0;
            for (xi, vi) in x.iter_mut().zip(&vectors[0]) {
                *xi += lambda * vi;
            }
            x
        }
    };
    let local_m = split(&x);
    Ok(JointFit {
        local_m,
        eigenvalues: values,
        residual_m: residual(a, b, local_m),
        frames,
        range_deg,
    })
}

/// A segment's cluster on a side (the pelvis: both sides and the mid-line), from the trial's own
/// frames.
fn poses(
    found: &Found,
    m: &Markers,
    side: Side,
    roles: &[&str],
    what: &str,
    notes: &mut Vec<String>,
) -> Result<Poses, FunctionalError> {
    let mut labels: Vec<String> = Vec::new();
    for role in roles {
        let sides: &[Side] = if what == "pelvis" {
            &[Side::Right, Side::Left, Side::General]
        } else {
            std::slice::from_ref(&side)
        };
        for s in sides {
            for f in found.get(role, *s) {
                if !labels.contains(&f.label) {
                    labels.push(f.label.clone());
                }
            }
        }
    }
    let side_text = format!("{side:?}").to_lowercase();
    let name = if what == "pelvis" {
        what.to_string()
    } else {
        format!("{side_text} {what}")
    };
    let c = cast::rigid(labels, m, m, &name, notes).map_err(|why| FunctionalError::NoCluster {
        side: side_text,
        segment: what.into(),
        why,
    })?;
    Ok(Poses::of(&c, m))
}

/// A leg segment's cluster on a side ([`poses`] with the segment's roles and name).
fn limb(
    found: &Found,
    m: &Markers,
    side: Side,
    seg: cast::Segment,
    notes: &mut Vec<String>,
) -> Result<Poses, FunctionalError> {
    poses(found, m, side, seg.roles(), seg.word(), notes)
}

/// The trial's markers with the functional hip, knee and ankle centres of each leg added as
/// virtual markers, and how each was made (see the module documentation).
pub fn centres(trial: &Trial) -> Result<CastTrial, FunctionalError> {
    let m = &trial.markers;
    let found = Found::of(m);
    let mut notes = vec!["joint centres from the motion (functional: SCoRE and SARA, Ehrig et al. 2006, 2007): no epicondyles, malleoli or static trial".to_string()];
    let pelvis = poses(
        &found,
        m,
        Side::General,
        &["asis", "psis", "sacrum"],
        "pelvis",
        &mut notes,
    )?;
    let mut markers = m.clone();
    let mut virtual_labels = Vec::new();
    for side in [Side::Right, Side::Left] {
        let p = if side == Side::Right { "R" } else { "L" };
        let thigh = limb(&found, m, side, cast::Segment::Thigh, &mut notes)?;
        let shank = limb(&found, m, side, cast::Segment::Shank, &mut notes)?;
        let foot = limb(&found, m, side, cast::Segment::Foot, &mut notes)?;
        // The hip is reported, not used: its failure (too little motion) refuses nothing.
        notes.push(match joint(&pelvis, &thigh, (side, "hip"), None) {
            Ok(hip) => format!(
                "{p}HJC (functional, SCoRE, not used: the pelvis's regression is the hip): between the clusters {} and {}, {} frames, {:.0}° of relative rotation, carried by either segment {:.1} mm apart (RMS), smallest / largest eigenvalue {:.1e}",
                pelvis.text(),
                thigh.text(),
                hip.frames,
                hip.range_deg,
                hip.residual_m * 1000.0,
                hip.eigenvalues[0] / hip.eigenvalues[5].max(1e-300)
            ),
            Err(e) => format!("{p}HJC (functional, SCoRE, not used): {e}"),
        });
        let foot_centre: Vec<DVec3> = foot
            .pose
            .iter()
            .map(|p| p.map_or(DVec3::NAN, |(_, t)| t))
            .collect();
        let ankle = joint(&shank, &foot, (side, "ankle"), Some(&foot_centre))?;
        let ankle_track = track(&shank, &foot, ankle.local_m);
        let knee = joint(&thigh, &shank, (side, "knee"), Some(&ankle_track))?;
        let knee_track = track(&thigh, &shank, knee.local_m);
        for (name, fit, a, b, tr, rule) in [
            (
                "KJC",
                &knee,
                &thigh,
                &shank,
                &knee_track,
                "SARA's axis, the point nearest the ankle centre (the tibia's mechanical axis)",
            ),
            (
                "AJC",
                &ankle,
                &shank,
                &foot,
                &ankle_track,
                "SARA's axis, the point nearest the foot cluster's centroid",
            ),
        ] {
            let label = format!("{p}{name}");
            if m.find(&label).is_some() {
                return Err(FunctionalError::Taken(label));
            }
            cast::add_marker(&mut markers, &label, tr);
            virtual_labels.push((
                label,
                format!(
                    "functional: {rule}, between the clusters {} and {} (rigid fits, residuals {:.1} and {:.1} mm); {} frames, the segments turning {:.0}° about each other; the centre carried by either segment {:.1} mm apart (RMS); conditioning: smallest / largest eigenvalue {:.1e}",
                    a.text(),
                    b.text(),
                    a.residual_m * 1000.0,
                    b.residual_m * 1000.0,
                    fit.frames,
                    fit.range_deg,
                    fit.residual_m * 1000.0,
                    fit.eigenvalues[0] / fit.eigenvalues[5].max(1e-300),
                ),
            ));
        }
    }
    Ok(CastTrial {
        markers,
        virtual_labels,
        notes,
    })
}

/// SCoRE's hip centres (right, left), in the lab in every frame, with their fits: reported,
/// not used by the model (see the module documentation).
pub fn hip_centres(trial: &Trial) -> Result<Vec<(Side, Vec<DVec3>, JointFit)>, FunctionalError> {
    let m = &trial.markers;
    let found = Found::of(m);
    let mut notes = Vec::new();
    let pelvis = poses(
        &found,
        m,
        Side::General,
        &["asis", "psis", "sacrum"],
        "pelvis",
        &mut notes,
    )?;
    [Side::Right, Side::Left]
        .into_iter()
        .map(|side| {
            let thigh = limb(&found, m, side, cast::Segment::Thigh, &mut notes)?;
            let fit = joint(&pelvis, &thigh, (side, "hip"), None)?;
            Ok((side, track(&pelvis, &thigh, fit.local_m), fit))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Jacobi eigen-decomposition of a known symmetric matrix: A v = λ v for each pair,
    /// the values ascending.
    #[test]
    fn eigen_decomposes_a_symmetric_matrix() {
        let a = [
            [4.0, 1.0, 0.5, 0.0, 0.0, 0.2],
            [1.0, 3.0, 0.0, 0.3, 0.0, 0.0],
            [0.5, 0.0, 2.0, 0.0, 0.1, 0.0],
            [0.0, 0.3, 0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 0.1, 0.0, 0.5, 0.0],
            [0.2, 0.0, 0.0, 0.0, 0.0, 6.0],
        ];
        let (values, vectors) = crate::kinematics::eigen::symmetric(a);
        for k in 0..6 {
            for i in 0..6 {
                let av: f64 = (0..6).map(|j| a[i][j] * vectors[k][j]).sum();
                assert!((av - values[k] * vectors[k][i]).abs() < 1e-10);
            }
            if k > 0 {
                assert!(values[k] >= values[k - 1]);
            }
        }
    }

    /// Two synthetic segments turning about a known ball joint (SCoRE) and a known hinge
    /// (SARA, the point along the axis nearest a given point): both found within a micrometre.
    #[test]
    fn score_and_sara_find_known_centres() {
        let centre = DVec3::new(0.1, 0.9, 0.2);
        let (c1, c2) = (DVec3::new(0.05, 0.12, 0.0), DVec3::new(-0.04, -0.2, 0.03));
        let frames = 60;
        let make = |hinge: bool| {
            let mut a = Vec::new();
            let mut b = Vec::new();
            for f in 0..frames {
                let s = f as f64 / frames as f64 * std::f64::consts::TAU;
                let r1 = DMat3::from_rotation_y(0.3 * s.sin()) * DMat3::from_rotation_x(0.1 * s);
                let rel = if hinge {
                    DMat3::from_rotation_z(0.8 * s.sin())
                } else {
                    DMat3::from_rotation_z(0.8 * s.sin())
                        * DMat3::from_rotation_x(0.5 * (2.0 * s).cos())
                };
                let r2 = r1 * rel;
                let p = centre + DVec3::new(0.01 * s, 0.0, 0.0);
                a.push(Some((r1, p - r1 * c1)));
                b.push(Some((r2, p - r2 * c2)));
            }
            let pa = Poses {
                labels: vec![],
                residual_m: 0.0,
                pose: a,
            };
            let pb = Poses {
                labels: vec![],
                residual_m: 0.0,
                pose: b,
            };
            (pa, pb)
        };
        let (a, b) = make(false);
        let fit = joint(&a, &b, (Side::Right, "hip"), None).unwrap();
        assert!((fit.local_m[0] - c1).length() < 1e-6, "{:?}", fit.local_m);
        assert!((fit.local_m[1] - c2).length() < 1e-6, "{:?}", fit.local_m);
        // The hinge's axis is z in the distal frame: of its points, the one nearest the true
        // centre's track is the centre.
        let (a, b) = make(true);
        let target: Vec<DVec3> = track(&a, &b, [c1, c2]);
        let fit = joint(&a, &b, (Side::Right, "knee"), Some(&target)).unwrap();
        assert!((fit.local_m[0] - c1).length() < 1e-6, "{:?}", fit.local_m);
        assert!(fit.eigenvalues[0] < 1e-9 * fit.eigenvalues[5]);
    }
}
