//! Trial → model: choose (or take) the marker set, build the articular centres, low-pass them,
//! measure the segments and attach masses and inertias, then the joint angles.

use serde::Serialize;
use thiserror::Error;

use crate::kinematics::signal::{filter_trajectory, LowPass, SignalError};
use crate::model::angles::{self, Angles, PelvisTrack};
use crate::model::axes::JointAxes;
use crate::model::body::{self, Body, SubjectInput};
use crate::model::markerset::{self, Centres, MarkerSet, MarkerSetError};
use crate::trial::Trial;

#[derive(Debug, Error)]
pub enum ModelError {
    #[error(transparent)]
    MarkerSet(#[from] MarkerSetError),
    /// The trial's anatomy is not enough for a model (and no preset fits its labels).
    #[error(transparent)]
    Anatomy(#[from] crate::model::landmarks::Refusal),
    #[error("{0}")]
    Nothing(String),
    #[error("static trial {path}: {source}")]
    Static {
        path: std::path::PathBuf,
        source: crate::io::ReadError,
    },
    /// Clusters and a static trial given (`--static`) could not stand in for the missing
    /// landmarks.
    #[error("clusters with the static trial: {0}")]
    Cast(#[from] crate::model::cast::CastError),
    #[error(transparent)]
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
    /// Look for a static trial beside the trial's file (a name containing "static") when the
    /// set has cluster points to calibrate and none was given.
    pub static_beside: bool,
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
            static_beside: true,
            osim: None,
            cutoff_hz: Some(6.0),
            filter_order: 4,
            dof: 38,
            max_gap_s: 0.1,
        }
    }
}

/// A trial's model, split as Pinocchio splits `Model` and `Data`: its own fields are the
/// constant model (the marker set as used and how the centres were made, the body: segments,
/// masses, inertias, the chain's dof), built once from the settled subject
/// ([`crate::model::body::settle`]); [`Model::motion`] is the per-frame data on it (centres,
/// angles, the gaps filled, the jumps), which the model dereferences to (`model.centres`).
#[derive(Clone, Debug, Serialize)]
pub struct Model {
    pub markerset: String,
    /// The set as used (after any static calibration).
    #[serde(skip)]
    pub set: MarkerSet,
    pub body: Body,
    /// The mechanical chain's degrees of freedom (38 or 26); its reconstruction of the posture
    /// is made where it is used ([`Model::posture`]): the dynamics do not need it.
    pub dof: usize,
    pub calibrated: Vec<String>,
    /// How the centres were made: the landmarks used in place of others, the static trial found
    /// beside the file, the trunk riding on the pelvis … one line each.
    pub notes: Vec<String>,
    /// The anatomical roles of the trial's labels (when the set was made from them).
    pub found: Option<crate::model::landmarks::Found>,
    /// The per-frame data.
    #[serde(flatten)]
    pub motion: Motion,
}

/// The per-frame data of a model (Pinocchio's `Data`): what the trial's frames give on the
/// constant body.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Motion {
    #[serde(skip)]
    pub centres: Centres,
    #[serde(skip)]
    pub angles: Angles,
    /// Needed landmarks with gaps: what was filled and what stays missing at the trial's ends.
    pub gaps: Vec<GapReport>,
    /// The largest change of each leg bone's and the trunk's length from one frame to the next,
    /// on the centres before the low-pass (a landmark that jumps shows here, not after the
    /// filter spreads it): (segment, metres, frame).
    pub length_jumps: Vec<(String, f64, usize)>,
    /// Per frame, the median over the centres of |x(i+1) − 2 x(i) + x(i−1)| before the
    /// low-pass, m (NaN at the ends and where fewer than three centres are tracked): a body
    /// that moves by accelerations changes it smoothly, a teleport is a step ([`centre_jumps`]).
    pub centre_jump_m: Vec<f64>,
    /// The low-pass cut-off the centres got, Hz (None: not low-passed, or made elsewhere from
    /// centres that were): the analysis tracks a run again at its running cut-off.
    #[serde(skip)]
    pub cutoff_hz: Option<f64>,
}

impl std::ops::Deref for Model {
    type Target = Motion;
    fn deref(&self) -> &Motion {
        &self.motion
    }
}

impl std::ops::DerefMut for Model {
    fn deref_mut(&mut self) -> &mut Motion {
        &mut self.motion
    }
}

impl Model {
    /// The chain's reconstruction of the posture (and its cost per joint), made now.
    pub fn posture(&self) -> crate::model::chain::Posture {
        match crate::model::chain::Mechanics::preset(self.dof) {
            Some(mech) => crate::model::chain::reconstruct(&mech, &self.centres),
            None => crate::model::chain::Posture::default(),
        }
    }

    /// The model taken apart: its motion with how its centres were made, and its body (for an
    /// analysis that settles the subject again, `dynamics::analysis`).
    pub fn into_parts(self) -> (Tracked, Body) {
        (
            Tracked {
                set: self.set,
                calibrated: self.calibrated,
                notes: self.notes,
                found: self.found,
                dof: self.dof,
                motion: self.motion,
            },
            self.body,
        )
    }
}

/// A trial's motion before its body is built: how its centres were made (the marker set as used,
/// the centres calibrated, the notes, the labels' roles, the chain's dof) and the per-frame data.
/// [`Tracked::with_body`] makes the model once the subject is settled.
#[derive(Clone, Debug)]
pub struct Tracked {
    pub set: MarkerSet,
    pub calibrated: Vec<String>,
    pub notes: Vec<String>,
    pub found: Option<crate::model::landmarks::Found>,
    pub dof: usize,
    pub motion: Motion,
}

impl Tracked {
    /// The model of this motion on `body`.
    pub fn with_body(self, body: Body) -> Model {
        Model {
            markerset: self.set.name.clone(),
            set: self.set,
            body,
            dof: self.dof,
            calibrated: self.calibrated,
            notes: self.notes,
            found: self.found,
            motion: self.motion,
        }
    }
}

/// The segments whose length [`Model::length_jumps`] follows: (name, proximal, distal).
const RIGID: [(&str, &str, &str); 5] = [
    ("r_thigh", "r_hip", "r_knee"),
    ("l_thigh", "l_hip", "l_knee"),
    ("r_shank", "r_knee", "r_ankle"),
    ("l_shank", "l_knee", "l_ankle"),
    ("trunk_to_hips", "r_hip", "l_hip"),
];

