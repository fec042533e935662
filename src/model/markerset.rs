//! Marker sets as data: how each articular centre is built from landmarks (Pronost & Dumont
//! §4.2). Presets live in `assets/markersets/*.json` (embedded in the binary); a user file with
//! the same layout is given with `--markerset FILE`. A preset is chosen when all of its
//! `requires` labels are in the trial; an unknown set gets an error that lists, per preset,
//! which labels are missing.
//!
//! A centre is one of:
//! - `{"mean": [labels]}`: the mean of the landmarks (the paper's knee: mean of epicondyles);
//! - `{"first": [labels]}`: the first label present (alternative names);
//! - `{"hip": "harrington2007", "side": "right"|"left"}`: the hip joint centre regressed from
//!   the pelvis landmarks (Harrington et al. 2007, J Biomech 40:595–602: in the pelvis frame at
//!   mid-ASIS, x = −0.24·PD − 9.9 mm, y = −0.30·PW − 10.9 mm, z = ±(0.33·PW + 7.3) mm, with PW the
//!   inter-ASIS width and PD the ASIS–PSIS depth);
//! - `{"lateral": label, "offset_m": d}`: a lateral marker moved medially by half the joint width
//!   along the pelvis's medio-lateral axis;
//! - `{"cluster": [three labels], "local_m": [x, y, z], "calibrate": [labels]}`: a point fixed in
//!   the frame of a three-marker cluster (origin at the first, x toward the second, z normal to
//!   the three); `local_m` is calibrated on a static trial where the `calibrate` landmarks exist
//!   (see [`calibrate_clusters`]).

use std::collections::BTreeMap;

use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::trial::Markers;

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum CentreDef {
    Mean {
        mean: Vec<String>,
    },
    First {
        first: Vec<String>,
    },
    Hip {
        hip: String,
        side: String,
    },
    Lateral {
        lateral: String,
        offset_m: f64,
    },
    Cluster {
        cluster: Vec<String>,
        /// The point in the cluster frame: generic until a static trial calibrates it; `None`:
        /// only a static trial can place it.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        local_m: Option<[f64; 3]>,
        #[serde(default)]
        calibrate: Vec<String>,
    },
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PelvisDef {
    pub rasi: String,
    pub lasi: String,
    /// The posterior landmarks (both PSIS, the sacrum, or one PSIS), averaged; empty: the
    /// pelvis frame takes the lab vertical.
    #[serde(default)]
    pub sacrum: Vec<String>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct MarkerSet {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub requires: Vec<String>,
    #[serde(default)]
    pub pelvis: Option<PelvisDef>,
    pub centres: BTreeMap<String, CentreDef>,
    /// Centres left out, without an error, when the trial lacks their landmarks (a file that
    /// may or may not carry arms).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub optional: Vec<String>,
}

#[derive(Debug, Error)]
pub enum MarkerSetError {
    #[error("marker set file {path}: {why}")]
    BadFile { path: String, why: String },
    #[error("no marker set fits these labels; missing per preset: {0}")]
    Unknown(String),
    #[error(
        "marker set {set}: centre {centre} needs landmark {label}, which the trial does not have"
    )]
    MissingLandmark {
        set: String,
        centre: String,
        label: String,
    },
    #[error("marker set {set}: centre {centre}: {why}")]
    BadCentre {
        set: String,
        centre: String,
        why: String,
    },
}

/// The embedded presets, in the order they are tried when the trial's anatomy is not enough
/// (see [`crate::model::landmarks`]): sets whose knowledge the role table cannot hold (generic
/// cluster offsets, a skeleton's joint names, locoproof's own centre files).
pub const PRESETS: [(&str, &str); 3] = [
    (
        "opensim-gait2354",
        include_str!("../../assets/markersets/opensim-gait2354.json"),
    ),
    (
        "cmu-bvh",
        include_str!("../../assets/markersets/cmu-bvh.json"),
    ),
    (
        "locoproof-centres",
        include_str!("../../assets/markersets/locoproof-centres.json"),
    ),
];

