//! The command line: every analysis is scriptable, with JSON output.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use serde_json::{json, Value};

use crate::io::{self, OpenOptions};
use crate::trial::Trial;

#[derive(Parser, Debug)]
#[command(
    name = "locoproof",
    version,
    about = "Is this locomotion physically valid? Dynamics-based validation of captured, retargeted and interpolated walks."
)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// A trial to open in the window (no argument: the embedded sample trial).
    pub file: Option<PathBuf>,
    #[command(flatten)]
    pub window: WindowArgs,
}

/// How the window starts.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct WindowArgs {
    /// The side panel shown first.
    #[arg(long, value_parser = ["trial", "detectors", "adaptation"])]
    pub panel: Option<String>,
    /// Measure the window: play the trial, repaint continuously, print the frame-time
    /// statistics (stderr) after N frames and close.
    #[arg(long, value_name = "N")]
    pub frame_stats: Option<usize>,
    /// Multisampling of the 3D view (1: none, cheapest on a software renderer).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4))]
    pub msaa: Option<u32>,
    /// Adaptation values to start with, e.g. `scale=1.3,style=0.9` (scale, femur-tibia, dof,
    /// step-length, style, speed).
    #[arg(long, value_name = "PARAM=VALUE,...", value_parser = parse_adapt_values)]
    pub adapt: Option<AdaptValues>,
}

/// `PARAM=VALUE,...` of `--adapt`.
#[derive(Clone, Debug, Default)]
pub struct AdaptValues(pub Vec<(crate::adapt::Param, f64)>);

fn parse_adapt_values(s: &str) -> std::result::Result<AdaptValues, String> {
    s.split(',')
        .filter(|x| !x.trim().is_empty())
        .map(|kv| {
            let (k, v) = kv
                .split_once('=')
                .ok_or_else(|| format!("'{kv}': expected PARAM=VALUE"))?;
            let p = crate::adapt::Param::parse(k.trim())
                .ok_or_else(|| format!("'{k}': not an adaptation parameter"))?;
            let v: f64 = v.trim().parse().map_err(|e| format!("'{v}': {e}"))?;
            if !v.is_finite() || v <= 0.0 {
                return Err(format!("{k} = {v}: must be a positive number"));
            }
            Ok((p, v))
        })
        .collect::<std::result::Result<Vec<_>, String>>()
        .map(AdaptValues)
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Summarise a trial file (C3D, TRC, MOT/STO, BVH).
    Inspect {
        file: PathBuf,
        /// JSON instead of the human summary.
        #[arg(long)]
        json: bool,
    },
    /// Write each force plate's lab-frame ground reaction, per analog sample, as CSV.
    Forces {
        file: PathBuf,
        /// Output CSV path.
        #[arg(long)]
        csv: PathBuf,
        /// Subtract each channel's baseline (FORCE_PLATFORM:ZERO, else the first 10 %).
        #[arg(long)]
        baseline: bool,
        /// Vertical force below which the COP is left empty, N.
        #[arg(long, default_value_t = 20.0)]
        cop_threshold_n: f64,
    },
    /// Build the biomechanical model: segments with masses and inertias, and joint angles.
    Model {
        file: PathBuf,
        #[command(flatten)]
        subject: SubjectArgs,
        #[command(flatten)]
        centres: CentreArgs,
        /// Low-pass cut-off of the centres, Hz (4th-order zero-lag Butterworth).
        #[arg(long, default_value_t = 6.0)]
        cutoff_hz: f64,
        /// Include the joint angles per frame.
        #[arg(long)]
        angles: bool,
        /// The mechanical chain: 38 (spherical knees, ankles, elbows) or 26 (pin).
        #[arg(long, default_value_t = 38)]
        dof: usize,
        /// Save the marker set used (with its static calibration) as JSON, for reuse.
        #[arg(long)]
        save_markerset: Option<PathBuf>,
        /// JSON instead of the human summary.
        #[arg(long)]
        json: bool,
    },
    /// Heel strikes and toe offs by each detector; or, with --score, Table 1 over many trials.
    Events {
        files: Vec<PathBuf>,
        /// A method name (speed, height, config, zeni, oconnor, forceplate, visual) or `all`.
        #[arg(long, default_value = "all")]
        method: String,
        #[arg(long, default_value = "heel-toe", value_parser = ["heel-toe", "ankle-toe", "heel", "ankle"])]
        support: String,
        /// Ground reactions for a marker file (default: NAME_grf.mot beside it, if any).
        #[arg(long)]
        grf: Option<PathBuf>,
        /// Score the detectors against a reference over all the files.
        #[arg(long)]
        score: bool,
        #[arg(long, default_value = "forceplate", value_parser = ["visual", "forceplate"])]
        reference: String,
        #[arg(long)]
        json: bool,
    },
    /// Inverse dynamics: GRF from kinematics, joint moments, residuals, validation verdict.
    Analyze {
        file: PathBuf,
        /// Measured ground reactions (.mot); default NAME_grf.mot beside a marker file.
        #[arg(long)]
        grf: Option<PathBuf>,
        #[command(flatten)]
        subject: SubjectArgs,
        #[command(flatten)]
        centres: CentreArgs,
        /// Event method (best, speed, height, config, zeni, oconnor, forceplate).
        #[arg(long)]
        events: Option<String>,
        /// Put a force plate (or .mot series) under a foot instead of the automatic assignment
        /// (the foot nearest each COP), e.g. `--plate fp1=left --plate fp2=right`.
        #[arg(long = "plate", value_name = "NAME=left|right")]
        plates: Vec<String>,
        /// Double-support distribution: smooth (default), hybrid or paper.
        #[arg(long, default_value = "smooth", value_parser = ["smooth", "hybrid", "paper"])]
        double_support: String,
        /// Write the JSON document here.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Write OpenSim-readable .sto files of the results into this folder.
        #[arg(long)]
        sto: Option<PathBuf>,
        /// Write the analysed skeleton (mass-sized cylinders, GRF arrows) as an animated .glb.
        #[arg(long)]
        glb: Option<PathBuf>,
    },
    /// Adapt the motion over a range of one parameter and analyse every adapted motion.
    Sweep {
        file: PathBuf,
        #[arg(long, value_parser = ["scale", "femur-tibia", "dof", "step-length", "style", "speed"])]
        param: String,
        /// Comma-separated values (default: the paper's eight).
        #[arg(long, value_delimiter = ',')]
        values: Option<Vec<f64>>,
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        subject: SubjectArgs,
    },
    /// Blend several trials of one subject over the normalised gait cycle and analyse the blend.
    Blend {
        files: Vec<PathBuf>,
        /// One weight per file (normalised; default equal).
        #[arg(long, value_delimiter = ',')]
        weights: Option<Vec<f64>>,
        /// Gait cycles in the blended motion.
        #[arg(long, default_value_t = 3)]
        cycles: usize,
        /// Write the blended centres as a TRC file (Y up, mm).
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        subject: SubjectArgs,
        #[arg(long)]
        json: bool,
    },
    /// Compare the dynamics of a motion adapted elsewhere with its original.
    Compare {
        original: PathBuf,
        adapted: PathBuf,
        #[arg(long)]
        mass: Option<f64>,
        #[arg(long)]
        json: bool,
    },
    /// Time the core steps on a file (or the embedded sample).
    Bench {
        file: Option<PathBuf>,
        /// Repetitions.
        #[arg(long, default_value_t = 200)]
        repeat: usize,
    },
    /// Open the desktop application (optionally on a file).
    #[cfg(feature = "gui")]
    Gui {
        file: Option<PathBuf>,
        #[command(flatten)]
        window: WindowArgs,
    },
}