/// The largest frame-to-frame change of each rigid segment's length in `centres`.
pub fn length_jumps(centres: &Centres) -> Vec<(String, f64, usize)> {
    RIGID
        .iter()
        .filter_map(|(name, a, b)| {
            let (p, d) = (centres.trajectory(a)?, centres.trajectory(b)?);
            let len: Vec<f64> = p.iter().zip(d).map(|(p, d)| (*d - *p).length()).collect();
            let (mut worst, mut at) = (0.0f64, 0);
            for i in 1..len.len() {
                let j = (len[i] - len[i - 1]).abs();
                if j.is_finite() && j > worst {
                    worst = j;
                    at = i;
                }
            }
            Some((name.to_string(), worst, at))
        })
        .collect()
}

/// Per frame, the median over the centres of the second difference of position (see
/// [`Model::centre_jump_m`]).
pub fn centre_jumps(centres: &Centres) -> Vec<f64> {
    let n = centres.frames;
    let mut out = vec![f64::NAN; n];
    let mut d = Vec::with_capacity(centres.names.len());
    for (i, o) in out.iter_mut().enumerate().take(n.saturating_sub(1)).skip(1) {
        d.clear();
        for c in 0..centres.names.len() {
            let t = centres.track(c);
            let j = (t[i + 1] - 2.0 * t[i] + t[i - 1]).length();
            if j.is_finite() {
                d.push(j);
            }
        }
        if d.len() >= 3 {
            let k = d.len() / 2;
            *o = *d.select_nth_unstable_by(k, f64::total_cmp).1;
        }
    }
    out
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
    /// Interior gaps longer than the longest one filled, `[first, last]` frames: left missing.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub unfilled: Vec<[usize; 2]>,
}

/// The marker set of a trial: the one given, else made from its anatomical landmarks
/// ([`crate::model::landmarks::resolve`]), else the first embedded preset whose labels the trial
/// has (generic cluster offsets, skeletons' joint names, locoproof's own centre files); the
/// anatomy's refusal when none fits.
pub fn choose_set(
    trial: &Trial,
    given: Option<&MarkerSet>,
) -> Result<
    (
        MarkerSet,
        Vec<String>,
        Option<crate::model::landmarks::Found>,
    ),
    ModelError,
> {
    if let Some(s) = given {
        return Ok((s.clone(), Vec::new(), None));
    }
    // A skeleton's joints by name grammar and topology (unless they are locoproof's own
    // centres, as in a .glb it wrote: its preset reads them as they are); its refusal is the
    // one said when neither the landmarks nor a preset fit either.
    let own_centres = MarkerSet::presets().iter().any(|s| {
        s.name == "locoproof-centres" && s.requires.iter().all(|l| trial.markers.find(l).is_some())
    });
    let rig_refusal = match &trial.skeleton {
        Some(_) if own_centres => None,
        Some(sk) => match crate::model::rig::resolve(
            sk,
            &trial.markers,
            trial.vertical_axis,
            trial.format == crate::trial::Format::Bvh,
        ) {
            Ok(r) => {
                let r = r.resolution;
                return Ok((r.set, r.notes, Some(r.found)));
            }
            Err(refusal) => Some(refusal),
        },
        None => None,
    };
    match crate::model::landmarks::resolve(&trial.markers, &trial.subject) {
        Ok(r) => Ok((r.set, r.notes, Some(r.found))),
        Err(refusal) => match MarkerSet::choose_preset(&trial.markers) {
            Some(set) => {
                let note = format!(
                    "marker set {}: a preset that fits the labels (their landmarks alone lack: {})",
                    set.name,
                    refusal.parts()
                );
                Ok((set, vec![note], None))
            }
            None => Err(ModelError::Anatomy(rig_refusal.unwrap_or(refusal))),
        },
    }
}

/// Every file that reading, modelling and analysing the trial at `path` may open without being
/// asked (the one list every command checks its outputs against): what the reader opens
/// ([`crate::io::opened_with`]: the trial, its ExternalLoads XML, `grf` or the `NAME_grf.mot`
/// beside it and its XML, a glTF's buffers), the trial's hand-label session, and the static trial
/// found beside it. The files a command's options name (`--markerset`, `--static`, `--osim`) are
/// the command's to add.
pub fn files_read_with(
    path: &std::path::Path,
    grf: Option<&std::path::Path>,
) -> Vec<std::path::PathBuf> {
    let mut out = crate::io::opened_with(path, grf);
    out.extend(crate::session::path_beside(path));
    out.extend(static_beside(path));
    out
}

/// A static trial beside `path` (same folder, a name containing "static", a trial's extension, a
/// regular file that is in that folder once links are followed, as a glTF's buffers must be),
/// the one whose name shares the longest start with the trial's; none when two share it.
pub fn static_beside(path: &std::path::Path) -> Option<std::path::PathBuf> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    let name = path.file_name()?.to_string_lossy().to_lowercase();
    let real_dir = std::fs::canonicalize(dir).ok()?;
    let inside =
        |p: &std::path::Path| std::fs::canonicalize(p).is_ok_and(|r| r.starts_with(&real_dir));
    let mut best: Option<(usize, std::path::PathBuf, usize)> = None;
    for e in std::fs::read_dir(dir).ok()?.flatten() {
        let p = e.path();
        let n = e.file_name().to_string_lossy().to_lowercase();
        let ext_ok = [".trc", ".c3d"].iter().any(|x| n.ends_with(x));
        if !ext_ok || !n.contains("static") || n == name || !p.is_file() || !inside(&p) {
            continue;
        }
        let common = n
            .chars()
            .zip(name.chars())
            .take_while(|(a, b)| a == b)
            .count();
        match &best {
            Some((c, _, _)) if common < *c => {}
            Some((c, _, tied)) if common == *c => best = Some((common, p, tied + 1)),
            _ => best = Some((common, p, 1)),
        }
    }
    // Two statics as close to the trial's name: which is its subject's is not known.
    best.filter(|(_, _, tied)| *tied == 1).map(|(_, p, _)| p)
}

/// Whether a set has cluster points that a static trial would calibrate.
fn wants_static(set: &MarkerSet) -> bool {
    set.centres.values().any(|d| {
        matches!(d, crate::model::markerset::CentreDef::Cluster { calibrate, .. } if !calibrate.is_empty())
    })
}

/// A trial's model: its motion ([`track`]), the subject settled from what is known without the
/// plates (given, the file, the `--osim` model, estimated), and the body built on them once.
pub fn build(trial: &Trial, opts: &ModelOptions) -> Result<Model, ModelError> {
    Ok(with_body(track(trial, opts)?, trial, opts))
}

