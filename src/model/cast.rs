//! Clusters with a static trial (CAST, Cappozzo et al. 1995, Clin Biomech 10:171–178): a
//! dynamic trial whose knees or ankles (epicondyles, malleoli, any landmark a centre needs) are
//! not marked, but whose segments carry clusters of three or more markers, gets those landmarks
//! from a static trial of the same subject.
//!
//! 1. The static trial's centres are found by anatomy ([`crate::model::landmarks::resolve`], the
//!    same code as every trial's): the landmarks they read that the dynamic trial lacks are the
//!    ones to carry over.
//! 2. Each such landmark rides on a segment's cluster: a knee landmark on the shank or the thigh,
//!    an ankle landmark on the foot or the shank, a heel or toe on the foot. A cluster is the
//!    markers whose label names the segment (`R.Shank.*`, `RTH1`…, the heel, midfoot, metatarsal
//!    and toe markers of the foot) seen in both trials; a marker that does not move rigidly with
//!    the others in the dynamic trial (residual of the rigid fit over [`RIGID_MAX_M`]) is left
//!    out; the landmark's own bone carries it when its cluster is usable, else the segment
//!    across the joint (on walking2, the epicondyles rebuilt on the shank cluster were 9–20 mm
//!    RMS off the marked ones, on the thigh cluster see `tests/cast.rs`).
//! 3. The landmark is expressed in the cluster's frame: the mean, over the static frames where
//!    the cluster and the landmark are all seen, of its position after the least-squares rigid
//!    fit of the cluster's reference shape onto that frame.
//! 4. In every dynamic frame with three or more of the cluster's markers seen, the same fit
//!    (Horn 1987's quaternion solution: the rotation minimising the squared residuals, the same
//!    minimum as Söderkvist & Wedin 1993's SVD) places the landmark as a virtual marker; a frame
//!    with fewer is a gap. The trial with its virtual markers then goes through the usual pipeline,
//!    and every virtual landmark says how it was made ([`CastTrial::how`]).

use glam::{DMat3, DQuat, DVec3};
use thiserror::Error;

use crate::model::landmarks::{self, Found, Refusal};
use crate::model::markerset::{CentreDef, MarkerSetError};
use crate::trial::{Markers, Side, Trial};

/// The largest root-mean-square residual of a cluster's rigid fit, over the dynamic frames, for
/// its markers to count as one rigid body, m. Set a priori, not on the trials tested: soft-tissue
/// motion of skin markers relative to each other on the shank and thigh is of this order
/// (Cappozzo et al. 1996, Clin Biomech 11:90–100); a larger residual is another body (another
/// subject's static, or markers moved between the trials).
pub const RIGID_MAX_M: f64 = 0.010;

/// Why the clusters cannot stand in for the landmarks.
#[derive(Debug, Error)]
pub enum CastError {
    /// The static trial itself has no anatomy to carry over.
    #[error("the static trial's anatomy is not enough for the landmarks a dynamic trial would take from it: {0}")]
    StaticAnatomy(Refusal),
    /// The trial's own anatomy is refused (a calibration within the trial needs its landmarks).
    #[error("the trial's anatomy: {0}")]
    Anatomy(Refusal),
    #[error("the static trial's centres: {0}")]
    StaticCentres(MarkerSetError),
    /// The static trial gives no landmark the dynamic one lacks.
    #[error("the static trial has no landmark that the trial lacks ({0})")]
    Nothing(String),
    /// A landmark the dynamic trial lacks has no cluster to ride on.
    #[error("{landmark} ({role} {side}): {why}")]
    NoCluster {
        landmark: String,
        role: String,
        side: String,
        why: String,
    },
}

/// A dynamic trial's markers with the static's landmarks added as virtual markers.
#[derive(Clone, Debug)]
pub struct CastTrial {
    /// The dynamic trial's markers followed by the virtual ones.
    pub markers: Markers,
    /// Per virtual marker: its label (the static trial's) and how it was made.
    pub virtual_labels: Vec<(String, String)>,
    /// One line per cluster used or marker left out.
    pub notes: Vec<String>,
}

impl CastTrial {
    /// How a virtual landmark was made, e.g. "static trial, shank cluster R.Shank.Upper
    /// R.Shank.Front R.Shank.Rear (rigid fit, residual 2.1 mm)".
    pub fn how(&self, label: &str) -> Option<&str> {
        self.virtual_labels
            .iter()
            .find(|(l, _)| l == label)
            .map(|(_, h)| h.as_str())
    }