/// The subject options shared by `model`, `analyze` and `sweep`.
#[derive(clap::Args, Debug, Clone)]
pub struct SubjectArgs {
    /// Body mass, kg (else the file's, else from the plates on a treadmill, else estimated).
    #[arg(long)]
    pub mass: Option<f64>,
    /// Height, m (else the file's, else estimated from segment lengths).
    #[arg(long)]
    pub height: Option<f64>,
    #[arg(long, value_parser = ["male", "female"])]
    pub sex: Option<String>,
    /// Tables of the legs' masses and inertias: de Leva 1996, or Vaughan et al. 1999's
    /// regressions on segment lengths and tape measurements (the rest stays de Leva).
    #[arg(long, value_enum, default_value_t = TablesArg::DeLeva)]
    pub tables: TablesArg,
    /// Mid-thigh circumference for `--tables vaughan`, m (else estimated).
    #[arg(long = "thigh-circumference", value_parser = parse_tape_m)]
    pub thigh_circumference_m: Option<f64>,
    /// Maximal calf circumference for `--tables vaughan`, m (else estimated).
    #[arg(long = "calf-circumference", value_parser = parse_tape_m)]
    pub calf_circumference_m: Option<f64>,
    /// Malleolus height (floor → lateral malleolus, standing) for `--tables vaughan`, m.
    #[arg(long = "malleolus-height", value_parser = parse_tape_m)]
    pub malleolus_height_m: Option<f64>,
    /// Malleolus width (across the malleoli) for `--tables vaughan`, m.
    #[arg(long = "malleolus-width", value_parser = parse_tape_m)]
    pub malleolus_width_m: Option<f64>,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TablesArg {
    DeLeva,
    Vaughan,
}

/// A tape measurement in metres: finite, above 1 cm and below 2 m (a value in centimetres or
/// millimetres is refused with a hint).
fn parse_tape_m(s: &str) -> std::result::Result<f64, String> {
    let v: f64 = s
        .parse()
        .map_err(|_| format!("'{s}' is not a length in metres"))?;
    if !v.is_finite() || v <= 0.01 {
        return Err(format!(
            "{s} m is not a tape measurement (expected metres, e.g. 0.52)"
        ));
    }
    if v >= 2.0 {
        return Err(format!(
            "{s} m is too long for a tape measurement: give metres, not cm or mm (e.g. 0.52)"
        ));
    }
    Ok(v)
}

/// Where the articular centres come from.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct CentreArgs {
    /// A marker-set JSON (default: chosen from the labels among the presets).
    #[arg(long)]
    pub markerset: Option<PathBuf>,
    /// A static trial to calibrate cluster-fixed centres (e.g. subject01_static.trc).
    #[arg(long = "static")]
    pub static_trial: Option<PathBuf>,
    /// A scaled OpenSim model (.osim): its hip centres (among its pelvis markers) and knee
    /// centres (the tibia's origin among its shank markers) replace the set's.
    #[arg(long)]
    pub osim: Option<PathBuf>,
    /// Longest gap of a needed landmark that is filled (cubic spline), s; longer interior gaps
    /// are refused.
    #[arg(long = "max-gap", default_value_t = 0.1)]
    pub max_gap_s: f64,
}

impl CentreArgs {
    pub fn apply(&self, opts: &mut crate::model::pipeline::ModelOptions) -> Result<()> {
        anyhow::ensure!(
            self.max_gap_s.is_finite() && self.max_gap_s >= 0.0,
            "--max-gap must be a duration in seconds, not {}",
            self.max_gap_s
        );
        opts.max_gap_s = self.max_gap_s;
        let read = |p: &Path| {
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))
        };
        if let Some(p) = &self.markerset {
            opts.markerset = Some(crate::model::markerset::MarkerSet::parse(
                &read(p)?,
                &p.display().to_string(),
            )?);
        }
        if let Some(p) = &self.static_trial {
            opts.static_trial = Some(open(p)?);
        }
        if let Some(p) = &self.osim {
            opts.osim = Some(
                crate::io::osim::parse(&read(p)?).with_context(|| format!("{}", p.display()))?,
            );
        }
        Ok(())
    }
}

impl SubjectArgs {
    pub fn input(&self) -> crate::model::body::SubjectInput {
        crate::model::body::SubjectInput {
            mass_kg: self.mass,
            height_m: self.height,
            sex: self.sex.as_deref().map(|s| {
                if s == "female" {
                    crate::trial::Sex::Female
                } else {
                    crate::trial::Sex::Male
                }
            }),
            plates_mass_kg: None,
            tables: match self.tables {
                TablesArg::DeLeva => crate::model::body::Tables::DeLeva,
                TablesArg::Vaughan => crate::model::body::Tables::Vaughan,
            },
            tape: crate::model::body::LegTape {
                thigh_circumference_m: self.thigh_circumference_m,
                calf_circumference_m: self.calf_circumference_m,
                malleolus_height_m: self.malleolus_height_m,
                malleolus_width_m: self.malleolus_width_m,
            },
        }
    }
}

pub fn open(path: &Path) -> Result<Trial> {
    Ok(io::open(path, &OpenOptions::default())?)
}