/// The model of a motion, its subject settled without the plates and its body built once.
pub fn with_body(tracked: Tracked, trial: &Trial, opts: &ModelOptions) -> Model {
    let centres = &tracked.motion.centres;
    let subject = body::settle(
        &opts.subject,
        &trial.subject,
        opts.osim.as_ref(),
        None,
        centres,
    );
    let body = body::build(centres, &subject, &opts.subject, opts.osim.as_ref());
    tracked.with_body(body)
}

/// A trial's motion, before its body: the marker set (chosen and calibrated), gaps filled (long
/// ones refused), centres (hips and knees from `--osim`), their jumps, the low-pass, the centres
/// the landmarks could not give stood in for, the angles. Where the trial's landmarks alone
/// make none, the landmarks its own motion gives ([`from_motion`]), then the same.
pub fn track(trial: &Trial, opts: &ModelOptions) -> Result<Tracked, ModelError> {
    let first = track_once(trial, opts);
    let Err(mut e) = first else {
        return first;
    };
    match from_motion(trial, opts, &e) {
        Some(Ok(c)) => {
            let again = track_once(&motion_only(trial, c.markers.clone()), opts);
            match again {
                Ok(mut t) => {
                    for f in t.found.iter_mut().flat_map(|f| f.labels.iter_mut()) {
                        if let Some(h) = c.how(&f.label) {
                            f.how = h.to_string();
                        }
                    }
                    t.notes.extend(c.notes.iter().cloned());
                    for (label, how) in &c.virtual_labels {
                        t.notes.push(format!("{label}: {how}"));
                    }
                    Ok(t)
                }
                Err(again) => Err(with_reason(
                    e,
                    &format!("with the landmarks the motion gives: {again}"),
                )),
            }
        }
        Some(Err(why)) => {
            e = with_reason(e, &why);
            Err(e)
        }
        None => Err(e),
    }
}

/// The error, its reason for the motion's landmarks failing added (a refusal stays typed: the
/// reason is one more line of what it lacks).
fn with_reason(e: ModelError, why: &str) -> ModelError {
    match e {
        ModelError::Anatomy(mut r) => {
            r.missing.push(format!("functional joint centres: {why}"));
            ModelError::Anatomy(r)
        }
        ModelError::Nothing(s) => ModelError::Nothing(format!("{s}; {why}")),
        e => e,
    }
}

/// The landmarks a trial's own motion gives where its labels alone make no model (`e`, the
/// error of the plain model): a landmark seen in few frames calibrated on its cluster within the
/// trial ([`crate::model::cast::in_trial`], when no frame has every landmark), or the joint
/// centres from the motion ([`crate::model::functional`], when the anatomy lacks knees or ankles
/// that clusters could carry and no static trial is given). None where neither applies (a
/// marker set or a static trial given, a skeleton, another error).
pub fn from_motion(
    trial: &Trial,
    opts: &ModelOptions,
    e: &ModelError,
) -> Option<Result<crate::model::cast::CastTrial, String>> {
    use crate::model::landmarks::{LackKind, LegPart};
    if opts.markerset.is_some() || opts.static_trial.is_some() || trial.skeleton.is_some() {
        return None;
    }
    match e {
        // A trial the in-trial calibration has nothing for keeps its own error, unchanged.
        ModelError::Nothing(_) => match crate::model::cast::in_trial(trial) {
            Ok(c) => Some(Ok(c)),
            Err(
                crate::model::cast::CastError::Nothing(_)
                | crate::model::cast::CastError::Anatomy(_),
            ) => None,
            Err(e) => Some(Err(format!("calibration within the trial: {e}"))),
        },
        ModelError::Anatomy(r)
            if !r.pelvis
                && !r.legs.is_empty()
                && r.legs.iter().flat_map(|l| &l.lacks).all(|l| {
                    l.kind == LackKind::StaticWouldGive
                        && matches!(l.part, LegPart::Knee | LegPart::Ankle)
                }) =>
        {
            Some(crate::model::functional::centres(trial).map_err(|e| e.to_string()))
        }
        _ => None,
    }
}

/// What [`track`] would take from the motion, without tracking the trial (for `inspect`): the
/// functional centres where the anatomy is refused for knees and ankles that clusters carry,
/// the in-trial calibration where a landmark the anatomy reads is seen in fewer frames than the
/// three a model needs. None where the labels alone make the model.
pub fn motion_landmarks(trial: &Trial) -> Option<Result<crate::model::cast::CastTrial, String>> {
    let opts = ModelOptions::default();
    match crate::model::landmarks::resolve(&trial.markers, &trial.subject) {
        Err(r) => from_motion(trial, &opts, &ModelError::Anatomy(r)),
        Ok(res) => {
            let m = &trial.markers;
            let sparse = res.set.landmarks().iter().any(|l| {
                m.find(l)
                    .is_some_and(|k| (0..m.frames).filter(|&f| m.at(f, k).is_finite()).count() < 3)
            });
            if sparse {
                from_motion(trial, &opts, &ModelError::Nothing(String::new()))
            } else {
                None
            }
        }
    }
}

/// The motion of a trial with other markers: no plates, no analog channels (they stay with the
/// trial the caller holds).
fn motion_only(trial: &Trial, markers: crate::trial::Markers) -> Trial {
    Trial {
        format: trial.format,
        point_rate_hz: trial.point_rate_hz,
        first_frame_time_s: trial.first_frame_time_s,
        vertical_axis: trial.vertical_axis,
        markers,
        analog: None,
        force_plates: Vec::new(),
        ground_reactions: Vec::new(),
        events: trial.events.clone(),
        subject: trial.subject.clone(),
        skeleton: None,
        warnings: Vec::new(),
        path: trial.path.clone(),
        ground_reactions_file: None,
    }
}

