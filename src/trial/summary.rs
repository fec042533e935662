//! What a trial file holds, as `inspect` prints it and the window's summary shows it.

use serde_json::{json, Value};

use super::Trial;

/// The `inspect --json` document.
pub fn json(t: &Trial) -> Value {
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