    /// Marks the virtual labels of `found` with how they were made.
    pub fn mark(&self, found: &mut Found) {
        for f in &mut found.labels {
            if let Some(h) = self.how(&f.label) {
                f.how = h.to_string();
            }
        }
    }
}

/// The segments a landmark may ride on, by its role: first the bone it is on (the femoral
/// epicondyles on the thigh, the malleoli on the shank, as CAST calibrates them), then the
/// segment across the joint when that bone has no usable cluster.
pub(crate) fn segments_for(role: &str) -> &'static [Segment] {
    match role {
        "knee_lat" | "knee_med" | "kjc" => &[Segment::Thigh, Segment::Shank],
        "ankle_lat" | "ankle_med" | "ajc" => &[Segment::Shank, Segment::Foot],
        "heel" | "toe" | "mt1" | "mt2" | "mt5" => &[Segment::Foot],
        _ => &[],
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Segment {
    Thigh,
    Shank,
    Foot,
}

impl Segment {
    pub(crate) fn word(self) -> &'static str {
        match self {
            Segment::Thigh => "thigh",
            Segment::Shank => "shank",
            Segment::Foot => "foot",
        }
    }
    /// The roles whose markers make the segment's cluster.
    pub(crate) fn roles(self) -> &'static [&'static str] {
        match self {
            Segment::Thigh => &["thigh"],
            Segment::Shank => &["shank"],
            Segment::Foot => &["heel", "midfoot", "mt1", "mt2", "mt5", "toe"],
        }
    }
}

/// A cluster calibrated on the static trial: its markers' labels, their indices in both trials,
/// their reference shape (centred), and its rigidity in the dynamic trial.
#[derive(Clone, Debug)]
pub(crate) struct Cluster {
    pub(crate) labels: Vec<String>,
    pub(crate) in_dynamic: Vec<usize>,
    pub(crate) in_static: Vec<usize>,
    pub(crate) reference_m: Vec<DVec3>,
    pub(crate) residual_m: f64,
}

/// The static landmarks the dynamic trial lacks: (label, role, side), from the centres the
/// static's anatomy builds.
fn wanted(
    static_found: &Found,
    set: &crate::model::markerset::MarkerSet,
    dynamic: &Markers,
) -> Vec<(String, String, Side)> {
    let mut out: Vec<(String, String, Side)> = Vec::new();
    for def in set.centres.values() {
        let labels: Vec<&String> = match def {
            CentreDef::Mean { mean } => mean.iter().collect(),
            CentreDef::Lateral { lateral, .. } => vec![lateral],
            _ => Vec::new(),
        };
        for l in labels {
            if dynamic.find(l).is_some() || out.iter().any(|(x, _, _)| x == l) {
                continue;
            }
            if let Some(f) = static_found.labels.iter().find(|f| &f.label == l) {
                if !segments_for(&f.role).is_empty() {
                    out.push((l.clone(), f.role.clone(), f.side));
                }
            }
        }
    }
    out
}