fn track_once(trial: &Trial, opts: &ModelOptions) -> Result<Tracked, ModelError> {
    if trial.frames() == 0 {
        return Err(ModelError::Empty);
    }
    // Clusters with a static trial only where nothing else models the trial: its anatomy and
    // the presets come first (Hamner's run, which the gait2354 preset models with its static's
    // offsets, went from valid to cannot judge through the clusters: 10.3 / 7.0 / 4.8 % BW
    // against its plates).
    let chosen = choose_set(trial, opts.markerset.as_ref());
    let cast = match &chosen {
        Ok(_) => None,
        Err(_) => with_cast(trial, opts)?,
    };
    let real_markers = &trial.markers;
    let trial = cast.as_ref().map_or(trial, |c| &c.0);
    let (mut set, mut notes, mut found) = match (chosen, &cast) {
        (Err(_), Some(_)) => choose_set(trial, opts.markerset.as_ref())?,
        (chosen, _) => chosen?,
    };
    if let Some((_, hows, cast_notes)) = &cast {
        notes.extend(cast_notes.iter().cloned());
        for f in found.iter_mut().flat_map(|f| f.labels.iter_mut()) {
            if let Some((_, h)) = hows.iter().find(|(l, _)| *l == f.label) {
                f.how = h.clone();
            }
        }
    }
    let calibrated = calibrate(trial, real_markers, opts, &mut set, &mut notes)?;
    let (markers, filled) = fill_landmark_gaps(trial, &set, opts.max_gap_s)?;
    let markers = markers.as_ref().unwrap_or(&trial.markers);
    let up = trial.vertical_axis.unit();
    let mut centres = markerset::centres(&set, markers, up)?;
    add_skeleton_heels(trial, opts, &set, &mut centres);
    let mut pelvis = pelvis_track(&set, markers, trial.frames());
    check_usable(&centres, &set, markers, trial)?;
    let jumps = length_jumps(&centres);
    let centre_jump = centre_jumps(&centres);
    // The segments' axial orientation, from the landmarks whose roles the anatomy read (a
    // skeleton's joints are centres, not landmarks).
    let mut axes = match (&found, &trial.skeleton) {
        (Some(f), None) => crate::model::axes::find(f, markers, &centres),
        _ => JointAxes::default(),
    };
    notes.extend(axes.notes());
    if let Some(fc) = opts.cutoff_hz {
        let lp = low_pass(&mut centres, pelvis.as_mut(), fc, trial, opts)?;
        for a in axes.tracks_mut() {
            filter_trajectory(&mut a.lateral, &lp)?;
        }
    }
    substitute_missing(&mut centres, &set, up, trial, opts, &mut notes);
    for g in &filled {
        for [a, b] in &g.unfilled {
            notes.push(format!(
                "landmark {} is missing for {:.2} s (frames {a}–{b}), longer than the {:.2} s filled: those frames have no centres",
                g.label,
                (b + 1 - a) as f64 / trial.point_rate_hz,
                opts.max_gap_s
            ));
        }
    }
    let mut t = track_centres(trial, set, centres, pelvis.as_ref(), calibrated, opts)?;
    // The axes are read here only, by the angles out of the sagittal plane.
    let m = &mut t.motion;
    angles::three_planes(&mut m.angles, &m.centres, pelvis.as_ref(), &axes, up);
    t.motion.gaps = filled;
    t.notes = notes;
    t.found = found;
    t.motion.length_jumps = jumps;
    t.motion.centre_jump_m = centre_jump;
    t.motion.cutoff_hz = opts.cutoff_hz;
    Ok(t)
}

/// The trial with the static trial's landmarks it lacks as virtual markers, rebuilt from its
/// segments' clusters ([`crate::model::cast`]), for a trial no set models (neither its own
/// anatomy nor a preset: [`track`] calls it then) when a static trial is given (then a failure is the error) or found beside it (then a
/// failure is a note, and the presets are tried); with how each virtual marker was made and the
/// notes.
type WithCast = (Trial, Vec<(String, String)>, Vec<String>);

fn with_cast(trial: &Trial, opts: &ModelOptions) -> Result<Option<WithCast>, ModelError> {
    // Called where no set fits ([`track`]); a skeleton's joints are no clusters.
    if opts.markerset.is_some() || trial.skeleton.is_some() {
        return Ok(None);
    }
    let found_static;
    let (st, beside) = match (&opts.static_trial, trial.path.as_ref()) {
        (Some(st), _) => (st, None),
        (None, Some(path)) if opts.static_beside => {
            let Some(p) = static_beside(path) else {
                return Ok(None);
            };
            match crate::io::open(&p, &Default::default()) {
                Ok(t) => found_static = t,
                Err(_) => return Ok(None),
            }
            (&found_static, Some(p))
        }
        _ => return Ok(None),
    };
    let cast = match crate::model::cast::reconstruct(trial, st) {
        Ok(c) => c,
        Err(e) if beside.is_none() => return Err(e.into()),
        Err(_) => return Ok(None),
    };
    let mut notes = Vec::new();
    match &beside {
        Some(p) => notes.push(format!(
            "static trial found beside the file: {} (its landmarks carried by the clusters)",
            p.display()
        )),
        None => notes.push("the static trial's landmarks carried by the clusters (CAST)".into()),
    }
    for (label, how) in &cast.virtual_labels {
        notes.push(format!("{label}: {how}"));
    }
    notes.extend(cast.notes.iter().cloned());
    // The motion alone: the plates and analog channels stay with the trial the caller holds.
    let motion = motion_only(trial, cast.markers);
    Ok(Some((motion, cast.virtual_labels, notes)))
}

/// Calibrates the set's cluster points on the static trial (given, else one found beside the
/// file: one that cannot calibrate the set is not the user's error, the generic offsets stay
/// and a note says why) and adopts the `--osim` model's hip and knee centres: the centres so
/// calibrated. The `--osim` centres ride on the trial's own markers (`real`: never on virtual
/// ones a static trial gave).
fn calibrate(
    trial: &Trial,
    real: &crate::trial::Markers,
    opts: &ModelOptions,
    set: &mut MarkerSet,
    notes: &mut Vec<String>,
) -> Result<Vec<String>, ModelError> {
    let found_static;
    let beside = trial.path.as_ref().filter(|_| opts.static_beside);
    let mut static_trial = match (&opts.static_trial, beside) {
        (Some(st), _) => Some(st),
        (None, Some(path)) if wants_static(set) => match static_beside(path) {
            Some(p) => {
                found_static = crate::io::open(&p, &Default::default()).map_err(|source| {
                    ModelError::Static {
                        path: p.clone(),
                        source,
                    }
                })?;
                notes.push(format!(
                    "static trial found beside the file: {}",
                    p.display()
                ));
                Some(&found_static)
            }
            None => None,
        },
        _ => None,
    };
    let mut calibrated = match (static_trial, &opts.static_trial) {
        (Some(st), Some(_)) => markerset::calibrate_clusters(set, &st.markers)?,
        (Some(st), None) => {
            let mut tried = set.clone();
            match markerset::calibrate_clusters(&mut tried, &st.markers) {
                Ok(c) => {
                    *set = tried;
                    c
                }
                Err(e) => {
                    notes.push(format!("the static trial beside the file is not used: {e}"));
                    static_trial = None;
                    Vec::new()
                }
            }
        }
        _ => Vec::new(),
    };
    if static_trial.is_none() && wants_static(set) {
        notes.push(format!(
            "marker set {}: no static trial: its cluster points use the set's generic offsets, \
             another subject's (give --static to calibrate them on this one)",
            set.name
        ));
    }
    if let Some(osim) = &opts.osim {
        calibrated.extend(markerset::adopt_model_centres(set, osim, real)?);
    }
    Ok(calibrated)
}

