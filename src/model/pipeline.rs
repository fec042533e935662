//! Trial → model: choose (or take) the marker set, build the articular centres, low-pass them,
//! measure the segments and attach masses and inertias, then the joint angles.

use serde::Serialize;
use thiserror::Error;

use crate::kinematics::angles::{self, Angles, PelvisTrack};
use crate::kinematics::signal::{LowPass, SignalError};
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
}

#[derive(Clone, Debug)]
pub struct ModelOptions {
    pub subject: SubjectInput,
    /// A marker set to use instead of the automatic choice.
    pub markerset: Option<MarkerSet>,
    /// A static trial to calibrate cluster-fixed centres on.
    pub static_trial: Option<Trial>,
    /// A scaled OpenSim model whose hip centres replace the set's regression.
    pub osim: Option<crate::io::osim::OsimModel>,
    /// Zero-lag low-pass applied to the centres (None: no filtering).
    pub cutoff_hz: Option<f64>,
    pub filter_order: usize,
    /// The mechanical chain: 38 or 26 dof.
    pub dof: usize,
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
    let mut centres = markerset::centres(&set, &trial.markers)?;
    let mut pelvis: Option<PelvisTrack> = None;
    if let Some(p) = &set.pelvis {
        let r = trial.markers.find(&p.rasi);
        let l = trial.markers.find(&p.lasi);
        let s: Vec<Option<usize>> = p.sacrum.iter().map(|x| trial.markers.find(x)).collect();
        if let (Some(r), Some(l), true) = (r, l, s.iter().all(Option::is_some)) {
            let s: Vec<usize> = s.into_iter().flatten().collect();
            pelvis = Some(
                (0..trial.frames())
                    .map(|f| {
                        let sac = s
                            .iter()
                            .map(|&i| trial.markers.at(f, i))
                            .sum::<glam::DVec3>()
                            / s.len() as f64;
                        (trial.markers.at(f, r), trial.markers.at(f, l), sac)
                    })
                    .collect(),
            );
        }
    }
    if let Some(fc) = opts.cutoff_hz {
        let lp = LowPass::new(opts.filter_order, fc, trial.point_rate_hz)?;
        for c in 0..centres.names.len() {
            angles::filter_trajectory(centres.track_mut(c), &lp)?;
        }
        if let Some(p) = pelvis.as_mut() {
            for k in 0..3 {
                let mut t: Vec<_> = p.iter().map(|x| [x.0, x.1, x.2][k]).collect();
                angles::filter_trajectory(&mut t, &lp)?;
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
    finish(trial, set, centres, pelvis.as_ref(), calibrated, opts)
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
    })
}
