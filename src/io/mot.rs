//! OpenSim storage files (.mot, .sto): a header ending in `endheader`, a line of column labels,
//! then rows of numbers. Both the version-1 header (`nRows=`, `nColumns=`, `inDegrees=`) and the
//! older one (`datacolumns`, `datarows`, `range`) are read.
//!
//! Ground reactions are found by column names, as OpenSim's ExternalLoads does: a force
//! identifier `ID` has columns `IDx IDy IDz` (e.g. `ground_force_v`, `1_ground_force_v`), its
//! point `…_p{x,y,z}` and its torque `…torque_{x,y,z}`. The foot of each series comes from an
//! ExternalLoads XML beside the file when there is one (`applied_to_body` `calcn_r`/`calcn_l`),
//! else from the names, else it is left to the dynamics stage (which assigns by proximity).

use std::collections::HashMap;
use std::io::BufRead;

use glam::DVec3;

use crate::io::lines::LineReader;
use crate::io::TextError;
use crate::trial::{Axis, Format, GroundReaction, Markers, Side, Trial};

/// A storage file as a table.
#[derive(Clone, Debug, Default)]
pub struct Table {
    pub name: String,
    pub labels: Vec<String>,
    /// `columns[c][row]`.
    pub columns: Vec<Vec<f64>>,
    pub in_degrees: Option<bool>,
    /// Column of each label (the first one when a label repeats).
    index: HashMap<String, usize>,
}

impl Table {
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }
    pub fn column(&self, label: &str) -> Option<&[f64]> {
        let i = match self.index.get(label) {
            Some(&i) => i,
            // A table whose labels were set by hand (no index yet).
            None if self.index.len() != self.labels.len() => {
                self.labels.iter().position(|l| l == label)?
            }
            None => return None,
        };
        self.columns.get(i).map(Vec::as_slice)
    }
    pub fn time(&self) -> Option<&[f64]> {
        self.column("time").or_else(|| self.column("Time"))
    }
}

/// Parses a storage file from its text.
pub fn read_table(text: &str) -> Result<Table, TextError> {
    read_table_from(text.as_bytes())
}

/// Parses a storage file from a stream, one line at a time.
pub fn read_table_from(r: impl BufRead) -> Result<Table, TextError> {
    let err = |line: usize, why: String| TextError { line, why };
    let mut lines = LineReader::new(r);
    let mut table = Table::default();
    let mut found_end = false;
    while let Some((line, l)) = lines.next_line()? {
        let t = l.trim();
        if line == 1 {
            table.name = t.trim_start_matches("name").trim().to_string();
        }
        if t.eq_ignore_ascii_case("endheader") {
            found_end = true;
            break;
        }
        if let Some(v) = t.strip_prefix("inDegrees=") {
            table.in_degrees = Some(v.trim().eq_ignore_ascii_case("yes"));
        }
    }
    if !found_end {
        return Err(err(
            1,
            "no 'endheader' line: not an OpenSim .mot/.sto file".into(),
        ));
    }
    let (label_line, labels) = loop {
        match lines.next_line()? {
            Some((_, l)) if l.trim().is_empty() => continue,
            Some((line, l)) => {
                break (
                    line,
                    l.split('\t')
                        .map(|s| s.trim().to_string())
                        .filter(|s| !s.is_empty())
                        .collect::<Vec<_>>(),
                )
            }
            None => return Err(err(0, "no column labels after endheader".into())),
        }
    };
    if labels.is_empty() {
        return Err(err(label_line, "empty column label line".into()));
    }
    table.columns = vec![Vec::new(); labels.len()];
    while let Some((line, l)) = lines.next_line()? {
        if l.trim().is_empty() {
            continue;
        }
        let mut n = 0;
        for s in l.split_whitespace() {
            if let Some(col) = table.columns.get_mut(n) {
                let v: f64 = s.parse().map_err(|_| {
                    err(line, format!("column {}: '{s}' is not a number", labels[n]))
                })?;
                col.push(v);
            }
            n += 1;
        }
        if n != labels.len() {
            return Err(err(
                line,
                format!("{n} values, but there are {} columns", labels.len()),
            ));
        }
    }
    for (i, l) in labels.iter().enumerate() {
        table.index.entry(l.clone()).or_insert(i);
    }
    table.labels = labels;
    if table.rows() == 0 {
        return Err(err(label_line + 1, "no data rows".into()));
    }
    Ok(table)
}

/// Rate from the time column (uniform sampling is required).
pub fn rate_hz(table: &Table) -> Result<f64, TextError> {
    let t = table.time().ok_or_else(|| TextError {
        line: 0,
        why: "no 'time' column".into(),
    })?;
    if t.len() < 2 {
        return Err(TextError {
            line: 0,
            why: "fewer than two rows: no rate".into(),
        });
    }
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(TextError {
            line: 0,
            why: "time does not increase".into(),
        });
    }
    Ok(crate::io::snap_rate_hz(1.0 / dt))
}