/// A skeleton's heels: points fixed in the ankle joints' frames (`model::rig`), for a BVH read
/// by the rig's own set.
fn add_skeleton_heels(trial: &Trial, opts: &ModelOptions, set: &MarkerSet, centres: &mut Centres) {
    let (Some(sk), None) = (&trial.skeleton, &opts.markerset) else {
        return;
    };
    if set.name != crate::model::rig::SET_NAME || trial.format != crate::trial::Format::Bvh {
        return;
    }
    if let Ok(r) = crate::model::rig::resolve(sk, &trial.markers, trial.vertical_axis, true) {
        for h in &r.heels {
            if sk.frames() == centres.frames {
                centres.push(&h.centre, h.track(sk));
            }
        }
    }
}

/// The pelvis landmarks per frame (right and left ASIS, the sacrum as the mean of its markers),
/// when the set names them and the trial has them all.
fn pelvis_track(
    set: &MarkerSet,
    markers: &crate::trial::Markers,
    frames: usize,
) -> Option<PelvisTrack> {
    let p = set.pelvis.as_ref()?;
    let r = markers.find(&p.rasi);
    let l = markers.find(&p.lasi);
    let s: Vec<Option<usize>> = p.sacrum.iter().map(|x| markers.find(x)).collect();
    let (Some(r), Some(l), true) = (r, l, !s.is_empty() && s.iter().all(Option::is_some)) else {
        return None;
    };
    let s: Vec<usize> = s.into_iter().flatten().collect();
    Some(
        (0..frames)
            .map(|f| {
                let sac = s.iter().map(|&i| markers.at(f, i)).sum::<glam::DVec3>() / s.len() as f64;
                (markers.at(f, r), markers.at(f, l), sac)
            })
            .collect(),
    )
}

/// The zero-lag low-pass at `fc` Hz of every centre's trajectory and of the pelvis landmarks'
/// three tracks (in parallel: an hour has tens of millions of samples; the result does not
/// depend on the order); a trial too short for the filter is refused. Returns the filter, for
/// the other tracks of the motion (the segments' axes).
fn low_pass(
    centres: &mut Centres,
    pelvis: Option<&mut PelvisTrack>,
    fc: f64,
    trial: &Trial,
    opts: &ModelOptions,
) -> Result<LowPass, ModelError> {
    let lp = LowPass::new(opts.filter_order, fc, trial.point_rate_hz)?;
    if trial.frames() < lp.min_len() {
        return Err(ModelError::Nothing(format!(
            "{} frames: the {fc} Hz low-pass needs at least {} (about {:.2} s at {} Hz); nothing to analyse",
            trial.frames(),
            lp.min_len(),
            lp.min_len() as f64 / trial.point_rate_hz,
            trial.point_rate_hz
        )));
    }
    use rayon::prelude::*;
    let frames = centres.frames.max(1);
    let positions = &mut centres.positions_m;
    let (filtered, pelvis_filtered) = rayon::join(
        || {
            positions
                .par_chunks_mut(frames)
                .try_for_each(|t| filter_trajectory(t, &lp))
        },
        || -> Result<(), SignalError> {
            let Some(p) = pelvis else {
                return Ok(());
            };
            let mut tracks: [Vec<glam::DVec3>; 3] = [
                p.iter().map(|x| x.0).collect(),
                p.iter().map(|x| x.1).collect(),
                p.iter().map(|x| x.2).collect(),
            ];
            tracks
                .par_iter_mut()
                .try_for_each(|t| filter_trajectory(t, &lp))?;
            for (i, x) in p.iter_mut().enumerate() {
                *x = (tracks[0][i], tracks[1][i], tracks[2][i]);
            }
            Ok(())
        },
    );
    filtered?;
    pelvis_filtered?;
    Ok(lp)
}

/// Refuses a trial whose centres hold nothing to analyse (every landmark missing or at one
/// point), or whose leg segments are implausible as human (a unit mistake).
/// The centres without which there are no legs to analyse.
const LEG_CENTRES: [&str; 8] = [
    "r_hip", "l_hip", "r_knee", "l_knee", "r_ankle", "l_ankle", "r_toe", "l_toe",
];

fn check_usable(
    centres: &Centres,
    set: &MarkerSet,
    markers: &crate::trial::Markers,
    trial: &Trial,
) -> Result<(), ModelError> {
    // The legs carry the dynamics: the set must make every one of their centres (a leg with
    // none of its knee, ankle and toe is not instrumented: a one-sided set, if the other is
    // whole)…
    let absent_leg = |p: &str| {
        ["knee", "ankle", "toe"]
            .iter()
            .all(|j| centres.index(&format!("{p}_{j}")).is_none())
    };
    let one_sided = absent_leg("r") != absent_leg("l");
    let missing: Vec<&str> = LEG_CENTRES
        .iter()
        .copied()
        .filter(|n| centres.index(n).is_none())
        .filter(|n| !(one_sided && n.get(..1).is_some_and(absent_leg)))
        .collect();
    if !missing.is_empty() {
        return Err(ModelError::Nothing(format!(
            "marker set {} makes no {} centre: the legs carry the dynamics; nothing to analyse",
            set.name,
            missing.join(", ")
        )));
    }
    // …and at least a few frames must have all of them.
    let legs: Vec<usize> = centres
        .names
        .iter()
        .enumerate()
        .filter(|(_, n)| {
            ["hip", "knee", "ankle", "toe"]
                .iter()
                .any(|j| n.ends_with(j) && (n.starts_with("r_") || n.starts_with("l_")))
        })
        .map(|(i, _)| i)
        .collect();
    let finite_frames = (0..centres.frames)
        .filter(|&f| legs.iter().all(|&c| centres.at(f, c).is_finite()))
        .count();
    if finite_frames < 3 {
        // Say which landmarks are the bottleneck: those present in the fewest frames.
        let mut sparse: Vec<(usize, String)> = set
            .landmarks()
            .into_iter()
            .filter_map(|l| {
                let k = markers.find(&l)?;
                let n = (0..markers.frames)
                    .filter(|&f| markers.at(f, k).is_finite())
                    .count();
                (n * 2 < markers.frames).then_some((n, l))
            })
            .collect();
        sparse.sort();
        let list: Vec<String> = sparse
            .iter()
            .take(8)
            .map(|(n, l)| format!("{l} ({n} frame{})", if *n == 1 { "" } else { "s" }))
            .collect();
        return Err(ModelError::Nothing(format!(
            "no frame (of {}) has every leg landmark the model needs: nothing to analyse{}",
            trial.frames(),
            if list.is_empty() {
                String::new()
            } else {
                format!("; present in few frames: {}", list.join(", "))
            }
        )));
    }
    for side in ["r", "l"] {
        for (seg, a, b) in [("thigh", "hip", "knee"), ("shank", "knee", "ankle")] {
            let (Some(p), Some(q)) = (
                centres.trajectory(&format!("{side}_{a}")),
                centres.trajectory(&format!("{side}_{b}")),
            ) else {
                continue;
            };
            let Some(len) = body::mean_distance(p, q) else {
                continue;
            };
            if !(0.15..=0.8).contains(&len) {
                return Err(ModelError::Nothing(format!(
                    "the {side} {seg} is {:.3} m long on average, not a human's (0.15–0.8 m): are the file's units right?",
                    len
                )));
            }
        }
    }
    Ok(())
}