impl MarkerSet {
    /// Every landmark label the set reads (its centres, its pelvis and its requirements).
    pub fn landmarks(&self) -> Vec<String> {
        let mut out: Vec<String> = self.requires.clone();
        if let Some(p) = &self.pelvis {
            out.push(p.rasi.clone());
            out.push(p.lasi.clone());
            out.extend(p.sacrum.iter().cloned());
        }
        for def in self.centres.values() {
            match def {
                CentreDef::Mean { mean: l } | CentreDef::Cluster { cluster: l, .. } => {
                    out.extend(l.iter().cloned())
                }
                // Alternatives: only the first present is read (see `centres`).
                CentreDef::First { .. } | CentreDef::Hip { .. } => {}
                CentreDef::Lateral { lateral, .. } => out.push(lateral.clone()),
            }
        }
        out.sort();
        out.dedup();
        out
    }

    pub fn parse(json: &str, path: &str) -> Result<MarkerSet, MarkerSetError> {
        // A byte-order mark (some editors write one) is not part of the JSON.
        let json = json.strip_prefix('\u{feff}').unwrap_or(json);
        let set: MarkerSet = serde_json::from_str(json).map_err(|e| MarkerSetError::BadFile {
            path: path.to_string(),
            why: e.to_string(),
        })?;
        set.check().map_err(|why| MarkerSetError::BadFile {
            path: path.to_string(),
            why,
        })?;
        Ok(set)
    }

    /// What a well-formed set holds beyond its JSON shape: clusters of three landmarks, means
    /// of at least one, finite offsets, hips of a side.
    fn check(&self) -> Result<(), String> {
        for (name, def) in &self.centres {
            let bad = match def {
                CentreDef::Mean { mean: l } | CentreDef::First { first: l } if l.is_empty() => {
                    Some("names no landmark".to_string())
                }
                CentreDef::Cluster { cluster, .. } if cluster.len() != 3 => Some(format!(
                    "a cluster needs 3 landmarks, {} given",
                    cluster.len()
                )),
                CentreDef::Cluster {
                    local_m: Some(p), ..
                } if !p.iter().all(|x| x.is_finite()) => Some("local_m is not finite".into()),
                CentreDef::Lateral { offset_m, .. } if !offset_m.is_finite() => {
                    Some("offset_m is not finite".into())
                }
                CentreDef::Hip { side, .. }
                    if !["left", "right", "l", "r"].contains(&side.as_str()) =>
                {
                    Some(format!(
                        "hip side {side:?} is neither \"left\" nor \"right\""
                    ))
                }
                _ => None,
            };
            if let Some(why) = bad {
                return Err(format!("centre {name}: {why}"));
            }
        }
        Ok(())
    }
    pub fn presets() -> Vec<MarkerSet> {
        PRESETS
            .iter()
            .filter_map(|(name, json)| MarkerSet::parse(json, name).ok())
            .collect()
    }
    /// The first preset whose required labels are all present (with data).
    pub fn choose_preset(markers: &Markers) -> Option<MarkerSet> {
        MarkerSet::presets()
            .into_iter()
            .find(|set| set.requires.iter().all(|l| markers.find(l).is_some()))
    }
}

/// Articular centres, centre-major so that a trajectory is a slice:
/// `positions_m[centre * frames + frame]`.
#[derive(Clone, Debug, Default)]
pub struct Centres {
    pub names: Vec<String>,
    pub frames: usize,
    pub positions_m: Vec<DVec3>,
}