/// A force identifier → foot mapping read from an OpenSim ExternalLoads XML.
pub fn external_loads_sides(xml: &str) -> Vec<(String, Side)> {
    let mut out = Vec::new();
    for block in xml.split("<ExternalForce").skip(1) {
        let tag = |name: &str| {
            let open = format!("<{name}>");
            let close = format!("</{name}>");
            let a = block.find(&open)? + open.len();
            let b = block[a..].find(&close)? + a;
            Some(block[a..b].trim().to_string())
        };
        let (Some(id), Some(body)) = (tag("force_identifier"), tag("applied_to_body")) else {
            continue;
        };
        let side = if body.ends_with("_r") || body.contains("right") {
            Side::Right
        } else if body.ends_with("_l") || body.contains("left") {
            Side::Left
        } else {
            continue;
        };
        out.push((id, side));
    }
    out
}

fn side_from_name(id: &str) -> Option<Side> {
    let t = id.to_ascii_lowercase();
    if t.contains("right") || t.starts_with("r_") || t.contains("_r_") {
        Some(Side::Right)
    } else if t.contains("left") || t.starts_with("l_") || t.contains("_l_") {
        Some(Side::Left)
    } else {
        None
    }
}

/// Ground reactions in a table, by column names. COP is NaN where the vertical force
/// (along `up`) is at or below `cop_threshold_n`.
pub fn ground_reactions(
    table: &Table,
    up: DVec3,
    sides: &[(String, Side)],
    cop_threshold_n: f64,
) -> Result<Vec<GroundReaction>, TextError> {
    let rate = rate_hz(table)?;
    let t0 = table.time().map_or(0.0, |t| t[0]);
    let mut side_of: HashMap<&str, Side> = HashMap::new();
    for (id, side) in sides {
        side_of.entry(id.as_str()).or_insert(*side);
    }
    let mut out = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for label in &table.labels {
        let Some(id) = label.strip_suffix('x') else {
            continue;
        };
        // A repeated label names the same series (its first column).
        if !id.ends_with("force_v") || !seen.insert(id) {
            continue;
        }
        let col = |name: String| table.column(&name);
        let (Some(fx), Some(fy), Some(fz)) = (
            col(format!("{id}x")),
            col(format!("{id}y")),
            col(format!("{id}z")),
        ) else {
            continue;
        };
        let pid = format!("{}p", &id[..id.len() - 1]);
        let tid = id.replace("force_v", "torque_");
        let p = [
            col(format!("{pid}x")),
            col(format!("{pid}y")),
            col(format!("{pid}z")),
        ];
        let tq = [
            col(format!("{tid}x")),
            col(format!("{tid}y")),
            col(format!("{tid}z")),
        ];
        let n = fx.len();
        let mut force_n = Vec::with_capacity(n);
        let mut cop_m = Vec::with_capacity(n);
        let mut free_moment_nm = Vec::with_capacity(n);
        for i in 0..n {
            let f = DVec3::new(fx[i], fy[i], fz[i]);
            force_n.push(f);
            let loaded = f.dot(up) > cop_threshold_n;
            let cop = match p {
                [Some(x), Some(y), Some(z)] if loaded => DVec3::new(x[i], y[i], z[i]),
                _ => DVec3::NAN,
            };
            cop_m.push(cop);
            let tz = match tq {
                [Some(x), Some(y), Some(z)] if loaded => DVec3::new(x[i], y[i], z[i]).dot(up),
                _ => f64::NAN,
            };
            free_moment_nm.push(tz);
        }
        let side = side_of.get(id).copied().or_else(|| side_from_name(id));
        out.push(GroundReaction {
            name: id
                .trim_end_matches("_force_v")
                .trim_end_matches("force_v")
                .to_string(),
            side,
            rate_hz: rate,
            first_time_s: t0,
            force_n,
            cop_m,
            free_moment_nm,
        });
    }
    Ok(out)
}

/// Reads a .mot/.sto as a trial: its ground reactions (if any), Y up as in OpenSim.
pub fn read(
    text: &str,
    sides: &[(String, Side)],
    cop_threshold_n: f64,
    format: Format,
) -> Result<Trial, TextError> {
    read_from(text.as_bytes(), sides, cop_threshold_n, format)
}

/// [`read`] from a stream.
pub fn read_from(
    r: impl BufRead,
    sides: &[(String, Side)],
    cop_threshold_n: f64,
    format: Format,
) -> Result<Trial, TextError> {
    let table = read_table_from(r)?;
    let mut trial = Trial::empty(format);
    trial.vertical_axis = Axis::Y;
    trial.point_rate_hz = rate_hz(&table)?;
    trial.first_frame_time_s = table.time().map_or(0.0, |t| t[0]);
    trial.markers = Markers::new(Vec::new(), table.rows());
    trial.ground_reactions = ground_reactions(&table, Axis::Y.unit(), sides, cop_threshold_n)?;
    Ok(trial)
}