/// The `inspect --json` document.
pub fn inspect_json(t: &Trial) -> Value {
    let plates: Vec<Value> = t
        .force_plates
        .iter()
        .map(|p| {
            json!({
                "type": p.plate_type,
                "corners_m": p.corners_m.iter().map(|c| [c.x, c.y, c.z]).collect::<Vec<_>>(),
                "origin_m": [p.origin_m.x, p.origin_m.y, p.origin_m.z],
                "channels": p.channels.iter().map(|c| c + 1).collect::<Vec<_>>(),
            })
        })
        .collect();
    let reactions: Vec<Value> = t
        .ground_reactions
        .iter()
        .map(|g| {
            json!({
                "name": g.name,
                "side": g.side,
                "rate_hz": g.rate_hz,
                "samples": g.len(),
                "first_time_s": g.first_time_s,
            })
        })
        .collect();
    json!({
        "format": t.format.name(),
        "frames": t.frames(),
        "point_rate_hz": t.point_rate_hz,
        "first_frame_time_s": t.first_frame_time_s,
        "vertical_axis": t.vertical_axis.name(),
        "markers": t.markers.labels,
        "analog_rate_hz": t.analog.as_ref().map(|a| a.rate_hz).or_else(|| t.ground_reactions.first().map(|g| g.rate_hz)),
        "analog_channels": t.analog.as_ref().map_or(0, |a| a.labels.len()),
        "force_plates": plates,
        "ground_reactions": reactions,
        "events": t.events,
        "subject": t.subject,
        "missing_fraction": t.markers.missing_fraction(),
        "skeleton_joints": t.skeleton.as_ref().map(|s| s.joint_count()),
        "skeleton_end_sites": t.skeleton.as_ref().map(|s| s.end_sites.len()),
        "warnings": t.warnings,
    })
}

pub fn inspect_text(t: &Trial) -> String {
    let mut s = String::new();
    let dur = t.frames() as f64 / t.point_rate_hz.max(1e-9);
    s += &format!(
        "{} trial: {} frames at {} Hz ({:.3} s from {:.3} s), vertical axis {}\n",
        t.format.name().to_uppercase(),
        t.frames(),
        t.point_rate_hz,
        dur,
        t.first_frame_time_s,
        t.vertical_axis.name().to_uppercase()
    );
    s += &format!(
        "markers: {} ({:.1} % of samples missing)\n",
        t.markers.count(),
        100.0 * t.markers.missing_fraction()
    );
    if !t.markers.labels.is_empty() {
        s += &format!("  {}\n", t.markers.labels.join(" "));
    }
    if let Some(a) = &t.analog {
        s += &format!("analog: {} channels at {} Hz\n", a.labels.len(), a.rate_hz);
    }
    for (k, p) in t.force_plates.iter().enumerate() {
        let c = p.centre_m();
        s += &format!(
            "force plate {}: type {}, centre ({:.3}, {:.3}, {:.3}) m\n",
            k + 1,
            p.plate_type,
            c.x,
            c.y,
            c.z
        );
    }
    for g in &t.ground_reactions {
        let side = g
            .side
            .map_or("foot unknown".to_string(), |s| format!("{s:?}"));
        s += &format!(
            "ground reaction {}: {} samples at {} Hz, {side}\n",
            g.name,
            g.len(),
            g.rate_hz
        );
    }
    if let Some(sk) = &t.skeleton {
        s += &format!(
            "skeleton: {} joints (+{} end sites)\n",
            sk.joint_count(),
            sk.end_sites.len()
        );
    }
    s += &format!("events: {}\n", t.events.len());
    for e in &t.events {
        s += &format!(
            "  {:>8.3} s  frame {:>5}  {:?} {}\n",
            e.time_s, e.frame, e.context, e.label
        );
    }
    let sub = &t.subject;
    s += &format!(
        "subject: mass {}, height {}, sex {}\n",
        sub.mass_kg
            .map_or("unknown".into(), |m| format!("{m:.1} kg")),
        sub.height_m
            .map_or("unknown".into(), |h| format!("{h:.3} m")),
        sub.sex
            .map_or("unknown".into(), |x| format!("{x:?}").to_lowercase())
    );
    for w in &t.warnings {
        s += &format!("warning: {w}\n");
    }
    s
}

/// The `model --json` document.
pub fn model_json(m: &crate::model::pipeline::Model, with_angles: bool) -> Value {
    let b = &m.body;
    let mut doc = json!({
        "markerset": m.markerset,
        "sex": b.sex,
        "mass_kg": b.mass_kg,
        "height_m": b.height_m,
        "mass_source": b.mass_source,
        "height_source": b.height_source,
        "tables": b.tables,
        "segments": b.segments.iter().map(|s| json!({
            "name": s.name,
            "proximal": s.proximal,
            "distal": s.distal,
            "table": s.table,
            "mass_kg": s.mass_kg,
            "length_m": s.length_m,
            "com_from_proximal": s.com_from_proximal,
            "inertia_kg_m2": s.inertia_kg_m2,
            "radius_m": s.radius_m,
        })).collect::<Vec<_>>(),
        "dof": m.posture.dof,
        "joints": m.posture.reports,
        "kk_table": m.posture.kk,
        "calibrated_centres": m.calibrated,
        "gaps": m.gaps,
        "notes": b.notes,
    });
    if with_angles {
        doc["angles"] = serde_json::to_value(&m.angles).unwrap_or(Value::Null);
    }
    doc
}

/// Everything the detectors need from one trial file.
pub struct EventSources {
    pub trial: Trial,
    pub forces: Option<Trial>,
    pub input: crate::events::Input,
}

pub fn event_sources(file: &Path, grf: Option<&Path>) -> Result<EventSources> {
    let (trial, forces) = io::open_with_forces(file, grf, &OpenOptions::default())?;
    let model =
        crate::model::pipeline::build(&trial, &crate::model::pipeline::ModelOptions::default())?;
    let input = crate::events::input_from_model(&model, &trial);
    Ok(EventSources {
        trial,
        forces,
        input,
    })
}

/// Hand labels of a session file beside the trial (`NAME.EXT.locoproof.json`), if any and
/// readable.
pub fn session_labels(file: &Path) -> Option<Vec<crate::session::Label>> {
    let path = crate::session::path_beside(file)?;
    let session = crate::session::load(&path).ok()??;
    Some(session.labels)
}

/// All methods' events for one file.
pub fn all_events(
    src: &EventSources,
    file: &Path,
    support: crate::events::SupportSet,
) -> Vec<(String, crate::events::Events)> {
    use crate::events;
    let thr = events::Thresholds::default();
    let walk = src.input.walk();
    let mut out: Vec<(String, events::Events)> =
        events::detect_all(&src.input, &walk, support, |_| thr)
            .into_iter()
            .map(|(m, e)| (m.to_string(), e))
            .collect();
    if let Some(e) = events::from_trial_forces(
        &src.trial,
        src.forces.as_ref(),
        thr.force_n,
        Some(&src.input),
    ) {
        out.push(("forceplate".into(), e));
    }
    let visual =
        events::visual_reference(&session_labels(file).unwrap_or_default(), &src.trial.events);
    if let Some(v) = visual {
        out.push(("visual".into(), v));
    }
    out
}

/// The `events --json` document.
pub fn events_json(
    file: &Path,
    grf: Option<&Path>,
    method: &str,
    support: crate::events::SupportSet,
) -> Result<Value> {
    let src = event_sources(file, grf)?;
    let all = all_events(&src, file, support);
    let mut methods = serde_json::Map::new();
    for (name, e) in &all {
        if method == "all" || method == name {
            methods.insert(name.clone(), serde_json::to_value(e)?);
        }
    }
    anyhow::ensure!(
        !methods.is_empty(),
        "method '{method}' gave nothing for this file (is there GRF / labels for it?)"
    );
    let (chosen, _) = crate::events::choose(&src.input);
    Ok(json!({
        "methods": methods,
        "support": support.name(),
        "chosen": chosen,
        "walk": src.input.walk(),
    }))
}

