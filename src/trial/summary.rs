//! What a trial file holds, as `inspect` prints it and the window's summary shows it.

use serde::Serialize;

use super::{Event, Side, Subject, Trial};

/// The `inspect --json` document: what the trial holds, borrowed from it.
#[derive(Debug, Serialize)]
pub struct Summary<'a> {
    pub format: &'static str,
    pub frames: usize,
    pub point_rate_hz: f64,
    pub first_frame_time_s: f64,
    pub vertical_axis: &'static str,
    pub markers: &'a [String],
    /// The analog rate, else the first ground reaction's.
    pub analog_rate_hz: Option<f64>,
    pub analog_channels: usize,
    pub force_plates: Vec<PlateSummary>,
    pub ground_reactions: Vec<ReactionSummary<'a>>,
    pub events: &'a [Event],
    pub subject: &'a Subject,
    pub missing_fraction: f64,
    pub skeleton_joints: Option<usize>,
    pub skeleton_end_sites: Option<usize>,
    pub warnings: &'a [String],
}

/// One force plate of a [`Summary`] (its channels counted from 1, as the file does).
#[derive(Debug, Serialize)]
pub struct PlateSummary {
    #[serde(rename = "type")]
    pub plate_type: u16,
    pub corners_m: Vec<[f64; 3]>,
    pub origin_m: [f64; 3],
    pub channels: Vec<usize>,
}

/// One ground-reaction series of a [`Summary`].
#[derive(Debug, Serialize)]
pub struct ReactionSummary<'a> {
    pub name: &'a str,
    pub side: Option<Side>,
    pub rate_hz: f64,
    pub samples: usize,
    pub first_time_s: f64,
}

/// The `inspect --json` document of a trial.
pub fn of(t: &Trial) -> Summary<'_> {
    let force_plates = t
        .force_plates
        .iter()
        .map(|p| PlateSummary {
            plate_type: p.plate_type,
            corners_m: p.corners_m.iter().map(|c| [c.x, c.y, c.z]).collect(),
            origin_m: [p.origin_m.x, p.origin_m.y, p.origin_m.z],
            channels: p.channels.iter().map(|c| c + 1).collect(),
        })
        .collect();
    let ground_reactions = t
        .ground_reactions
        .iter()
        .map(|g| ReactionSummary {
            name: &g.name,
            side: g.side,
            rate_hz: g.rate_hz,
            samples: g.len(),
            first_time_s: g.first_time_s,
        })
        .collect();
    Summary {
        format: t.format.name(),
        frames: t.frames(),
        point_rate_hz: t.point_rate_hz,
        first_frame_time_s: t.first_frame_time_s,
        vertical_axis: t.vertical_axis.name(),
        markers: &t.markers.labels,
        analog_rate_hz: t
            .analog
            .as_ref()
            .map(|a| a.rate_hz)
            .or_else(|| t.ground_reactions.first().map(|g| g.rate_hz)),
        analog_channels: t.analog.as_ref().map_or(0, |a| a.labels.len()),
        force_plates,
        ground_reactions,
        events: &t.events,
        subject: &t.subject,
        missing_fraction: t.markers.missing_fraction(),
        skeleton_joints: t.skeleton.as_ref().map(|s| s.joint_count()),
        skeleton_end_sites: t.skeleton.as_ref().map(|s| s.end_sites.len()),
        warnings: &t.warnings,
    }
}

/// The `inspect` text.
pub fn text(t: &Trial) -> String {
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