impl Centres {
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
    pub fn at(&self, frame: usize, centre: usize) -> DVec3 {
        self.positions_m[centre * self.frames + frame]
    }
    pub fn get(&self, frame: usize, name: &str) -> Option<DVec3> {
        self.index(name).map(|c| self.at(frame, c))
    }
    pub fn trajectory(&self, name: &str) -> Option<&[DVec3]> {
        let c = self.index(name)?;
        Some(self.track(c))
    }
    pub fn track(&self, centre: usize) -> &[DVec3] {
        &self.positions_m[centre * self.frames..(centre + 1) * self.frames]
    }
    pub fn track_mut(&mut self, centre: usize) -> &mut [DVec3] {
        let n = self.frames;
        &mut self.positions_m[centre * n..(centre + 1) * n]
    }
    /// Adds (or replaces) a centre's trajectory of `frames` samples.
    pub fn push(&mut self, name: &str, trajectory: Vec<DVec3>) {
        debug_assert_eq!(trajectory.len(), self.frames);
        match self.index(name) {
            Some(c) => self.track_mut(c).copy_from_slice(&trajectory),
            None => {
                self.names.push(name.to_string());
                // Exactly one more trajectory: an hour's centres are hundreds of MB, and
                // doubling the capacity would ask for as much again.
                self.positions_m.reserve_exact(trajectory.len());
                self.positions_m.extend(trajectory);
            }
        }
    }
}

fn need(
    set: &MarkerSet,
    centre: &str,
    markers: &Markers,
    label: &str,
) -> Result<usize, MarkerSetError> {
    markers
        .find(label)
        .ok_or_else(|| MarkerSetError::MissingLandmark {
            set: set.name.clone(),
            centre: centre.to_string(),
            label: label.to_string(),
        })
}

/// Pelvis frame at a frame: origin mid-ASIS, z toward the right ASIS, x anterior, y superior.
pub fn pelvis_frame(rasi: DVec3, lasi: DVec3, sacrum: DVec3) -> (DVec3, DMat3) {
    let origin = (rasi + lasi) / 2.0;
    let z = (rasi - lasi).normalize_or(DVec3::NAN);
    let fwd = origin - sacrum;
    let x = (fwd - z * fwd.dot(z)).normalize_or(DVec3::NAN);
    let y = z.cross(x);
    (origin, DMat3::from_cols(x, y, z))
}

/// Cluster frame: origin at the first marker, x toward the second, z normal to the plane.
/// NaN when a landmark is missing or the three are collinear (never a degenerate frame that
/// would put the centre on the first landmark).
pub fn cluster_frame(a: DVec3, b: DVec3, c: DVec3) -> (DVec3, DMat3) {
    let x = (b - a).normalize_or(DVec3::NAN);
    let z = x.cross(c - a).normalize_or(DVec3::NAN);
    let y = z.cross(x);
    (a, DMat3::from_cols(x, y, z))
}

/// Whether the trial has what a definition reads (for the set's `optional` centres).
fn available(def: &CentreDef, markers: &Markers) -> bool {
    let has = |l: &String| markers.find(l).is_some();
    match def {
        CentreDef::Mean { mean: l } => l.iter().all(has),
        CentreDef::Cluster { cluster, .. } => cluster.iter().all(has),
        CentreDef::First { first } => first.iter().any(has),
        CentreDef::Lateral { lateral, .. } => has(lateral),
        CentreDef::Hip { .. } => true,
    }
}

/// The pelvis at one frame: its frame (origin mid-ASIS, x anterior, y superior, z right), the
/// inter-ASIS width PW and the ASIS–posterior depth PD (NaN without posterior landmarks).
type PelvisAt = (DVec3, DMat3, f64, f64);