/// Centres the landmarks could not give, stood in for (one note each): a heel by the ankle
/// (the foot runs ankle → toe), and a neck upright above the hips for a lower-body set, as high
/// above them as de Leva's trunk is long relative to the legs.
fn substitute_missing(
    centres: &mut Centres,
    set: &MarkerSet,
    up: glam::DVec3,
    trial: &Trial,
    opts: &ModelOptions,
    notes: &mut Vec<String>,
) {
    use glam::DVec3;
    for side in ["r", "l"] {
        let heel = format!("{side}_heel");
        if centres.index(&heel).is_none() {
            if let Some(a) = centres.trajectory(&format!("{side}_ankle")) {
                let a = a.to_vec();
                centres.push(&heel, a);
            }
        }
    }
    if centres.index("neck").is_some() || set.pelvis.is_none() {
        return;
    }
    let (Some(r), Some(l)) = (centres.trajectory("r_hip"), centres.trajectory("l_hip")) else {
        return;
    };
    let mid: Vec<DVec3> = r.iter().zip(l).map(|(a, b)| (*a + *b) / 2.0).collect();
    // The mean over the legs there are (one, for a one-sided set).
    let legs_m: Vec<f64> = ["r", "l"]
        .iter()
        .filter_map(|s| {
            let h = centres.trajectory(&format!("{s}_hip"))?;
            let k = centres.trajectory(&format!("{s}_knee"))?;
            let a = centres.trajectory(&format!("{s}_ankle"))?;
            Some(body::mean_distance(h, k)? + body::mean_distance(k, a)?)
        })
        .collect();
    let leg_m = legs_m.iter().sum::<f64>() / legs_m.len().max(1) as f64;
    let sex = opts
        .subject
        .sex
        .or(trial.subject.sex)
        .unwrap_or(crate::trial::Sex::Male);
    let asex = match sex {
        crate::trial::Sex::Male => crate::model::anthropometry::Sex::Male,
        crate::trial::Sex::Female => crate::model::anthropometry::Sex::Female,
    };
    use crate::model::anthropometry::{de_leva, Segment};
    let ratio = de_leva(asex, Segment::Trunk).mean_length_m
        / (de_leva(asex, Segment::Thigh).mean_length_m
            + de_leva(asex, Segment::Shank).mean_length_m);
    let trunk_m = ratio * leg_m;
    // The trunk upright above the hips, not riding on the pelvis: in walking the thorax stays
    // nearer the vertical than the pelvis tilts and drops (the trunk's lateral bend opposes the
    // pelvis's obliquity), and a head-arms-trunk rigid with the pelvis swings its 60 % of the
    // body's mass through every tilt of it (issue 26: the corpus' lower-body sets, lateral GRF
    // median 6.7 → 5.6 % BW out of sample; with the sideways low-pass, 5.7 → 3.0 over the
    // corpus' feet).
    let com_from_hips = de_leva(asex, Segment::Trunk).com_from_proximal;
    let axis: Vec<DVec3> = r.iter().zip(l).map(|(a, b)| *a - *b).collect();
    let neck = counter_swaying_neck(&mid, &axis, up, trunk_m, com_from_hips, trial.point_rate_hz);
    centres.push("neck", neck);
    notes.push(format!(
        "trunk: no trunk landmarks (C7, clavicle, shoulders): the head-arms-trunk follows the hips, upright, its top {trunk_m:.2} m above them (de Leva's trunk to leg length), its centre of mass swaying fore-aft {HAT_SWAY_OF_HIPS} of the hips' sway (as on full-body captures) and sideways as the hips low-passed at {HAT_LATERAL_CUTOFF_HZ} Hz (against the plates)"
    ));
}

/// How much of the hips' fore-aft sway (about their path) the trunk's centre of mass follows.
/// Measured on full-body captures, where the trunk has its own landmarks: the slope of the trunk
/// centre's horizontal acceleration on the hips' midpoint's, per capture, has a median of 0.80
/// over 18 captures of 8 sources (0.50–0.92: walks, turns and runs of CMU, 100STYLE, Adelaide,
/// OpenSim's subject01, walking2 and Hamner, c3d.org's sub_labels, Helen Hayes and EVaRT samples).
/// The trunk is not rigid with the pelvis (its pitch opposes the pelvis's), so the
/// head-arms-trunk of a lower-body set, 60 % of the mass, swings less than its hips. Sideways the
/// trunk follows the hips low-passed instead ([`HAT_LATERAL_CUTOFF_HZ`]).
pub const HAT_SWAY_OF_HIPS: f64 = 0.8;

/// The cut-off of the low-pass by which a lower-body set's head-arms-trunk follows the hips'
/// midpoint sideways, Hz (zero lag, order 2 in all: first order each way; 1/√2 of the amplitude
/// passes at 1.5 Hz, 85 % of a walk's sway at its stride frequency, 1 Hz, 8 % of an 8 Hz jolt).
/// The trunk does not take the pelvis's quick sideways jolts (its lateral bend opposes the
/// pelvis's, and the pelvis's markers wobble on it at each heel strike). Chosen against the
/// plates, not on full-body captures (whose trunk centres stand on the same pelvis markers and
/// carry their jolts): the sideways force the head-arms-trunk needs, the plates' total less the
/// legs' m·a, on the corpus' lower-body sets and full-body trials stripped of their upper body,
/// leave-one-lab-out (`tests/accuracy.rs::the_head_arms_trunk_sways_as_the_hips_low_passed`).
/// Fore-aft the same low-pass would take the step's braking and push, at the step frequency
/// (about 2 Hz): there the trunk keeps [`HAT_SWAY_OF_HIPS`].
pub const HAT_LATERAL_CUTOFF_HZ: f64 = 1.5;