/// Adds to `dynamic` the static trial's landmarks it lacks, each rebuilt from a cluster (see the
/// module documentation).
pub fn reconstruct(dynamic: &Trial, static_trial: &Trial) -> Result<CastTrial, CastError> {
    let st = &static_trial.markers;
    let res = landmarks::resolve(st, &static_trial.subject).map_err(CastError::StaticAnatomy)?;
    let want = wanted(&res.found, &res.set, &dynamic.markers);
    if want.is_empty() {
        return Err(CastError::Nothing(format!(
            "the static's centres read {}",
            res.set.landmarks().join(" ")
        )));
    }
    let dyn_found = Found::of(&dynamic.markers);
    let mut markers = dynamic.markers.clone();
    let mut virtual_labels = Vec::new();
    let mut notes = Vec::new();
    let mut clusters: Vec<((Side, Segment), Result<Cluster, String>)> = Vec::new();
    for (label, role, side) in &want {
        let k = st
            .find(label)
            .ok_or_else(|| CastError::Nothing(label.clone()))?;
        let mut tried = Vec::new();
        let mut best: Option<(Segment, Cluster)> = None;
        for &seg in segments_for(role) {
            let c = match clusters.iter().find(|(key, _)| *key == (*side, seg)) {
                Some((_, c)) => c.clone(),
                None => {
                    let c = cluster(
                        &dyn_found,
                        &dynamic.markers,
                        st,
                        (*side, seg),
                        None,
                        &mut notes,
                    );
                    clusters.push(((*side, seg), c.clone()));
                    c
                }
            };
            match c {
                Ok(c) => {
                    best = Some((seg, c));
                    break;
                }
                Err(why) => tried.push(format!("{} cluster: {why}", seg.word())),
            }
        }
        let Some((seg, c)) = best else {
            return Err(CastError::NoCluster {
                landmark: label.clone(),
                role: role.clone(),
                side: format!("{side:?}").to_lowercase(),
                why: if tried.is_empty() {
                    "no segment cluster carries it".into()
                } else {
                    tried.join("; ")
                },
            });
        };
        let (local, frames_used) = calibrate(&c, st, k).ok_or_else(|| CastError::NoCluster {
            landmark: label.clone(),
            role: role.clone(),
            side: format!("{side:?}").to_lowercase(),
            why: format!(
                "no static frame sees it with the {} cluster {}",
                seg.word(),
                c.labels.join(" ")
            ),
        })?;
        let track = place(&c, &dynamic.markers, local);
        add_marker(&mut markers, label, &track);
        virtual_labels.push((
            label.clone(),
            format!(
                "static trial, {} cluster {} (rigid fit of {} markers, residual {:.1} mm; {frames_used} static frames)",
                seg.word(),
                c.labels.join(" "),
                c.labels.len(),
                c.residual_m * 1000.0
            ),
        ));
    }
    Ok(CastTrial {
        markers,
        virtual_labels,
        notes,
    })
}

/// The fewest frames of the trial that must see a landmark together with its whole cluster for
/// the trial itself to calibrate it ([`in_trial`]). One: a static trial is in effect one posture,
/// and the mean over its frames lowers only the markers' noise (a fraction of a millimetre for
/// optical systems), not the soft tissue's error at that posture, which one frame and a hundred
/// share; what one frame cannot show, a landmark mislabelled in that frame, the cluster's rigid
/// fit over the whole trial ([`RIGID_MAX_M`]) does not check either, so more frames would add
/// no safety for the price of refusing the files that have one (OpenSim's walking5 with blanks).
/// Measured on walking2 (`tests/functional_centres.rs`, out of sample): calibrated on its middle
/// frame alone, the knees and ankles are 1.9, 2.0, 1.6 and 0.4 mm RMS from the marked ones, as
/// close as with its first half as a static (2.0, 1.5, 1.9, 0.3 mm, `tests/cast.rs`).
pub const IN_TRIAL_MIN_FRAMES: usize = 1;