/// Table 1 over files: per method, the score against the reference.
pub fn score_table(
    files: &[PathBuf],
    support: crate::events::SupportSet,
    reference: &str,
) -> Result<Value> {
    use crate::events::score::Score;
    let mut scores: Vec<(String, Score)> = crate::events::METHODS
        .iter()
        .map(|m| (m.to_string(), Score::default()))
        .collect();
    let mut fitted: Vec<(&str, Vec<f64>, Vec<f64>)> =
        vec![("speed", vec![], vec![]), ("height", vec![], vec![])];
    for f in files {
        let src = event_sources(f, None)?;
        let all = all_events(&src, f, support);
        let Some((_, refe)) = all.iter().find(|(n, _)| n == reference) else {
            anyhow::bail!("{}: no {reference} reference events", f.display());
        };
        for (name, s) in scores.iter_mut() {
            if let Some((_, det)) = all.iter().find(|(n, _)| n == name) {
                s.add(refe, det, src.trial.point_rate_hz);
            }
        }
        for (m, hs, to) in fitted.iter_mut() {
            if let Some((a, b)) = crate::events::score::fit_thresholds(&src.input, refe, m, support)
            {
                hs.push(a);
                to.push(b);
            }
        }
    }
    let rows: Vec<Value> = scores
        .iter()
        .map(|(n, s)| {
            let mut v = serde_json::to_value(s).unwrap_or(Value::Null);
            v["method"] = json!(n);
            if let Some((_, hs, to)) = fitted.iter().find(|(m, _, _)| m == n) {
                v["fitted_thresholds"] = json!({"heel_strike": hs, "toe_off": to});
                v["sd_norm"] = json!(crate::events::score::normalised_sd(&[
                    hs.clone(),
                    to.clone()
                ]));
            }
            v
        })
        .collect();
    Ok(
        json!({"reference": reference, "support": support.name(), "trials": files.len(), "methods": rows}),
    )
}

pub fn score_text(t: &Value) -> String {
    let mut s = format!(
        "reference {}, support {}, {} trial(s)\n{:<10} {:>8} {:>9} {:>10} {:>8} {:>8} {:>8} {:>8} {:>9}\n",
        t["reference"], t["support"], t["trials"], "method", "contacts", "failures", "error(fr)", "err(ms)", "S.D.", "HS(ms)", "TO(ms)", "S.D.norm"
    );
    for r in t["methods"].as_array().into_iter().flatten() {
        let f = |k: &str| r[k].as_f64().map_or("-".to_string(), |v| format!("{v:.1}"));
        s += &format!(
            "{:<10} {:>8} {:>9} {:>10} {:>8} {:>8} {:>8} {:>8} {:>9}\n",
            r["method"].as_str().unwrap_or(""),
            r["contacts"],
            r["failures"],
            f("mean_abs_error_frames"),
            f("mean_abs_error_ms"),
            f("sd_frames"),
            f("heel_strike_mae_ms"),
            f("toe_off_mae_ms"),
            r["sd_norm"]
                .as_f64()
                .map_or("-".to_string(), |v| format!("{v:.2}"))
        );
    }
    s
}

fn v3(v: &[glam::DVec3]) -> Vec<[f64; 3]> {
    v.iter().map(|p| [p.x, p.y, p.z]).collect()
}

/// Joint loads by name: force and moment in the lab and in the joint frame.
fn joints_json(
    joints: &[crate::dynamics::joints::JointLoad],
    frames: &crate::dynamics::joints::SegmentFrames,
) -> Value {
    let mut out = serde_json::Map::new();
    for j in joints {
        let (fj, mj) = j.in_joint_frame(frames);
        out.insert(
            j.name.clone(),
            json!({"proximal": j.proximal, "distal": j.distal,
                   "force_n": v3(&j.force_n), "moment_nm": v3(&j.moment_nm),
                   "force_joint_n": v3(&fj), "moment_joint_nm": v3(&mj)}),
        );
    }
    Value::Object(out)
}

/// Applies `NAME=left|right` plate assignments to the trial that holds the ground reactions.
pub fn assign_plates(trial: Option<&mut Trial>, specs: &[String]) -> Result<()> {
    if specs.is_empty() {
        return Ok(());
    }
    let t = trial.context("--plate: this trial has no force plates or ground reactions")?;
    for spec in specs {
        let (name, side) = spec
            .split_once('=')
            .with_context(|| format!("--plate {spec}: expected NAME=left or NAME=right"))?;
        let side = match side.trim() {
            "left" | "l" => crate::trial::Side::Left,
            "right" | "r" => crate::trial::Side::Right,
            other => anyhow::bail!("--plate {spec}: '{other}' is not left or right"),
        };
        let names: Vec<String> = t.ground_reactions.iter().map(|g| g.name.clone()).collect();
        let g = t
            .ground_reactions
            .iter_mut()
            .find(|g| g.name == name.trim())
            .with_context(|| {
                format!(
                    "--plate {spec}: no series '{name}' (this trial has {})",
                    names.join(", ")
                )
            })?;
        g.side = Some(side);
    }
    Ok(())
}

/// The `analyze --json` document.
pub fn analysis_json(a: &crate::dynamics::analysis::Analysis) -> Value {
    let sag =
        |s: &crate::dynamics::Sagittal| json!({"hip": s.hip, "knee": s.knee, "ankle": s.ankle});
    let mut doc = json!({
        "rate_hz": a.rate_hz,
        "time_s": a.time_s,
        "body_weight_n": a.body_weight_n,
        "mass_kg": a.model.body.mass_kg,
        "mass_source": a.model.body.mass_source,
        "events": {"method": a.events_method, "left": a.events.left, "right": a.events.right},
        "grf": {"estimated": {"left": v3(&a.estimate.left_n), "right": v3(&a.estimate.right_n),
                               "double_support": a.estimate.double_support,
                               "unbalanced_moment_nm": a.estimate.unbalanced_moment_nm}},
        "moments": {"estimated": {"left": sag(&a.moments_estimated.0), "right": sag(&a.moments_estimated.1)}},
        "validation": {
            "rmse_n": a.validation.rmse.as_ref().map(|r| json!({"left": r.left_n, "right": r.right_n, "double_support": r.double_support_n})),
            "rmse_bw": a.validation.rmse.as_ref().map(|r| json!({"left": r.left_bw, "right": r.right_bw})),
            "components": ["vertical", "fore_aft", "lateral"],
            "checks": a.validation.checks,
            "verdict": a.validation.verdict,
            "reasons": a.validation.reasons,
        },
    });
    if let Some(m) = &a.measured {
        doc["grf"]["measured"] = json!({"left": v3(&m.left), "right": v3(&m.right)});
    }
    let frames = crate::dynamics::joints::SegmentFrames::new(&a.model, a.up);
    doc["joints"] = json!({"frame": "lab; *_joint: the proximal segment's x anterior, y proximal, z right",
                           "estimated": joints_json(&a.joints_estimated, &frames)});
    if let Some(j) = &a.joints_measured {
        doc["joints"]["measured"] = joints_json(j, &frames);
    }
    if let Some((l, r)) = &a.moments_measured {
        doc["moments"]["measured"] = json!({"left": sag(l), "right": sag(r)});
        doc["residuals"] =
            json!({"force_n": v3(&a.residual_force_n), "moment_nm": v3(&a.residual_moment_nm)});
    }
    doc
}

