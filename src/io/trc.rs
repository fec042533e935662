//! TRC reader (OpenSim / Motion Analysis marker files).
//!
//! Layout: a `PathFileType` line, a line of header keys and one of values (`DataRate`,
//! `NumFrames`, `NumMarkers`, `Units`, …), the marker labels (`Frame#`, `Time`, then one label
//! per three columns), the `X1 Y1 Z1 …` line, then one row per frame. Empty fields are missing
//! samples. TRC carries no axis information: OpenSim's convention (Y up) is assumed.

use glam::DVec3;

use crate::io::TextError;
use crate::trial::{Axis, Format, Markers, Trial};

fn length_scale(units: &str) -> Option<f64> {
    match units.trim().to_ascii_lowercase().as_str() {
        "mm" => Some(0.001),
        "cm" => Some(0.01),
        "m" => Some(1.0),
        _ => None,
    }
}

pub fn read(text: &str) -> Result<Trial, TextError> {
    let lines: Vec<&str> = text.lines().collect();
    let err = |line: usize, why: String| TextError { line, why };
    if lines.len() < 5 || !lines[0].starts_with("PathFileType") {
        return Err(err(
            1,
            "not a TRC file: the first line does not start with PathFileType".into(),
        ));
    }
    let keys: Vec<&str> = lines[1].split('\t').map(str::trim).collect();
    let values: Vec<&str> = lines[2].split('\t').map(str::trim).collect();
    let get = |k: &str| {
        keys.iter()
            .position(|x| x.eq_ignore_ascii_case(k))
            .and_then(|i| values.get(i).copied())
    };
    let rate: f64 = get("DataRate")
        .and_then(|v| v.parse().ok())
        .filter(|r: &f64| r.is_finite() && *r > 0.0)
        .ok_or_else(|| err(3, "DataRate is missing or not a positive number".into()))?;
    let n_markers: usize = get("NumMarkers")
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| err(3, "NumMarkers is missing or not a number".into()))?;
    let declared_frames: Option<usize> = get("NumFrames").and_then(|v| v.parse().ok());
    let units = get("Units").unwrap_or("mm");
    let scale = length_scale(units)
        .ok_or_else(|| err(3, format!("unknown Units '{units}' (mm, cm or m)")))?;

    let label_fields: Vec<&str> = lines[3].split('\t').collect();
    if label_fields.len() < 2 || !label_fields[0].trim().starts_with("Frame") {
        return Err(err(
            4,
            "the marker label line does not start with Frame#".into(),
        ));
    }
    let mut labels: Vec<String> = label_fields[2..]
        .iter()
        .map(|s| s.trim())
        .filter(|s| !s.is_empty())
        .map(String::from)
        .collect();
    if labels.len() < n_markers {
        return Err(err(
            4,
            format!(
                "NumMarkers is {n_markers} but the label line names {}",
                labels.len()
            ),
        ));
    }
    labels.truncate(n_markers);

    let mut rows: Vec<(usize, &str)> = Vec::new();
    for (i, l) in lines.iter().enumerate().skip(5) {
        if !l.trim().is_empty() {
            rows.push((i + 1, l));
        }
    }
    let frames = rows.len();
    if frames == 0 {
        return Err(err(6, "no data rows".into()));
    }
    let mut trial = Trial::empty(Format::Trc);
    if let Some(d) = declared_frames {
        if d != frames {
            trial
                .warnings
                .push(format!("NumFrames says {d}, the file holds {frames} rows"));
        }
    }
    let mut markers = Markers::new(labels, frames);
    let mut first_time = None;
    for (f, (line_no, row)) in rows.iter().enumerate() {
        let fields: Vec<&str> = row.split('\t').collect();
        if fields.len() < 2 {
            return Err(err(*line_no, "a data row needs Frame# and Time".into()));
        }
        if first_time.is_none() {
            first_time = Some(fields[1].trim().parse::<f64>().map_err(|_| {
                err(
                    *line_no,
                    format!("time '{}' is not a number", fields[1].trim()),
                )
            })?);
        }
        for m in 0..n_markers {
            let mut xyz = [f64::NAN; 3];
            for (k, v) in xyz.iter_mut().enumerate() {
                let Some(s) = fields.get(2 + 3 * m + k).map(|s| s.trim()) else {
                    continue;
                };
                if s.is_empty() {
                    continue;
                }
                *v = s.parse::<f64>().map_err(|_| {
                    err(
                        *line_no,
                        format!(
                            "marker {} {}: '{s}' is not a number",
                            markers.labels[m],
                            ["X", "Y", "Z"][k]
                        ),
                    )
                })?;
            }
            let p = DVec3::from_array(xyz);
            let missing = !p.is_finite() || p == DVec3::ZERO;
            markers.set(f, m, if missing { DVec3::NAN } else { p * scale });
        }
    }
    trial.point_rate_hz = rate;
    // The time column is often rounded: snap the first time to the frame grid.
    trial.first_frame_time_s = (first_time.unwrap_or(0.0) * rate).round() / rate;
    trial.vertical_axis = Axis::Y;
    trial.markers = markers;
    Ok(trial)
}

/// Writes markers as a TRC file in millimetres with Y up (OpenSim's convention, which `read`
/// assumes): a Z-up trial is turned −90° about x ((x, y, z) → (x, z, −y)), an X-up one about z.
/// Missing samples are written as empty fields.
pub fn write(trial: &Trial) -> String {
    let m = &trial.markers;
    let to_y_up = |p: DVec3| match trial.vertical_axis {
        Axis::Y => p,
        Axis::Z => DVec3::new(p.x, p.z, -p.y),
        Axis::X => DVec3::new(-p.y, p.x, p.z),
    };
    let mut s = String::new();
    s += "PathFileType\t4\t(X/Y/Z)\tlocoproof.trc\n";
    s += "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
    s += &format!(
        "{r}\t{r}\t{n}\t{k}\tmm\t{r}\t1\t{n}\n",
        r = trial.point_rate_hz,
        n = m.frames,
        k = m.count()
    );
    s += "Frame#\tTime";
    for l in &m.labels {
        s += &format!("\t{l}\t\t");
    }
    s += "\n\t";
    for i in 1..=m.count() {
        s += &format!("\tX{i}\tY{i}\tZ{i}");
    }
    s += "\n\n";
    for f in 0..m.frames {
        s += &format!("{}\t{:.6}", f + 1, trial.frame_time_s(f));
        for k in 0..m.count() {
            let p = to_y_up(m.at(f, k)) * 1000.0;
            if p.is_finite() {
                s += &format!("\t{:.5}\t{:.5}\t{:.5}", p.x, p.y, p.z);
            } else {
                s += "\t\t\t";
            }
        }
        s += "\n";
    }
    s
}