/// The trial as its own static (CAST within the trial): every landmark the trial's anatomy
/// reads ([`landmarks::resolve`]) that is missing in frames where its segment's cluster is seen,
/// calibrated in the cluster's frame over the trial's frames that see it with the whole cluster
/// (at least [`IN_TRIAL_MIN_FRAMES`]), and rebuilt by the cluster's rigid fit in the frames it is
/// missing (its own samples stay where it is seen). Each rebuilt landmark says how
/// ([`CastTrial::how`]: "in-trial calibration, …").
pub fn in_trial(trial: &Trial) -> Result<CastTrial, CastError> {
    let m = &trial.markers;
    let res = landmarks::resolve(m, &trial.subject).map_err(CastError::Anatomy)?;
    let mut markers = m.clone();
    let (mut virtual_labels, mut notes, mut tried) = (Vec::new(), Vec::new(), Vec::new());
    for label in res.set.landmarks() {
        let Some(f) = res.found.labels.iter().find(|f| f.label == label) else {
            continue;
        };
        let (Some(k), false) = (
            m.find(&label),
            virtual_labels.iter().any(|(l, _)| *l == label),
        ) else {
            continue;
        };
        let seen = (0..m.frames).filter(|&i| m.at(i, k).is_finite()).count();
        if seen == m.frames {
            continue;
        }
        for &seg in segments_for(&f.role) {
            let c = match cluster(&res.found, m, m, (f.side, seg), Some(&label), &mut notes) {
                Ok(c) => c,
                Err(why) => {
                    tried.push(format!("{label}: {} cluster: {why}", seg.word()));
                    continue;
                }
            };
            let Some((local, n)) = calibrate(&c, m, k).filter(|(_, n)| *n >= IN_TRIAL_MIN_FRAMES)
            else {
                tried.push(format!(
                    "{label}: no frame sees it with the whole {} cluster {}",
                    seg.word(),
                    c.labels.join(" ")
                ));
                continue;
            };
            let track = place(&c, m, local);
            let mut rebuilt = 0usize;
            for (i, p) in track.iter().enumerate() {
                if !m.at(i, k).is_finite() && p.is_finite() {
                    markers.set(i, k, *p);
                    rebuilt += 1;
                }
            }
            if rebuilt == 0 {
                continue;
            }
            virtual_labels.push((
                label.clone(),
                format!(
                    "in-trial calibration: seen in {seen} of {} frames, rebuilt in {rebuilt} more from the {} cluster {} (rigid fit of {} markers, residual {:.1} mm), calibrated on the {n} frame{} of the trial that see{} it with the whole cluster",
                    m.frames,
                    seg.word(),
                    c.labels.join(" "),
                    c.labels.len(),
                    c.residual_m * 1000.0,
                    if n == 1 { "" } else { "s" },
                    if n == 1 { "s" } else { "" },
                ),
            ));
            break;
        }
    }
    if virtual_labels.is_empty() {
        return Err(CastError::Nothing(if tried.is_empty() {
            "no landmark the trial misses in some frames rides on a cluster seen there".into()
        } else {
            tried.join("; ")
        }));
    }
    notes.insert(
        0,
        "landmarks seen in few frames calibrated on their clusters within the trial (the trial as its own static)".into(),
    );
    Ok(CastTrial {
        markers,
        virtual_labels,
        notes,
    })
}

/// Appends a marker's trajectory to a frame-major set of markers (NaN past the track's end).
pub(crate) fn add_marker(markers: &mut Markers, label: &str, track: &[DVec3]) {
    let old = markers.labels.len();
    let mut out = Markers::new(
        markers
            .labels
            .iter()
            .cloned()
            .chain([label.to_string()])
            .collect(),
        markers.frames,
    );
    for f in 0..markers.frames {
        for k in 0..old {
            out.set(f, k, markers.at(f, k));
        }
        out.set(f, old, track.get(f).copied().unwrap_or(DVec3::NAN));
    }
    *markers = out;
}

/// The cluster of a segment on a side: its labelled markers seen in both trials (`exclude` left
/// out: a landmark never rides on itself), reference shape from the static, markers that do not
/// move rigidly in the dynamic trial left out.
fn cluster(
    found: &Found,
    dynamic: &Markers,
    st: &Markers,
    (side, seg): (Side, Segment),
    exclude: Option<&str>,
    notes: &mut Vec<String>,
) -> Result<Cluster, String> {
    let mut labels: Vec<String> = Vec::new();
    for role in seg.roles() {
        for f in found.get(role, side) {
            if st.find(&f.label).is_some()
                && !labels.contains(&f.label)
                && exclude != Some(f.label.as_str())
            {
                labels.push(f.label.clone());
            }
        }
    }
    let what = format!("{} {}", format!("{side:?}").to_lowercase(), seg.word());
    rigid(labels, dynamic, st, &what, notes)
}