pub fn analysis_text(a: &crate::dynamics::analysis::Analysis) -> String {
    let b = &a.model.body;
    let mut s = format!(
        "mass {:.1} kg ({:?}), body weight {:.0} N, events by {}, {} frames at {} Hz\n",
        b.mass_kg,
        b.mass_source,
        a.body_weight_n,
        a.events_method,
        a.time_s.len(),
        a.rate_hz
    );
    if let Some(r) = &a.validation.rmse {
        s += &format!(
            "GRF RMS error vs plates (vertical, fore-aft, lateral), % BW: left {:.1} {:.1} {:.1}, right {:.1} {:.1} {:.1} ({} frames)\n",
            r.left_bw[0] * 100.0,
            r.left_bw[1] * 100.0,
            r.left_bw[2] * 100.0,
            r.right_bw[0] * 100.0,
            r.right_bw[1] * 100.0,
            r.right_bw[2] * 100.0,
            r.frames
        );
    }
    if let Some(m) = &a.measured {
        // Every double-support method side by side, and their double-support frames alone.
        let trim = (0.2 * a.rate_hz).round() as usize;
        let n = a.time_s.len();
        let range = trim.min(n)..n.saturating_sub(trim).max(trim.min(n));
        s += "double-support methods, RMS % BW (vertical, fore-aft, lateral) left | right | double-support frames:\n";
        for (method, e) in &a.methods {
            let r = crate::dynamics::analysis::rmse(
                e,
                m,
                range.clone(),
                a.up,
                a.progression,
                &a.right,
                a.body_weight_n,
            );
            let pc = |v: [f64; 3]| {
                format!(
                    "{:.1} {:.1} {:.1}",
                    v[0] * 100.0,
                    v[1] * 100.0,
                    v[2] * 100.0
                )
            };
            let ds = r.double_support_n.map(|v| v / a.body_weight_n);
            s += &format!(
                "  {:<7}{} {} | {} | {}\n",
                format!("{method:?}").to_lowercase(),
                if *method == a.double_support {
                    "*"
                } else {
                    " "
                },
                pc(r.left_bw),
                pc(r.right_bw),
                pc(ds)
            );
        }
    }
    for note in &b.notes {
        s += &format!("note: {note}\n");
    }
    for c in &a.validation.checks {
        s += &format!(
            "  [{}] {}: {}\n",
            if c.passed { "ok" } else { "FAIL" },
            c.name,
            c.detail
        );
    }
    s += &format!("verdict: {}\n", a.validation.verdict);
    s
}

/// An OpenSim storage file (version 1 header, tab-separated).
pub fn sto_text(name: &str, labels: &[String], time_s: &[f64], columns: &[Vec<f64>]) -> String {
    let mut s = format!(
        "{name}\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader\ntime",
        time_s.len(),
        labels.len() + 1
    );
    for l in labels {
        s += "\t";
        s += l;
    }
    s += "\n";
    for (i, t) in time_s.iter().enumerate() {
        s += &format!("{t:.8}");
        for c in columns {
            let v = c[i];
            s += &format!(
                "\t{}",
                if v.is_finite() {
                    format!("{v:.8}")
                } else {
                    "NaN".into()
                }
            );
        }
        s += "\n";
    }
    s
}

/// `analyze --sto DIR`: estimated GRF in OpenSim's ExternalLoads layout (right `ground_*`,
/// left `1_ground_*`), measured-GRF and estimated-GRF sagittal moments, residuals.
pub fn write_sto_files(a: &crate::dynamics::analysis::Analysis, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut labels = Vec::new();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for (prefix, f, p) in [
        ("", &a.estimate.right_n, &a.estimate.right_cop_m),
        ("1_", &a.estimate.left_n, &a.estimate.left_cop_m),
    ] {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            labels.push(format!("{prefix}ground_force_v{axis}"));
            cols.push(f.iter().map(|v| v[k]).collect());
        }
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            labels.push(format!("{prefix}ground_force_p{axis}"));
            cols.push(
                p.iter()
                    .map(|v| if v.is_finite() { v[k] } else { 0.0 })
                    .collect(),
            );
        }
        for axis in ["x", "y", "z"] {
            labels.push(format!("{prefix}ground_torque_{axis}"));
            cols.push(vec![0.0; a.time_s.len()]);
        }
    }
    write_atomic(
        &dir.join("grf_estimated.sto"),
        sto_text("grf_estimated", &labels, &a.time_s, &cols).as_bytes(),
    )?;
    let mut labels = Vec::new();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    let mut add = |src: &str, l: &crate::dynamics::Sagittal, r: &crate::dynamics::Sagittal| {
        for (side, m) in [("r", r), ("l", l)] {
            for (j, v) in [
                ("hip_extension", &m.hip),
                ("knee_extension", &m.knee),
                ("ankle_plantarflexion", &m.ankle),
            ] {
                labels.push(format!("{j}_{side}_moment_{src}"));
                cols.push(v.clone());
            }
        }
    };
    add(
        "estimated_grf",
        &a.moments_estimated.0,
        &a.moments_estimated.1,
    );
    if let Some((l, r)) = &a.moments_measured {
        add("measured_grf", l, r);
    }
    write_atomic(
        &dir.join("moments.sto"),
        sto_text("sagittal_moments", &labels, &a.time_s, &cols).as_bytes(),
    )?;
    if !a.residual_force_n.is_empty() {
        let mut labels = Vec::new();
        let mut cols = Vec::new();
        for (what, v) in [
            ("force", &a.residual_force_n),
            ("moment", &a.residual_moment_nm),
        ] {
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                labels.push(format!("residual_{what}_{axis}"));
                cols.push(v.iter().map(|p| p[k]).collect());
            }
        }
        write_atomic(
            &dir.join("residuals.sto"),
            sto_text("residuals", &labels, &a.time_s, &cols).as_bytes(),
        )?;
    }
    // Every joint's load, named as OpenSim's JointReaction names its columns.
    for (what, joints) in [
        ("estimated_grf", Some(&a.joints_estimated)),
        ("measured_grf", a.joints_measured.as_ref()),
    ] {
        let Some(joints) = joints else { continue };
        let frames = crate::dynamics::joints::SegmentFrames::new(&a.model, a.up);
        let mut labels = Vec::new();
        let mut cols: Vec<Vec<f64>> = Vec::new();
        for j in joints {
            let (fj, mj) = j.in_joint_frame(&frames);
            for (frame, f, m) in [
                ("ground", &j.force_n, &j.moment_nm),
                (j.proximal.as_str(), &fj, &mj),
            ] {
                for (q, v) in [("f", f), ("m", m)] {
                    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                        labels.push(format!("{}_on_{}_in_{frame}_{q}{axis}", j.name, j.distal));
                        cols.push(v.iter().map(|p| p[k]).collect());
                    }
                }
            }
        }
        write_atomic(
            &dir.join(format!("joint_loads_{what}.sto")),
            sto_text("joint_loads", &labels, &a.time_s, &cols).as_bytes(),
        )?;
    }
    Ok(())
}