/// The hips' path about which they sway: a centred moving average over this long, s (longer than
/// a walking stride, about 1.1 s, Perry & Burnfield), shortened symmetrically near the ends of
/// the frames the hips are seen.
const HIP_PATH_WINDOW_S: f64 = 1.2;

/// The top of an upright trunk of length `trunk_m` above the hips' midpoint `mid`, moved
/// horizontally so that its centre of mass (`com_from_hips` of the way up) sways fore-aft
/// [`HAT_SWAY_OF_HIPS`] of the hips' sway about their path, and sideways as the hips low-passed
/// at [`HAT_LATERAL_CUTOFF_HZ`]; its height is the hips'. Sideways is along the hip-to-hip axis
/// (`hip_axis`, right less left) averaged over the path's window: the pelvis's heading, which a
/// treadmill walk, a stand and a turn on the spot have as an overground walk has (the path's
/// direction has none there). Over each run of frames where the hips are seen (a run too short
/// for the filter keeps the hips' sideways motion); the top leans against the hips' quick moves.
fn counter_swaying_neck(
    mid: &[glam::DVec3],
    hip_axis: &[glam::DVec3],
    up: glam::DVec3,
    trunk_m: f64,
    com_from_hips: f64,
    rate_hz: f64,
) -> Vec<glam::DVec3> {
    use glam::DVec3;
    let n = mid.len().min(hip_axis.len());
    let half = ((HIP_PATH_WINDOW_S / 2.0 * rate_hz).round() as usize).max(1);
    let horizontal = |v: DVec3| v - up * v.dot(up);
    let lp = LowPass::new(2, HAT_LATERAL_CUTOFF_HZ, rate_hz).ok();
    let mut neck: Vec<DVec3> = mid.iter().map(|o| *o + up * trunk_m).collect();
    let seen = |i: usize| mid[i].is_finite() && hip_axis[i].is_finite();
    for run in crate::kinematics::signal::runs(n, seen) {
        let path = centred_means(&mid[run.clone()], half);
        let heading = centred_means(&hip_axis[run.clone()], half);
        let mut smooth = mid[run.clone()].to_vec();
        let smoothed = lp.as_ref().is_some_and(|lp| {
            smooth.len() >= lp.min_len() && filter_trajectory(&mut smooth, lp).is_ok()
        });
        for (j, k) in run.enumerate() {
            let sway = horizontal(mid[k] - path[j]);
            let side = horizontal(heading[j]).normalize_or_zero();
            let fore = up.cross(side);
            let across = if smoothed {
                side * horizontal(smooth[j] - mid[k]).dot(side)
            } else {
                DVec3::ZERO
            };
            let along = fore * (sway.dot(fore) * (HAT_SWAY_OF_HIPS - 1.0));
            neck[k] += (along + across) / com_from_hips;
        }
    }
    neck
}

/// The centred moving average of `x` over `2 · half + 1` samples, the window shortened alike on
/// both sides near the ends; inside, a running sum slides.
fn centred_means(x: &[glam::DVec3], half: usize) -> Vec<glam::DVec3> {
    use glam::DVec3;
    let n = x.len();
    let mut running: Option<DVec3> = None;
    (0..n)
        .map(|k| {
            let h = half.min(k).min(n - 1 - k);
            let sum = if h < half {
                running = None;
                x[k - h..=k + h].iter().sum::<DVec3>()
            } else {
                let s = match running {
                    Some(s) => s + x[k + h] - x[k - h - 1],
                    None => x[k - h..=k + h].iter().sum::<DVec3>(),
                };
                running = Some(s);
                s
            };
            sum / (2 * h + 1) as f64
        })
        .collect()
}

/// Fills the short interior gaps of the landmarks the set reads (in a copy of the markers, made
/// only when one has a gap). Longer interior gaps, and runs missing at the start or end (a
/// subject walking in or out of the volume), stay missing and are reported: the centres built
/// on that landmark, and the dynamics, have no value there.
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
    // Which landmarks miss a sample: one pass over the frames, in parallel (the markers are
    // stored frame by frame; a pass per landmark reads a cache line per sample).
    use rayon::prelude::*;
    let landmarks: Vec<(String, usize)> = set
        .landmarks()
        .into_iter()
        .filter_map(|l| m.find(&l).map(|k| (l, k)))
        .collect();
    let none_missing = || vec![false; landmarks.len()];
    let width = m.labels.len().max(1);
    let gappy = m
        .positions_m
        .par_chunks(width * 4096)
        .map(|chunk| {
            let mut g = none_missing();
            for row in chunk.chunks_exact(width) {
                for (g, (_, k)) in g.iter_mut().zip(&landmarks) {
                    *g |= !row[*k].is_finite();
                }
            }
            g
        })
        .reduce(none_missing, |mut a, b| {
            a.iter_mut().zip(b).for_each(|(x, y)| *x |= y);
            a
        });
    for ((label, k), gap) in landmarks.into_iter().zip(gappy) {
        if !gap {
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
        let mut unfilled = Vec::new();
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
            unfilled.push([start, f - 1]);
        }
        let [x, y, z] = &axes;
        for (f, ((x, y), z)) in x.iter().zip(y).zip(z).enumerate() {
            c.set(f, k, glam::DVec3::new(*x, *y, *z));
        }
        filled.push(GapReport {
            label,
            filled_samples: count,
            missing_at_ends,
            unfilled,
        });
    }
    Ok((copy, filled))
}

/// The motion from articular centres (measured, or adapted by `crate::adapt`): derived centres,
/// angles (the chain's dof checked).
pub fn track_centres(
    trial: &Trial,
    set: MarkerSet,
    mut centres: Centres,
    pelvis: Option<&PelvisTrack>,
    calibrated: Vec<String>,
    opts: &ModelOptions,
) -> Result<Tracked, ModelError> {
    body::add_derived_centres(&mut centres);
    let time_s = (0..trial.frames()).map(|f| trial.frame_time_s(f)).collect();
    crate::model::chain::Mechanics::preset(opts.dof).ok_or(ModelError::Dof(opts.dof))?;
    let angles = angles::sagittal(&centres, pelvis, trial.vertical_axis.unit(), time_s);
    Ok(Tracked {
        set,
        calibrated,
        notes: Vec::new(),
        found: None,
        dof: opts.dof,
        motion: Motion {
            centres,
            angles,
            ..Motion::default()
        },
    })
}