/// Builds every centre of the set at every frame. NaN where a landmark is missing. `up` is the
/// lab vertical, used by a pelvis without posterior landmarks.
pub fn centres(set: &MarkerSet, markers: &Markers, up: DVec3) -> Result<Centres, MarkerSetError> {
    let frames = markers.frames;
    let names: Vec<String> = set
        .centres
        .iter()
        .filter(|(name, def)| !set.optional.contains(name) || available(def, markers))
        .map(|(name, _)| name.clone())
        .collect();
    let mut out = Centres {
        names: names.clone(),
        frames,
        positions_m: Vec::with_capacity(frames * names.len()),
    };
    let pelvis = match &set.pelvis {
        Some(p) => {
            let r = need(set, "pelvis", markers, &p.rasi)?;
            let l = need(set, "pelvis", markers, &p.lasi)?;
            let s: Vec<usize> = p
                .sacrum
                .iter()
                .map(|x| need(set, "pelvis", markers, x))
                .collect::<Result<_, _>>()?;
            Some((r, l, s))
        }
        None => None,
    };
    let pelvis_at = |f: usize| -> Option<PelvisAt> {
        let (r, l, s) = pelvis.as_ref()?;
        let (rp, lp) = (markers.at(f, *r), markers.at(f, *l));
        if s.is_empty() {
            let (o, m) = pelvis_frame_upright(rp, lp, up);
            return Some((o, m, (rp - lp).length(), f64::NAN));
        }
        let sac = s.iter().map(|&i| markers.at(f, i)).sum::<DVec3>() / s.len() as f64;
        let (o, m) = pelvis_frame(rp, lp, sac);
        Some((o, m, (rp - lp).length(), ((rp + lp) / 2.0 - sac).length()))
    };
    // The centres in parallel, each into its own part of the output.
    use rayon::prelude::*;
    out.positions_m.resize(frames * names.len(), DVec3::NAN);
    out.positions_m
        .par_chunks_mut(frames.max(1))
        .zip(names.par_iter())
        .try_for_each(|(dst, name)| {
            let t = trajectory(set, name, &set.centres[name], markers, &pelvis_at)?;
            for (d, p) in dst.iter_mut().zip(t) {
                *d = p;
            }
            Ok::<(), MarkerSetError>(())
        })?;
    Ok(out)
}

/// One centre's trajectory from its definition.
fn trajectory(
    set: &MarkerSet,
    name: &str,
    def: &CentreDef,
    markers: &Markers,
    pelvis_at: &(dyn Fn(usize) -> Option<PelvisAt> + Sync),
) -> Result<Vec<DVec3>, MarkerSetError> {
    let frames = markers.frames;
    let bad = |why: String| MarkerSetError::BadCentre {
        set: set.name.clone(),
        centre: name.to_string(),
        why,
    };
    let no_pelvis = |what: &str| {
        if set.pelvis.is_none() {
            Err(bad(format!("{what} needs the set's pelvis landmarks")))
        } else {
            Ok(())
        }
    };
    Ok(match def {
        CentreDef::Mean { mean } => {
            let idx: Vec<usize> = mean
                .iter()
                .map(|l| need(set, name, markers, l))
                .collect::<Result<_, _>>()?;
            if idx.is_empty() {
                return Err(bad("empty landmark list".into()));
            }
            (0..frames)
                .map(|f| idx.iter().map(|&i| markers.at(f, i)).sum::<DVec3>() / idx.len() as f64)
                .collect()
        }
        CentreDef::First { first } => {
            let i = first.iter().find_map(|l| markers.find(l)).ok_or_else(|| {
                MarkerSetError::MissingLandmark {
                    set: set.name.clone(),
                    centre: name.to_string(),
                    label: first.join(" or "),
                }
            })?;
            (0..frames).map(|f| markers.at(f, i)).collect()
        }
        CentreDef::Hip { hip, side } => {
            let sign = if side.starts_with('r') { 1.0 } else { -1.0 };
            no_pelvis("a hip regression")?;
            let local = |pw_mm: f64, pd_mm: f64| -> DVec3 {
                match hip.as_str() {
                    // Harrington et al. 2007, J Biomech 40:595–602 (mm, from mid-ASIS).
                    "harrington2007" => DVec3::new(
                        -0.24 * pd_mm - 9.9,
                        -0.30 * pw_mm - 10.9,
                        sign * (0.33 * pw_mm + 7.3),
                    ),
                    // Bell, Pedersen & Brand 1990, J Biomech 23:617–621: 19 % PW posterior,
                    // 30 % distal, 14 % medial of the ASIS (36 % lateral of mid-ASIS).
                    _ => DVec3::new(-0.19 * pw_mm, -0.30 * pw_mm, sign * 0.36 * pw_mm),
                }
            };
            if hip != "harrington2007" && hip != "bell1990" {
                return Err(bad(format!(
                    "unknown hip regression '{hip}' (harrington2007, bell1990)"
                )));
            }
            (0..frames)
                .map(|f| match pelvis_at(f) {
                    Some((o, r, pw, pd)) => o + r * (local(pw * 1000.0, pd * 1000.0) / 1000.0),
                    None => DVec3::NAN,
                })
                .collect()
        }
        CentreDef::Lateral { lateral, offset_m } => {
            let i = need(set, name, markers, lateral)?;
            let sign = if name.starts_with('r') { -1.0 } else { 1.0 };
            no_pelvis("a lateral-marker centre")?;
            (0..frames)
                .map(|f| match pelvis_at(f) {
                    Some((_, r, _, _)) => markers.at(f, i) + r.z_axis * (sign * offset_m),
                    None => DVec3::NAN,
                })
                .collect()
        }
        CentreDef::Cluster {
            cluster, local_m, ..
        } => {
            let Some(local) = local_m else {
                return Err(bad(
                    "a cluster point that no static trial has calibrated (give --static)".into(),
                ));
            };
            if cluster.len() != 3 {
                return Err(bad(format!(
                    "a cluster needs 3 landmarks, {} given",
                    cluster.len()
                )));
            }
            let idx: Vec<usize> = cluster
                .iter()
                .map(|l| need(set, name, markers, l))
                .collect::<Result<_, _>>()?;
            let local = DVec3::from_array(*local);
            (0..frames)
                .map(|f| {
                    let (o, r) = cluster_frame(
                        markers.at(f, idx[0]),
                        markers.at(f, idx[1]),
                        markers.at(f, idx[2]),
                    );
                    o + r * local
                })
                .collect()
        }
    })
}