/// `sweep --out DIR`: sweep.json, grf.csv, grf.svg/png, rmse.svg/png.
pub fn write_sweep(
    dir: &Path,
    p: crate::adapt::Param,
    original: &crate::dynamics::analysis::Analysis,
    rows: &[crate::adapt::SweepValue],
) -> Result<()> {
    use crate::plot::{line_chart, Series};
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut doc = json!({
        "param": p.name(),
        "original": {"mass_kg": original.model.body.mass_kg, "verdict": original.validation.verdict},
        "values": rows,
    });
    if p == crate::adapt::Param::Scale && rows.len() >= 2 {
        let x: Vec<f64> = rows.iter().map(|r| r.value).collect();
        let y: Vec<f64> = rows.iter().map(|r| r.grf_scale).collect();
        let (a, b, r2) = crate::adapt::line_fit(&x, &y);
        doc["scale_fit"] = json!({"grf_scale_per_morphology_scale": a, "intercept": b, "r2": r2,
            "note": "GRF scale factor k (F_adapted ≈ k·F_original, least squares) against morphology scale; a quadratic law is expected when mass ∝ scale²"});
    }
    write_atomic(
        &dir.join("sweep.json"),
        serde_json::to_string_pretty(&doc)?.as_bytes(),
    )?;
    let n = rows.first().map_or(0, |r| r.vertical_left_n.len());
    let mut csv = String::from("cycle");
    for r in rows {
        csv += &format!(",left_vertical_n_{0},right_vertical_n_{0}", r.value);
    }
    csv += "\n";
    for i in 0..n {
        csv += &format!("{}", i as f64 / (n - 1).max(1) as f64);
        for r in rows {
            csv += &format!(",{},{}", r.vertical_left_n[i], r.vertical_right_n[i]);
        }
        csv += "\n";
    }
    write_atomic(&dir.join("grf.csv"), csv.as_bytes())?;
    let series: Vec<Series> = rows
        .iter()
        .map(|r| Series {
            name: format!("{} = {}", p.name(), r.value),
            points: r
                .vertical_left_n
                .iter()
                .enumerate()
                .map(|(i, v)| (i as f64 / (n - 1).max(1) as f64, *v))
                .collect(),
        })
        .collect();
    line_chart(
        &dir.join("grf"),
        &format!("Estimated vertical GRF, left foot, per {}", p.name()),
        "normalised time",
        "N",
        &series,
        false,
    )?;
    let comp = ["vertical", "fore-aft", "lateral"];
    let series: Vec<Series> = (0..3)
        .map(|k| Series {
            name: comp[k].to_string(),
            points: rows.iter().map(|r| (r.value, r.rmse_n[k])).collect(),
        })
        .collect();
    line_chart(
        &dir.join("rmse"),
        &format!("RMS difference from the original GRF against {}", p.name()),
        p.name(),
        "N",
        &series,
        true,
    )?;
    Ok(())
}

/// `compare ORIGINAL ADAPTED`: both analysed, the adapted one's GRF against the original's
/// over the normalised time (figures 6b–11b), the GRF scale factor, the limb-COG distance and
/// the body-mass change equivalent to the largest vertical difference (§6.2.3).
pub fn compare_files(original: &Path, adapted: &Path, mass: Option<f64>) -> Result<Value> {
    let mut opts = crate::dynamics::analysis::AnalysisOptions::default();
    opts.model.subject.mass_kg = mass;
    let (to, fo) = io::open_with_forces(original, None, &OpenOptions::default())?;
    let (ta, fa) = io::open_with_forces(adapted, None, &OpenOptions::default())?;
    let a = crate::dynamics::analysis::analyze(&to, fo.as_ref(), &opts)?;
    let b = crate::dynamics::analysis::analyze(&ta, fa.as_ref(), &opts)?;
    let c = crate::adapt::compare(&a, &b, f64::NAN, 0);
    // The body-mass change equivalent to the largest vertical GRF difference (§6.2.3).
    let max_diff = c
        .vertical_left_n
        .iter()
        .chain(&c.vertical_right_n)
        .zip(
            a.estimate
                .left_n
                .iter()
                .chain(&a.estimate.right_n)
                .map(|f| f.dot(a.up)),
        )
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let doc = json!({
        "original": {"file": original, "mass_kg": a.model.body.mass_kg, "verdict": a.validation.verdict},
        "adapted": {"file": adapted, "mass_kg": b.model.body.mass_kg, "verdict": b.validation.verdict, "reasons": b.validation.reasons},
        "rmse_n": c.rmse_n,
        "components": ["vertical", "fore_aft", "lateral"],
        "grf_scale": c.grf_scale,
        "peak_vertical_grf_n": {"original": a.peak_vertical_grf_n(), "adapted": c.peak_vertical_grf_n},
        "limb_cog_distance_m": c.limb_cog_distance_m,
        "largest_vertical_difference_n": max_diff,
        "equivalent_mass_change_kg": max_diff / crate::dynamics::GRAVITY_M_S2,
    });
    Ok(doc)
}

/// Walking speed over the analysis: the pelvis's horizontal travel per second (0 on a
/// treadmill).
fn pelvis_speed(a: &crate::dynamics::analysis::Analysis) -> f64 {
    let Some(m) = a.model.centres.trajectory("mid_hip") else {
        return f64::NAN;
    };
    let ok: Vec<(usize, glam::DVec3)> = m
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, p)| p.is_finite())
        .collect();
    match (ok.first(), ok.last()) {
        (Some((i, p)), Some((j, q))) if j > i => {
            let d = *q - *p;
            (d - a.up * d.dot(a.up)).length() / ((j - i) as f64 / a.rate_hz)
        }
        _ => f64::NAN,
    }
}