/// The model from articular centres ([`track_centres`], then [`with_body`]).
pub fn finish(
    trial: &Trial,
    set: MarkerSet,
    centres: Centres,
    pelvis: Option<&PelvisTrack>,
    calibrated: Vec<String>,
    opts: &ModelOptions,
) -> Result<Model, ModelError> {
    let tracked = track_centres(trial, set, centres, pelvis, calibrated, opts)?;
    Ok(with_body(tracked, trial, opts))
}

#[cfg(test)]
mod tests {
    use super::{counter_swaying_neck, HAT_LATERAL_CUTOFF_HZ, HAT_SWAY_OF_HIPS, HIP_PATH_WINDOW_S};
    use crate::kinematics::signal::LowPass;
    use glam::DVec3;
    use std::f64::consts::PI;

    /// Hips walking straight at 1.3 m/s (and on a treadmill, in place: sideways is the hips'
    /// axis, not the path's direction), surging 10 mm fore-aft twice a second, swaying 30 mm
    /// side to side once a second with a 4 mm jolt eight times a second, and bobbing 20 mm, with
    /// a gap: the trunk's centre of mass (0.45 of the way up) has the hips' height exactly, their
    /// progression, [`HAT_SWAY_OF_HIPS`] of their fore-aft sway about their moving average
    /// (computed here on its own), and, half a second from a run's ends, their sideways sway and
    /// jolt each times the low-pass's gain at its frequency (`LowPass::amplitude_gain`, the
    /// filter's own). The gap stays a gap.
    #[test]
    fn the_trunk_centre_sways_less_than_the_hips() {
        let rate = 100.0;
        let (trunk_m, share) = (0.5, 0.45);
        let n = 1000;
        let wave = |a: f64, f: f64, t: f64| a * (2.0 * PI * f * t).sin();
        for speed in [1.3, 0.0] {
            let mut mid: Vec<DVec3> = (0..n)
                .map(|i| {
                    let t = i as f64 / rate;
                    DVec3::new(
                        speed * t + wave(0.01, 2.0, t),
                        wave(0.03, 1.0, t) + wave(0.004, 8.0, t),
                        0.95 + wave(0.02, 2.0, t),
                    )
                })
                .collect();
            for p in &mut mid[400..420] {
                *p = DVec3::NAN;
            }
            let lp = LowPass::new(2, HAT_LATERAL_CUTOFF_HZ, rate).unwrap();
            let gain = |f: f64| lp.amplitude_gain(f);
            assert!((gain(HAT_LATERAL_CUTOFF_HZ) - 0.5f64.sqrt()).abs() < 1e-6);
            assert!(gain(1.0) > 0.8 && gain(8.0) < 0.1);
            let axis = vec![DVec3::new(0.0, -0.2, 0.0); n];
            let neck = counter_swaying_neck(&mid, &axis, DVec3::Z, trunk_m, share, rate);
            let half = (HIP_PATH_WINDOW_S / 2.0 * rate).round() as usize;
            for k in 0..n {
                if !mid[k].is_finite() {
                    assert!(!neck[k].is_finite(), "{k}");
                    continue;
                }
                let com = mid[k] + (neck[k] - mid[k]) * share;
                assert!((com.z - (mid[k].z + share * trunk_m)).abs() < 1e-12, "{k}");
                let (a, b) = if k < 400 { (0, 400) } else { (420, n) };
                let h = half.min(k - a).min(b - 1 - k);
                let path_x =
                    mid[k - h..=k + h].iter().map(|p| p.x).sum::<f64>() / (2 * h + 1) as f64;
                let want_x = path_x + HAT_SWAY_OF_HIPS * (mid[k].x - path_x);
                assert!(
                    (com.x - want_x).abs() < 1e-9,
                    "{k}: x {} vs {want_x}",
                    com.x
                );
                if (50..350).contains(&k) || (470..950).contains(&k) {
                    let t = k as f64 / rate;
                    let y = gain(1.0) * wave(0.03, 1.0, t) + gain(8.0) * wave(0.004, 8.0, t);
                    assert!((com.y - y).abs() < 5e-4, "{k}: y {} vs {y}", com.y);
                }
            }
        }
    }

    /// A walk from rest to rest (6 s out along x, speed 0 → 1.3 → 0 m/s) and a stand, the hips
    /// swaying 30 mm and jolting 4 mm sideways: where the walk starts and stops the trunk's
    /// centre moves smoothly: its horizontal acceleration, 0.2 s or more from the ends, nowhere
    /// exceeds the hips' own largest (a step of a millimetre in one frame would be 10 m/s² more;
    /// telling fore-aft from sideways by the path's direction, switched at a speed, as first
    /// written, gave 36 m/s² against the hips' 11).
    #[test]
    fn the_trunk_centre_has_no_step_where_a_walk_starts_or_stops() {
        let rate = 100.0;
        let n = 800;
        let (t_walk, length) = (6.0, 4.2);
        let mid: Vec<DVec3> = (0..n)
            .map(|i| {
                let t = i as f64 / rate;
                let x = if t < t_walk {
                    length * (1.0 - (PI * t / t_walk).cos()) / 2.0
                } else {
                    length
                };
                let y = 0.03 * (2.0 * PI * t).sin() + 0.004 * (16.0 * PI * t).sin();
                DVec3::new(x, y, 0.95)
            })
            .collect();
        let share = 0.45;
        let axis = vec![DVec3::new(0.0, -0.2, 0.0); n];
        let neck = counter_swaying_neck(&mid, &axis, DVec3::Z, 0.5, share, rate);
        let com: Vec<DVec3> = (0..n)
            .map(|k| mid[k] + (neck[k] - mid[k]) * share)
            .collect();
        let accel = |x: &[DVec3], k: usize| {
            let a = (x[k + 1] - x[k] * 2.0 + x[k - 1]) * rate * rate;
            DVec3::new(a.x, a.y, 0.0).length()
        };
        // The analysis' figures leave 0.2 s at each end of a run (the filter's edges).
        let largest = |x: &[DVec3]| (20..n - 20).map(|k| accel(x, k)).fold(0.0, f64::max);
        let (hips, trunk) = (largest(&mid), largest(&com));
        assert!(
            hips > 5.0 && trunk <= hips,
            "hips {hips:.2}, trunk {trunk:.2} m/s²"
        );
        eprintln!("hips {hips:.2}, trunk {trunk:.2} m/s²");
    }
}