/// Pelvis frame without posterior landmarks: origin mid-ASIS, z toward the right ASIS, y the lab
/// vertical made perpendicular to z, x = y × z (anterior when z points right).
pub fn pelvis_frame_upright(rasi: DVec3, lasi: DVec3, up: DVec3) -> (DVec3, DMat3) {
    let origin = (rasi + lasi) / 2.0;
    let z = (rasi - lasi).normalize_or(DVec3::NAN);
    let y = (up - z * up.dot(z)).normalize_or(DVec3::NAN);
    (origin, DMat3::from_cols(y.cross(z), y, z))
}

/// Calibrates every cluster centre on a static trial: `local_m` becomes the mean, over the
/// frames, of the `calibrate` landmarks' mean expressed in the cluster frame.
pub fn calibrate_clusters(
    set: &mut MarkerSet,
    static_markers: &Markers,
) -> Result<Vec<String>, MarkerSetError> {
    let mut done = Vec::new();
    let set_name = set.name.clone();
    for (name, def) in set.centres.iter_mut() {
        let CentreDef::Cluster {
            cluster,
            local_m,
            calibrate,
            ..
        } = def
        else {
            continue;
        };
        if calibrate.is_empty() {
            continue;
        }
        if cluster.len() != 3 {
            return Err(MarkerSetError::BadCentre {
                set: set_name.clone(),
                centre: name.clone(),
                why: format!("a cluster needs 3 landmarks, {} given", cluster.len()),
            });
        }
        let find = |l: &String| {
            static_markers
                .find(l)
                .ok_or_else(|| MarkerSetError::MissingLandmark {
                    set: set_name.clone(),
                    centre: name.clone(),
                    label: l.clone(),
                })
        };
        let c: Vec<usize> = cluster.iter().map(find).collect::<Result<_, _>>()?;
        let k: Vec<usize> = calibrate.iter().map(find).collect::<Result<_, _>>()?;
        let (mut sum, mut n) = (DVec3::ZERO, 0);
        for f in 0..static_markers.frames {
            let (o, r) = cluster_frame(
                static_markers.at(f, c[0]),
                static_markers.at(f, c[1]),
                static_markers.at(f, c[2]),
            );
            let target = k.iter().map(|&i| static_markers.at(f, i)).sum::<DVec3>() / k.len() as f64;
            let local = r.transpose() * (target - o);
            if local.is_finite() {
                sum += local;
                n += 1;
            }
        }
        if n == 0 {
            return Err(MarkerSetError::BadCentre {
                set: set_name.clone(),
                centre: name.clone(),
                why: "no static frame has all the calibration landmarks".into(),
            });
        }
        *local_m = Some((sum / n as f64).to_array());
        done.push(name.clone());
    }
    Ok(done)
}