/// The `blend` command: analyse each trial, blend them, analyse the blend.
pub fn blend_files(
    files: &[PathBuf],
    weights: Option<&[f64]>,
    cycles: usize,
    out: Option<&Path>,
    subject: &SubjectArgs,
) -> Result<Value> {
    anyhow::ensure!(!files.is_empty(), "blend needs at least one trial");
    let mut opts = crate::dynamics::analysis::AnalysisOptions::default();
    opts.model.subject = subject.input();
    let mut trials = Vec::new();
    let mut analyses = Vec::new();
    for f in files {
        let (t, forces) = io::open_with_forces(f, None, &OpenOptions::default())?;
        let a = crate::dynamics::analysis::analyze(&t, forces.as_ref(), &opts)
            .with_context(|| format!("{}", f.display()))?;
        trials.push(t);
        analyses.push(a);
    }
    let inputs: Vec<crate::adapt::blend::BlendInput> = trials
        .iter()
        .zip(&analyses)
        .map(|(t, a)| crate::adapt::blend::BlendInput {
            trial: t,
            model: &a.model,
            events: &a.events,
        })
        .collect();
    let equal = vec![1.0; files.len()];
    let b = crate::adapt::blend::blend(&inputs, weights.unwrap_or(&equal), cycles)?;
    // The same subject: the first trial's mass unless one is given.
    let mut bopts = opts.clone();
    bopts.model.subject.mass_kg = Some(subject.mass.unwrap_or(analyses[0].model.body.mass_kg));
    let a = crate::adapt::blend::analyze_blend(&b, &bopts)?;
    if let Some(p) = out {
        write_atomic(p, crate::io::trc::write(&b.trial).as_bytes())?;
    }
    let trials_doc: Vec<Value> = files
        .iter()
        .zip(&analyses)
        .zip(&b.cycles)
        .map(|((f, x), c)| {
            json!({"file": f, "cycle_s": c[1] - c[0], "cycle_start_s": c[0], "speed_m_s": pelvis_speed(x),
                   "peak_vertical_grf_n": x.peak_vertical_grf_n(), "verdict": x.validation.verdict, "mass_kg": x.model.body.mass_kg})
        })
        .collect();
    Ok(json!({
        "weights": b.weights,
        "cycles": cycles,
        "cycle_s": b.cycle_s,
        "speed_m_s": pelvis_speed(&a),
        "mass_kg": a.model.body.mass_kg,
        "peak_vertical_grf_n": a.peak_vertical_grf_n(),
        "verdict": a.validation.verdict,
        "reasons": a.validation.reasons,
        "trials": trials_doc,
        "out": out,
    }))
}

