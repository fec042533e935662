//! Trial → model: choose (or take) the marker set, build the articular centres, low-pass them,
//! measure the segments and attach masses and inertias, then the joint angles.

use serde::Serialize;
use thiserror::Error;

use crate::kinematics::signal::{filter_trajectory, LowPass, SignalError};
use crate::model::angles::{self, Angles, PelvisTrack};
use crate::model::body::{self, Body, SubjectInput};
use crate::model::markerset::{self, Centres, MarkerSet, MarkerSetError};
use crate::trial::Trial;

#[derive(Debug, Error)]
pub enum ModelError {
    #[error(transparent)]
    MarkerSet(#[from] MarkerSetError),
    #[error("filter: {0}")]
    Filter(#[from] SignalError),
    #[error("the trial has no frames")]
    Empty,
    #[error("no mechanical model with {0} dof (38 or 26)")]
    Dof(usize),
    #[error(
        "landmark {label} is missing for {duration_s:.2} s (frames {first}–{last}); gaps up to \
         {max_gap_s:.2} s are filled: fill it in the capture software, or allow longer gaps \
         (--max-gap)"
    )]
    Gap {
        label: String,
        first: usize,
        last: usize,
        duration_s: f64,
        max_gap_s: f64,
    },
}

#[derive(Clone, Debug)]
pub struct ModelOptions {
    pub subject: SubjectInput,
    /// A marker set to use instead of the automatic choice.
    pub markerset: Option<MarkerSet>,
    /// A static trial to calibrate cluster-fixed centres on.
    pub static_trial: Option<Trial>,
    /// A scaled OpenSim model whose hip and knee centres replace the set's.
    pub osim: Option<crate::io::osim::OsimModel>,
    /// Zero-lag low-pass applied to the centres (None: no filtering).
    pub cutoff_hz: Option<f64>,
    pub filter_order: usize,
    /// The mechanical chain: 38 or 26 dof.
    pub dof: usize,
    /// Gaps of a needed landmark up to this long are filled by a cubic spline (flagged in
    /// `Model::filled`); a longer gap, or one at an end of the trial, is refused.
    pub max_gap_s: f64,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions {
            subject: SubjectInput::default(),
            markerset: None,
            static_trial: None,
            osim: None,
            cutoff_hz: Some(6.0),
            filter_order: 4,
            dof: 38,
            max_gap_s: 0.1,
        }
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Model {
    pub markerset: String,
    /// The set as used (after any static calibration).
    #[serde(skip)]
    pub set: MarkerSet,
    #[serde(skip)]
    pub centres: Centres,
    pub body: Body,
    #[serde(skip)]
    pub angles: Angles,
    /// The chain's reconstruction of the posture (and its cost per joint).
    #[serde(skip)]
    pub posture: crate::model::chain::Posture,
    pub calibrated: Vec<String>,
    /// Needed landmarks with gaps: what was filled and what stays missing at the trial's ends.
    pub gaps: Vec<GapReport>,
}

/// The gaps of one needed landmark.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct GapReport {
    pub label: String,
    /// Samples filled by the spline.
    pub filled_samples: usize,
    /// Missing runs at the start or end of the trial, `[first, last]` frames: the centres built
    /// on this landmark, and the dynamics, have no value there.
    pub missing_at_ends: Vec<[usize; 2]>,
}

pub fn build(trial: &Trial, opts: &ModelOptions) -> Result<Model, ModelError> {
    if trial.frames() == 0 {
        return Err(ModelError::Empty);
    }
    let mut set = match &opts.markerset {
        Some(s) => s.clone(),
        None => MarkerSet::choose(&trial.markers)?,
    };
    let mut calibrated = match &opts.static_trial {
        Some(st) => markerset::calibrate_clusters(&mut set, &st.markers)?,
        None => Vec::new(),
    };
    if let Some(osim) = &opts.osim {
        calibrated.extend(markerset::adopt_model_centres(
            &mut set,
            osim,
            &trial.markers,
        )?);
    }
    let (markers, filled) = fill_landmark_gaps(trial, &set, opts.max_gap_s)?;
    let markers = markers.as_ref().unwrap_or(&trial.markers);
    let mut centres = markerset::centres(&set, markers)?;
    let mut pelvis: Option<PelvisTrack> = None;
    if let Some(p) = &set.pelvis {
        let r = markers.find(&p.rasi);
        let l = markers.find(&p.lasi);
        let s: Vec<Option<usize>> = p.sacrum.iter().map(|x| markers.find(x)).collect();
        if let (Some(r), Some(l), true) = (r, l, s.iter().all(Option::is_some)) {
            let s: Vec<usize> = s.into_iter().flatten().collect();
            pelvis = Some(
                (0..trial.frames())
                    .map(|f| {
                        let sac = s.iter().map(|&i| markers.at(f, i)).sum::<glam::DVec3>()
                            / s.len() as f64;
                        (markers.at(f, r), markers.at(f, l), sac)
                    })
                    .collect(),
            );
        }
    }
    if let Some(fc) = opts.cutoff_hz {
        let lp = LowPass::new(opts.filter_order, fc, trial.point_rate_hz)?;
        for c in 0..centres.names.len() {
            filter_trajectory(centres.track_mut(c), &lp)?;
        }
        if let Some(p) = pelvis.as_mut() {
            for k in 0..3 {
                let mut t: Vec<_> = p.iter().map(|x| [x.0, x.1, x.2][k]).collect();
                filter_trajectory(&mut t, &lp)?;
                for (x, v) in p.iter_mut().zip(t) {
                    match k {
                        0 => x.0 = v,
                        1 => x.1 = v,
                        _ => x.2 = v,
                    }
                }
            }
        }
    }
    let mut m = finish(trial, set, centres, pelvis.as_ref(), calibrated, opts)?;
    m.gaps = filled;
    Ok(m)
}