/// A cluster of `labels` (three or more): reference shape from `st`, markers that do not move
/// rigidly in `dynamic` left out (noted under `what`, e.g. "right thigh").
pub(crate) fn rigid(
    mut labels: Vec<String>,
    dynamic: &Markers,
    st: &Markers,
    what: &str,
    notes: &mut Vec<String>,
) -> Result<Cluster, String> {
    if labels.len() < 3 {
        return Err(format!(
            "{} marker{} seen in both trials, 3 needed",
            labels.len(),
            if labels.len() == 1 { "" } else { "s" }
        ));
    }
    loop {
        let in_dynamic: Vec<usize> = labels.iter().filter_map(|l| dynamic.find(l)).collect();
        let in_static: Vec<usize> = labels.iter().filter_map(|l| st.find(l)).collect();
        let reference_m =
            reference(st, &in_static).ok_or("no static frame sees all its markers, spread out")?;
        let mut c = Cluster {
            labels: labels.clone(),
            in_dynamic,
            in_static,
            reference_m,
            residual_m: f64::NAN,
        };
        let per_marker = residuals(&c, dynamic);
        let total =
            (per_marker.iter().map(|r| r * r).sum::<f64>() / per_marker.len() as f64).sqrt();
        let (worst, worst_m) = per_marker
            .iter()
            .copied()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, f64::NAN));
        if !total.is_finite() {
            return Err(format!(
                "{}: no dynamic frame sees three of them",
                labels.join(" ")
            ));
        }
        if worst_m > RIGID_MAX_M && labels.len() > 3 {
            notes.push(format!(
                "{what} cluster: {} left out (it moves {:.1} mm off the others' rigid fit, more than {:.0} mm)",
                labels[worst],
                worst_m * 1000.0,
                RIGID_MAX_M * 1000.0
            ));
            labels.remove(worst);
            continue;
        }
        if total > RIGID_MAX_M {
            return Err(format!(
                "{} is not the static's rigid body in the trial (fit residual {:.1} mm, more than {:.0} mm: another subject's static, or markers moved)",
                labels.join(" "),
                total * 1000.0,
                RIGID_MAX_M * 1000.0
            ));
        }
        c.residual_m = total;
        return Ok(c);
    }
}

/// The cluster's shape, centred: its markers in the first static frame that sees them all,
/// refined as the mean over every such frame after the rigid fit onto the first.
fn reference(st: &Markers, idx: &[usize]) -> Option<Vec<DVec3>> {
    let seen = |f: usize| idx.iter().all(|&i| st.at(f, i).is_finite());
    let f0 = (0..st.frames).find(|&f| seen(f))?;
    let first: Vec<DVec3> = idx.iter().map(|&i| st.at(f0, i)).collect();
    let centre = first.iter().sum::<DVec3>() / first.len() as f64;
    let first: Vec<DVec3> = first.iter().map(|p| *p - centre).collect();
    let mut sum = vec![DVec3::ZERO; idx.len()];
    let mut n = 0usize;
    for f in (f0..st.frames).filter(|&f| seen(f)) {
        let obs: Vec<DVec3> = idx.iter().map(|&i| st.at(f, i)).collect();
        let Some((r, t)) = fit(&first, &obs) else {
            continue;
        };
        for (s, p) in sum.iter_mut().zip(&obs) {
            *s += r.transpose() * (*p - t);
        }
        n += 1;
    }
    (n > 0).then(|| sum.iter().map(|s| *s / n as f64).collect())
}

/// Per marker, the root-mean-square distance to its place in the cluster's rigid fit over the
/// dynamic frames that see three or more of them.
fn residuals(c: &Cluster, dynamic: &Markers) -> Vec<f64> {
    let k = c.labels.len();
    let (mut sum, mut n) = (vec![0.0; k], vec![0usize; k]);
    for f in 0..dynamic.frames {
        let Some((r, t, seen)) = fit_frame(c, dynamic, f) else {
            continue;
        };
        for j in seen {
            let d = dynamic.at(f, c.in_dynamic[j]) - (r * c.reference_m[j] + t);
            sum[j] += d.length_squared();
            n[j] += 1;
        }
    }
    sum.iter()
        .zip(&n)
        .map(|(s, &n)| {
            if n > 0 {
                (s / n as f64).sqrt()
            } else {
                f64::NAN
            }
        })
        .collect()
}

/// The rigid fit of the cluster's reference onto a dynamic frame's seen markers (three or more,
/// not in a line), with the indices of the markers seen.
pub(crate) fn fit_frame(c: &Cluster, m: &Markers, f: usize) -> Option<(DMat3, DVec3, Vec<usize>)> {
    let seen: Vec<usize> = (0..c.labels.len())
        .filter(|&j| m.at(f, c.in_dynamic[j]).is_finite())
        .collect();
    if seen.len() < 3 {
        return None;
    }
    let a: Vec<DVec3> = seen.iter().map(|&j| c.reference_m[j]).collect();
    let b: Vec<DVec3> = seen.iter().map(|&j| m.at(f, c.in_dynamic[j])).collect();
    let (r, t) = fit(&a, &b)?;
    Some((r, t, seen))
}