/// Writes the `forces` CSV.
pub fn write_forces_csv(t: &Trial, out: &mut dyn Write) -> Result<()> {
    let g = &t.ground_reactions;
    anyhow::ensure!(
        !g.is_empty(),
        "the file has no force plates or ground reaction columns"
    );
    let n = g.iter().map(|r| r.len()).max().unwrap_or(0);
    let mut header = String::from("time_s");
    for k in 1..=g.len() {
        header += &format!(
            ",fp{k}_fx_n,fp{k}_fy_n,fp{k}_fz_n,fp{k}_cop_x_m,fp{k}_cop_y_m,fp{k}_cop_z_m,fp{k}_free_moment_nm"
        );
    }
    writeln!(out, "{header}")?;
    let num = |v: f64| {
        if v.is_finite() {
            format!("{v}")
        } else {
            String::new()
        }
    };
    let mut line = String::new();
    for i in 0..n {
        line.clear();
        line += &format!("{}", g[0].time_s(i));
        for r in g {
            if i < r.len() {
                let f = r.force_n[i];
                let c = r.cop_m[i];
                line += &format!(
                    ",{},{},{},{},{},{},{}",
                    num(f.x),
                    num(f.y),
                    num(f.z),
                    num(c.x),
                    num(c.y),
                    num(c.z),
                    num(r.free_moment_nm[i])
                );
            } else {
                line += ",,,,,,,";
            }
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically: a temporary file beside it, then a rename, so that a
/// failure never leaves a half-written file or destroys the previous one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().context("output path has no file name")?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| -> Result<()> {
        let mut f = std::fs::File::create(&tmp)
            .with_context(|| format!("cannot create {}", tmp.display()))?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
            .with_context(|| format!("cannot replace {}", path.display()))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Runs a non-GUI command. Returns `Ok(false)` when the command is the GUI (left to main).
pub fn run(cmd: &Command) -> Result<bool> {
    match cmd {
        Command::Inspect { file, json } => {
            let t = open(file)?;
            if *json {
                println!("{}", serde_json::to_string_pretty(&inspect_json(&t))?);
            } else {
                print!("{}", inspect_text(&t));
            }
        }
        Command::Forces {
            file,
            csv,
            baseline,
            cop_threshold_n,
        } => {
            let mut opts = OpenOptions::default();
            opts.c3d.baseline_correction = *baseline;
            opts.c3d.cop_threshold_n = *cop_threshold_n;
            let t = io::open(file, &opts)?;
            let mut buf = Vec::new();
            write_forces_csv(&t, &mut buf)?;
            write_atomic(csv, &buf)?;
            eprintln!(
                "wrote {} ({} series, {} samples)",
                csv.display(),
                t.ground_reactions.len(),
                t.ground_reactions
                    .iter()
                    .map(|g| g.len())
                    .max()
                    .unwrap_or(0)
            );
        }
        Command::Model {
            file,
            subject,
            centres,
            cutoff_hz,
            angles,
            dof,
            save_markerset,
            json,
        } => {
            let t = open(file)?;
            let mut opts = crate::model::pipeline::ModelOptions {
                dof: *dof,
                ..Default::default()
            };
            opts.subject = subject.input();
            opts.cutoff_hz = Some(*cutoff_hz);
            centres.apply(&mut opts)?;
            let m = crate::model::pipeline::build(&t, &opts)?;
            if let Some(p) = save_markerset {
                write_atomic(p, serde_json::to_string_pretty(&m.set)?.as_bytes())?;
            }
            let doc = model_json(&m, *angles);
            if *json {
                println!("{}", serde_json::to_string_pretty(&doc)?);
            } else {
                let b = &m.body;
                println!(
                    "marker set {}; {:?}, mass {:.1} kg ({:?}), height {:.3} m ({:?})",
                    m.markerset, b.sex, b.mass_kg, b.mass_source, b.height_m, b.height_source
                );
                for s in &b.segments {
                    let table = match s.table {
                        crate::model::body::SegmentTable::DeLeva1996 => "de Leva",
                        crate::model::body::SegmentTable::Vaughan1999 => "Vaughan",
                    };
                    println!(
                        "  {:<12} {:>6.2} kg  {:>6.3} m  COM {:.3}  radius {:.3} m  ({table})",
                        s.name, s.mass_kg, s.length_m, s.com_from_proximal, s.radius_m
                    );
                }
                for n in &b.notes {
                    println!("note: {n}");
                }
            }
        }
        Command::Events {
            files,
            method,
            support,
            grf,
            score,
            reference,
            json,
        } => {
            anyhow::ensure!(!files.is_empty(), "give at least one trial file");
            let support =
                crate::events::SupportSet::parse(support).context("unknown support set")?;
            if *score {
                let table = score_table(files, support, reference)?;
                if *json {
                    println!("{}", serde_json::to_string_pretty(&table)?);
                } else {
                    print!("{}", score_text(&table));
                }
            } else {
                anyhow::ensure!(files.len() == 1, "without --score, give one file");
                let doc = events_json(&files[0], grf.as_deref(), method, support)?;
                if *json {
                    println!("{}", serde_json::to_string_pretty(&doc)?);
                } else {
                    for (name, ev) in doc["methods"].as_object().into_iter().flatten() {
                        println!("{name}:");
                        for side in ["left", "right"] {
                            let f = |k: &str| {
                                ev[side][k].as_array().map_or(String::new(), |a| {
                                    a.iter()
                                        .filter_map(Value::as_f64)
                                        .map(|t| format!("{t:.3}"))
                                        .collect::<Vec<_>>()
                                        .join(" ")
                                })
                            };
                            println!(
                                "  {side:<5} heel strike {}\n        toe off     {}",
                                f("heel_strike"),
                                f("toe_off")
                            );
                        }
                    }
                    println!("support {}, chosen {}", doc["support"], doc["chosen"]);
                }
            }
        }
        Command::Analyze {
            file,
            grf,
            subject,
            centres,
            events,
            plates,
            double_support,
            json,
            sto,
            glb,
        } => {
            let (mut t, mut forces) =
                io::open_with_forces(file, grf.as_deref(), &OpenOptions::default())?;
            let target = if t.ground_reactions.is_empty() {
                forces.as_mut()
            } else {
                Some(&mut t)
            };
            assign_plates(target, plates)?;
            let mut opts = crate::dynamics::analysis::AnalysisOptions::default();
            opts.model.subject = subject.input();
            centres.apply(&mut opts.model)?;
            opts.events = events.clone();
            opts.double_support = crate::dynamics::DoubleSupport::parse(double_support)
                .context("unknown double-support method")?;
            let a = crate::dynamics::analysis::analyze(&t, forces.as_ref(), &opts)?;
            let doc = analysis_json(&a);
            if let Some(p) = json {
                write_atomic(p, serde_json::to_string_pretty(&doc)?.as_bytes())?;
            }
            if let Some(dir) = sto {
                write_sto_files(&a, dir)?;
            }
            if let Some(p) = glb {
                let scene = crate::io::gltf::scene_of(&a, t.vertical_axis, t.first_frame_time_s);
                write_atomic(p, &crate::io::gltf::write_glb(&scene))?;
            }
            print!("{}", analysis_text(&a));
        }
        Command::Sweep {
            file,
            param,
            values,
            out,
            subject,
        } => {
            let p = crate::adapt::Param::parse(param).context("unknown parameter")?;
            let values = values.clone().unwrap_or_else(|| p.default_values());
            let t = open(file)?;
            let mut opts = crate::dynamics::analysis::AnalysisOptions::default();
            opts.model.subject = subject.input();
            let bar = indicatif::ProgressBar::new(values.len() as u64);
            bar.set_message(format!("sweep {param}"));
            let (original, rows) =
                crate::adapt::sweep(&t, p, &values, &opts, |k| bar.set_position(k as u64))?;
            bar.finish_and_clear();
            write_sweep(out, p, &original, &rows)?;
            for r in &rows {
                println!(
                    "{param} {:>5}: {:<9} RMS vs original (vertical, fore-aft, lateral) {:>6.1} {:>6.1} {:>6.1} N, peak vertical {:>6.0} N, mass {:.1} kg",
                    r.value, r.verdict, r.rmse_n[0], r.rmse_n[1], r.rmse_n[2], r.peak_vertical_grf_n, r.mass_kg
                );
            }
            println!("wrote {}", out.display());
        }
        Command::Compare {
            original,
            adapted,
            mass,
            json,
        } => {
            let doc = compare_files(original, adapted, *mass)?;
            if *json {
                println!("{}", serde_json::to_string_pretty(&doc)?);
            } else {
                println!(
                    "RMS difference (vertical, fore-aft, lateral): {} N; GRF scale {}; largest vertical difference {} N = {} kg of body mass; adapted: {}",
                    doc["rmse_n"], doc["grf_scale"], doc["largest_vertical_difference_n"], doc["equivalent_mass_change_kg"], doc["adapted"]["verdict"]
                );
            }
        }
        Command::Blend {
            files,
            weights,
            cycles,
            out,
            subject,
            json,
        } => {
            let doc = blend_files(files, weights.as_deref(), *cycles, out.as_deref(), subject)?;
            if *json {
                println!("{}", serde_json::to_string_pretty(&doc)?);
            } else {
                println!(
                    "blend of {} trials, weights {}: cycle {:.3} s, speed {:.2} m/s, peak vertical GRF {:.0} N, verdict: {}",
                    files.len(),
                    doc["weights"],
                    doc["cycle_s"].as_f64().unwrap_or(f64::NAN),
                    doc["speed_m_s"].as_f64().unwrap_or(f64::NAN),
                    doc["peak_vertical_grf_n"].as_f64().unwrap_or(f64::NAN),
                    doc["verdict"]
                );
                for t in doc["trials"].as_array().into_iter().flatten() {
                    println!(
                        "  {}: cycle {} s, speed {:.2} m/s, peak vertical GRF {:.0} N",
                        t["file"],
                        t["cycle_s"],
                        t["speed_m_s"].as_f64().unwrap_or(f64::NAN),
                        t["peak_vertical_grf_n"].as_f64().unwrap_or(f64::NAN)
                    );
                }
            }
        }
        Command::Bench { file, repeat } => crate::bench::run(file.as_deref(), *repeat)?,
        #[cfg(feature = "gui")]
        Command::Gui { .. } => return Ok(false),
    }
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::parse_tape_m;

    /// Tape measurements are metres; centimetres, millimetres, NaN and nonsense are refused
    /// with a message that says what to give.
    #[test]
    fn tape_measurements_are_metres() {
        assert_eq!(parse_tape_m("0.52"), Ok(0.52));
        let cm = parse_tape_m("52").unwrap_err();
        assert!(cm.contains("not cm or mm"), "{cm}");
        for bad in ["0", "-0.3", "NaN", "inf", "abc", ""] {
            let e = parse_tape_m(bad).unwrap_err();
            assert!(e.contains("metres"), "{bad}: {e}");
        }
    }
}