/// Fills the short interior gaps of the landmarks the set reads (in a copy of the markers, made
/// only when one has a gap) and refuses a longer interior gap. Runs missing at the start or end
/// (a subject walking in or out of the volume) stay missing and are reported.
fn fill_landmark_gaps(
    trial: &Trial,
    set: &MarkerSet,
    max_gap_s: f64,
) -> Result<(Option<crate::trial::Markers>, Vec<GapReport>), ModelError> {
    let m = &trial.markers;
    let rate = trial.point_rate_hz;
    let max_gap = (max_gap_s * rate).floor().max(0.0) as usize;
    let mut copy: Option<crate::trial::Markers> = None;
    let mut filled = Vec::new();
    for label in set.landmarks() {
        let Some(k) = m.find(&label) else { continue };
        if (0..m.frames).all(|f| m.at(f, k).is_finite()) {
            continue;
        }
        let c = copy.get_or_insert_with(|| m.clone());
        let mut count = 0;
        let mut axes: [Vec<f64>; 3] = Default::default();
        for (a, axis) in axes.iter_mut().enumerate() {
            // A sample is missing when any coordinate is.
            *axis = (0..m.frames)
                .map(|f| {
                    let p = m.at(f, k);
                    if p.is_finite() {
                        p[a]
                    } else {
                        f64::NAN
                    }
                })
                .collect();
            let flags = crate::kinematics::signal::fill_gaps(axis, max_gap)?;
            count = flags.iter().filter(|x| **x).count();
        }
        let mut missing_at_ends = Vec::new();
        let mut f = 0;
        while f < m.frames {
            if !axes[0][f].is_nan() {
                f += 1;
                continue;
            }
            let start = f;
            while f < m.frames && axes[0][f].is_nan() {
                f += 1;
            }
            if start == 0 || f == m.frames {
                missing_at_ends.push([start, f - 1]);
                continue;
            }
            return Err(ModelError::Gap {
                label,
                first: start,
                last: f - 1,
                duration_s: (f - start) as f64 / rate,
                max_gap_s,
            });
        }
        let [x, y, z] = &axes;
        for (f, ((x, y), z)) in x.iter().zip(y).zip(z).enumerate() {
            c.set(f, k, glam::DVec3::new(*x, *y, *z));
        }
        filled.push(GapReport {
            label,
            filled_samples: count,
            missing_at_ends,
        });
    }
    Ok((copy, filled))
}

/// The model from articular centres (measured, or adapted by `crate::adapt`): derived centres,
/// body, chain reconstruction, angles.
pub fn finish(
    trial: &Trial,
    set: MarkerSet,
    mut centres: Centres,
    pelvis: Option<&PelvisTrack>,
    calibrated: Vec<String>,
    opts: &ModelOptions,
) -> Result<Model, ModelError> {
    body::add_derived_centres(&mut centres);
    let body = body::build(&centres, &trial.subject, opts.subject);
    let time_s = (0..trial.frames()).map(|f| trial.frame_time_s(f)).collect();
    let mech = crate::model::chain::Mechanics::preset(opts.dof).ok_or(ModelError::Dof(opts.dof))?;
    let posture = crate::model::chain::reconstruct(&mech, &centres);
    let angles = angles::sagittal(&centres, pelvis, trial.vertical_axis.unit(), time_s);
    Ok(Model {
        markerset: set.name.clone(),
        set,
        centres,
        body,
        angles,
        posture,
        calibrated,
        gaps: Vec::new(),
    })
}