/// The landmark `k` of the static trial in the cluster's reference frame: the mean over the
/// static frames where the cluster and the landmark are seen; with the number of frames.
fn calibrate(c: &Cluster, st: &Markers, k: usize) -> Option<(DVec3, usize)> {
    let (mut sum, mut n) = (DVec3::ZERO, 0usize);
    for f in 0..st.frames {
        let p = st.at(f, k);
        if !p.is_finite() || !c.in_static.iter().all(|&i| st.at(f, i).is_finite()) {
            continue;
        }
        let b: Vec<DVec3> = c.in_static.iter().map(|&i| st.at(f, i)).collect();
        let Some((r, t)) = fit(&c.reference_m, &b) else {
            continue;
        };
        sum += r.transpose() * (p - t);
        n += 1;
    }
    (n > 0).then(|| (sum / n as f64, n))
}

/// The landmark at `local` in the cluster's frame, in every dynamic frame (NaN where fewer than
/// three of its markers are seen).
pub(crate) fn place(c: &Cluster, m: &Markers, local: DVec3) -> Vec<DVec3> {
    (0..m.frames)
        .map(|f| match fit_frame(c, m, f) {
            Some((r, t, _)) => r * local + t,
            None => DVec3::NAN,
        })
        .collect()
}

/// The least-squares rigid transform (rotation, translation) taking the points `a` onto `b`
/// (Horn 1987, J Opt Soc Am A 4:629: the unit quaternion of the largest eigenvalue of the 4×4
/// matrix of the cross-covariance; no reflection). `None` for fewer than three points, points
/// in a line, or a non-finite input.
pub fn fit(a: &[DVec3], b: &[DVec3]) -> Option<(DMat3, DVec3)> {
    if a.len() < 3 || a.len() != b.len() {
        return None;
    }
    let n = a.len() as f64;
    let (ca, cb) = (a.iter().sum::<DVec3>() / n, b.iter().sum::<DVec3>() / n);
    if !ca.is_finite() || !cb.is_finite() {
        return None;
    }
    // Not in a line: some pair of centred points spans an area.
    let spread = a
        .iter()
        .flat_map(|p| a.iter().map(move |q| (*p - ca).cross(*q - ca).length()))
        .fold(0.0f64, f64::max);
    if spread < 1e-8 {
        return None;
    }
    let mut s = [[0.0f64; 3]; 3];
    for (p, q) in a.iter().zip(b) {
        let (p, q) = ((*p - ca).to_array(), (*q - cb).to_array());
        for (i, row) in s.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x += p[i] * q[j];
            }
        }
    }
    let [[sxx, sxy, sxz], [syx, syy, syz], [szx, szy, szz]] = s;
    let nm = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let q = largest_eigenvector(nm)?;
    let rot = DMat3::from_quat(DQuat::from_xyzw(q[1], q[2], q[3], q[0]).normalize());
    Some((rot, cb - rot * ca))
}

/// The unit eigenvector of the largest eigenvalue of a symmetric 4×4 matrix.
fn largest_eigenvector(a: [[f64; 4]; 4]) -> Option<[f64; 4]> {
    let (_, vectors) = crate::kinematics::eigen::symmetric(a);
    let e = vectors[3];
    e.iter().all(|x| x.is_finite()).then_some(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fit recovers a known rotation and translation from four points, and with noise-free
    /// points the residual is nil; three points in a line give none.
    #[test]
    fn the_rigid_fit_recovers_a_known_motion() {
        let a = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.1, 0.0, 0.0),
            DVec3::new(0.0, 0.08, 0.01),
            DVec3::new(0.03, 0.02, 0.09),
        ];
        let rot = DMat3::from_quat(DQuat::from_axis_angle(
            DVec3::new(0.3, -0.5, 0.8).normalize(),
            2.1,
        ));
        let t = DVec3::new(0.4, 1.2, -0.3);
        let b: Vec<DVec3> = a.iter().map(|p| rot * *p + t).collect();
        let (r, tt) = fit(&a, &b).unwrap();
        assert!((r - rot).abs_diff_eq(DMat3::ZERO, 1e-9), "{r:?} vs {rot:?}");
        assert!((tt - t).length() < 1e-9);
        let line = [DVec3::ZERO, DVec3::X, DVec3::X * 2.0];
        assert!(fit(&line, &line).is_none());
    }
}