/// Takes hip and knee centres from a scaled, marker-placed OpenSim model: a hip is the model's
/// hip joint centre in its pelvis, a knee the origin of the model's tibia (where OpenSim puts
/// the knee when its translation follows the knee angle), each expressed in the frame of three
/// of that body's placed markers that the trial has (the three spanning the largest triangle).
/// The model fixes where the centre sits among the markers, as a static calibration does. The
/// ankles stay on the malleoli (tracked by the foot markers): against OpenSim's own inverse
/// dynamics they do better than the model's ankle among the shank markers. Returns what was
/// adopted, e.g. `r_hip from hip_r (R.ASIS L.ASIS V.Sacral)`.
pub fn adopt_model_centres(
    set: &mut MarkerSet,
    model: &crate::io::osim::OsimModel,
    markers: &Markers,
) -> Result<Vec<String>, MarkerSetError> {
    let mut done = Vec::new();
    let set_name = set.name.clone();
    for (name, def) in set.centres.iter_mut() {
        let (side, joint) = name.split_once('_').unwrap_or(("", name));
        if joint != "hip" && joint != "knee" {
            continue;
        }
        let bad = |why: String| MarkerSetError::BadCentre {
            set: set_name.clone(),
            centre: name.clone(),
            why,
        };
        let j = model.leg_joint(joint, side).ok_or_else(|| {
            bad(format!(
                "the OpenSim model has no {joint} joint on side {side} (by name, {joint}_{side}, or by its bodies)"
            ))
        })?;
        // A fixed centre rides on the parent's markers; a moving one (a knee) is the child's
        // origin on the child's markers.
        let (body, centre) = if j.fixed_centre {
            (&j.parent_body, j.centre_in_parent_m)
        } else {
            (&j.child_body, j.centre_in_child_m)
        };
        let on: Vec<_> = model
            .markers_on(body)
            .filter(|m| markers.find(&m.name).is_some())
            .collect();
        let mut best: Option<(f64, [usize; 3])> = None;
        for a in 0..on.len() {
            for b in a + 1..on.len() {
                for c in b + 1..on.len() {
                    let (pa, pb, pc) = (on[a].location_m, on[b].location_m, on[c].location_m);
                    let area = (pb - pa).cross(pc - pa).length();
                    if best.is_none_or(|(s, _)| area > s) {
                        best = Some((area, [a, b, c]));
                    }
                }
            }
        }
        let Some((_, [a, b, c])) = best.filter(|(s, _)| *s > 1e-4) else {
            let theirs: Vec<&str> = model.markers_on(body).map(|m| m.name.as_str()).collect();
            return Err(bad(format!(
                "the trial has fewer than three well-spread markers of the model's {body} (the model places {} there; the trial has {})",
                theirs.join(" "),
                if on.is_empty() {
                    "none of them".to_string()
                } else {
                    on.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(" ")
                }
            )));
        };
        let (o, r) = cluster_frame(on[a].location_m, on[b].location_m, on[c].location_m);
        let local = r.transpose() * (centre - o);
        let cluster: Vec<String> = [a, b, c].iter().map(|&i| on[i].name.clone()).collect();
        done.push(format!("{name} from {} ({})", j.name, cluster.join(" ")));
        *def = CentreDef::Cluster {
            cluster,
            local_m: Some(local.to_array()),
            calibrate: Vec::new(),
        };
    }
    Ok(done)
}
