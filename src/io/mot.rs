//! OpenSim storage files (.mot, .sto): a header ending in `endheader`, a line of column labels,
//! then rows of numbers. Both the version-1 header (`nRows=`, `nColumns=`, `inDegrees=`) and the
//! older one (`datacolumns`, `datarows`, `range`) are read. Rows read that are not the rows the
//! header declares (a file cut at a line boundary) are a warning on the trial.
//!
//! Ground reactions are found by column names, as OpenSim's ExternalLoads does: a force
//! identifier `ID` has columns `IDx IDy IDz`. The identifiers of an ExternalLoads XML beside
//! the file come first (with their point and torque identifiers and the foot of
//! `applied_to_body`, `calcn_r`/`calcn_l`); then the names OpenSim's examples use
//! (`ground_force_v`, `1_ground_force_v`, `ground_force_r_v`, `r_ground_force_v`: point
//! `…p{x,y,z}`, torque `…torque…_{x,y,z}`), their foot from an `r`/`l`/`right`/`left` in the
//! name, else left to the dynamics stage (which assigns contacts by proximity). Force-like
//! columns that make no reaction are an error, not a trial without reactions.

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
    /// Rows the header declares (`nRows=` or `datarows`), when it does.
    pub declared_rows: Option<usize>,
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
        if let Some(v) = t
            .strip_prefix("nRows")
            .or_else(|| t.strip_prefix("datarows"))
        {
            table.declared_rows = v.trim_start_matches([' ', '\t', '=']).trim().parse().ok();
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

impl Table {
    /// A warning when the rows read are not the rows the header declares (a file cut at a line
    /// boundary, or a header left stale).
    pub fn row_count_warning(&self) -> Option<String> {
        let declared = self.declared_rows?;
        let read = self.rows();
        (declared != read).then(|| {
            let what = if read < declared {
                "the file is truncated or its header is wrong"
            } else {
                "its header is stale"
            };
            format!(
                "the header declares {declared} rows (nRows/datarows) but {read} were read: {what}"
            )
        })
    }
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

/// One `ExternalForce` of an OpenSim ExternalLoads XML: the column stems of its force, point
/// and torque (`force_identifier` `ID` names columns `IDx IDy IDz`) and the foot it is
/// applied to.
#[derive(Clone, Debug, PartialEq)]
pub struct ExternalForce {
    pub force_id: String,
    pub point_id: Option<String>,
    pub torque_id: Option<String>,
    pub side: Option<Side>,
}

/// The `ExternalForce` elements of an OpenSim ExternalLoads XML (those with a
/// `force_identifier`).
pub fn external_loads(xml: &str) -> Vec<ExternalForce> {
    let mut out = Vec::new();
    for block in xml.split("<ExternalForce").skip(1) {
        let tag = |name: &str| {
            let open = format!("<{name}>");
            let close = format!("</{name}>");
            let a = block.find(&open)? + open.len();
            let b = block[a..].find(&close)? + a;
            Some(block[a..b].trim().to_string()).filter(|t| !t.is_empty())
        };
        let Some(force_id) = tag("force_identifier") else {
            continue;
        };
        let side = tag("applied_to_body").and_then(|body| {
            let b = body.to_ascii_lowercase();
            if b.ends_with("_r") || b.contains("right") {
                Some(Side::Right)
            } else if b.ends_with("_l") || b.contains("left") {
                Some(Side::Left)
            } else {
                None
            }
        });
        out.push(ExternalForce {
            force_id,
            point_id: tag("point_identifier"),
            torque_id: tag("torque_identifier"),
            side,
        });
    }
    out
}

fn side_from_name(id: &str) -> Option<Side> {
    let t = id.to_ascii_lowercase();
    let has = |s: &str| t.starts_with(&format!("{s}_")) || t.contains(&format!("_{s}_"));
    if t.contains("right") || has("r") {
        Some(Side::Right)
    } else if t.contains("left") || has("l") {
        Some(Side::Left)
    } else {
        None
    }
}

/// The series OpenSim's naming gives a force stem found in the labels: `…force…v` (as in
/// `ground_force_v`, `1_ground_force_v`, `ground_force_r_v`, `r_ground_force_v`), its point
/// `…force…p` and its torque with `force` → `torque` and the final `v` dropped
/// (`ground_torque_r_`).
fn by_name(force_id: &str) -> Option<ExternalForce> {
    let lower = force_id.to_ascii_lowercase();
    let stem = force_id.strip_suffix(['v', 'V'])?;
    let at = lower.rfind("force")?;
    if at + 5 > stem.len() {
        return None;
    }
    let torque = format!("{}torque{}", &stem[..at], &stem[at + 5..]);
    Some(ExternalForce {
        force_id: force_id.to_string(),
        point_id: Some(format!("{stem}p")),
        torque_id: Some(torque),
        side: side_from_name(force_id),
    })
}

/// Ground reactions in a table: the ExternalLoads' forces first (their identifiers), then the
/// other force series OpenSim's naming gives. COP is NaN where the vertical force (along `up`)
/// is at or below `cop_threshold_n`. A table whose only force-like columns fit no series is an
/// error that lists them (never a trial of no reactions).
pub fn ground_reactions(
    table: &Table,
    up: DVec3,
    loads: &[ExternalForce],
    cop_threshold_n: f64,
) -> Result<Vec<GroundReaction>, TextError> {
    let rate = rate_hz(table)?;
    let t0 = table.time().map_or(0.0, |t| t[0]);
    let mut used = std::collections::HashSet::new();
    let mut specs: Vec<ExternalForce> = Vec::new();
    let has3 = |id: &str| {
        ["x", "y", "z"]
            .iter()
            .all(|a| table.column(&format!("{id}{a}")).is_some())
    };
    for l in loads {
        if has3(&l.force_id) && !specs.iter().any(|s| s.force_id == l.force_id) {
            specs.push(l.clone());
        }
    }
    for label in &table.labels {
        let Some(id) = label.strip_suffix(['x', 'X']) else {
            continue;
        };
        if specs.iter().any(|s| s.force_id == id) || !has3(id) {
            continue;
        }
        if let Some(spec) = by_name(id) {
            specs.push(spec);
        }
    }
    let mut out = Vec::new();
    for spec in &specs {
        let col = |id: &Option<String>, a: &str| {
            let name = format!("{}{a}", id.as_deref()?);
            let c = table.column(&name)?;
            Some((name, c))
        };
        let three = |id: &Option<String>| {
            let v = [col(id, "x"), col(id, "y"), col(id, "z")];
            match v {
                [Some(x), Some(y), Some(z)] => Some([x, y, z]),
                _ => None,
            }
        };
        let Some(f) = three(&Some(spec.force_id.clone())) else {
            continue;
        };
        let p = three(&spec.point_id);
        let tq = three(&spec.torque_id);
        for (name, _) in f
            .iter()
            .chain(p.iter().flatten())
            .chain(tq.iter().flatten())
        {
            used.insert(name.clone());
        }
        let n = f[0].1.len();
        let mut force_n = Vec::with_capacity(n);
        let mut cop_m = Vec::with_capacity(n);
        let mut free_moment_nm = Vec::with_capacity(n);
        for i in 0..n {
            let v = |c: &[(String, &[f64]); 3]| DVec3::new(c[0].1[i], c[1].1[i], c[2].1[i]);
            let force = v(&f);
            force_n.push(force);
            let loaded = force.dot(up) > cop_threshold_n;
            cop_m.push(match &p {
                Some(p) if loaded => v(p),
                _ => DVec3::NAN,
            });
            free_moment_nm.push(match &tq {
                Some(t) if loaded => v(t).dot(up),
                _ => f64::NAN,
            });
        }
        let id = spec.force_id.as_str();
        let name = id
            .strip_suffix("_force_v")
            .or_else(|| id.strip_suffix("force_v"))
            .unwrap_or_else(|| id.trim_end_matches(['v', 'V']))
            .trim_end_matches('_');
        out.push(GroundReaction {
            name: if name.is_empty() { id } else { name }.to_string(),
            side: spec.side,
            rate_hz: rate,
            first_time_s: t0,
            force_n,
            cop_m,
            free_moment_nm,
        });
    }
    if out.is_empty() {
        let forceish: Vec<&str> = table
            .labels
            .iter()
            .filter(|l| {
                let l = l.to_ascii_lowercase();
                // Ground reactions, not the joint loads of an inverse-dynamics output
                // (`pelvis_tx_force`) or muscle forces.
                (l.contains("grf") || (l.contains("ground") && l.contains("force")))
                    && !used.contains(l.as_str())
            })
            .map(String::as_str)
            .take(8)
            .collect();
        if !forceish.is_empty() {
            return Err(TextError {
                line: 0,
                why: format!(
                    "force-like columns that make no ground reaction ({}): a reaction needs \
                     columns IDx IDy IDz for a force identifier ID (as OpenSim's ExternalLoads \
                     names it, e.g. ground_force_vx or ground_force_r_vx), its point IDp…, \
                     its torque …torque_…",
                    forceish.join(", ")
                ),
            });
        }
    }
    Ok(out)
}

/// Reads a .mot/.sto as a trial: its ground reactions (if any), Y up as in OpenSim.
pub fn read(
    text: &str,
    loads: &[ExternalForce],
    cop_threshold_n: f64,
    format: Format,
) -> Result<Trial, TextError> {
    read_from(text.as_bytes(), loads, cop_threshold_n, format)
}

/// [`read`] from a stream.
pub fn read_from(
    r: impl BufRead,
    loads: &[ExternalForce],
    cop_threshold_n: f64,
    format: Format,
) -> Result<Trial, TextError> {
    let table = read_table_from(r)?;
    let mut trial = Trial::empty(format);
    trial.vertical_axis = Axis::Y;
    trial.point_rate_hz = rate_hz(&table)?;
    trial.first_frame_time_s = table.time().map_or(0.0, |t| t[0]);
    trial.markers = Markers::new(Vec::new(), table.rows());
    trial.ground_reactions = ground_reactions(&table, Axis::Y.unit(), loads, cop_threshold_n)?;
    trial.warnings.extend(table.row_count_warning());
    Ok(trial)
}
