//! `survey`: a whole database through read → model → events → analysis, one row per file
//! (how a lab validates its files, and how locoproof measures itself on other labs' trials).

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::dynamics::analysis::{analyze, AnalysisError, AnalysisOptions};
use crate::events;
use crate::io::{self, OpenOptions};

/// The stages a file goes through, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Read,
    Model,
    Events,
    Analysis,
}

/// Where a file stopped, and why.
#[derive(Clone, Debug, Serialize)]
pub struct Failure {
    pub stage: Stage,
    pub message: String,
}

/// One file's row.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Row {
    /// The file, as given or found; a name that is not UTF-8 is written with U+FFFD for the bytes
    /// that are not (and `warnings` says so).
    #[serde(serialize_with = "lossy_path")]
    pub file: PathBuf,
    pub format: Option<String>,
    pub frames: Option<usize>,
    pub rate_hz: Option<f64>,
    /// The stages completed.
    pub stages: Vec<Stage>,
    pub error: Option<Failure>,
    pub markerset: Option<String>,
    /// Landmark roles found, as `role side: label`.
    pub roles: Vec<String>,
    /// Substitutions and choices of the model, one line each.
    pub notes: Vec<String>,
    pub mass_kg: Option<f64>,
    pub mass_source: Option<String>,
    pub events_method: Option<String>,
    /// Heel strikes and toe offs found, left then right.
    pub events: Option<[usize; 4]>,
    pub plates: usize,
    /// Plates the reader's checks refused (a fault of the signal, a COP off the plate): their
    /// values are not numbers, and `warnings` says why.
    pub plates_refused: usize,
    /// What the reader corrected or refused (plates checked, repaired counts), one line each.
    pub warnings: Vec<String>,
    /// RMS of the estimated GRF against the measured one, % BW, [vertical, fore-aft, lateral],
    /// left then right.
    pub grf_rms_bw_percent: Option<[[f64; 3]; 2]>,
    /// Median ratio estimated / measured vertical force over frames where a plate carries a
    /// foot (and the frames it counts).
    pub vertical_ratio_median: Option<f64>,
    pub vertical_ratio_frames: usize,
    /// The gait recognised, and the walking speed (over the ground or the belt), m/s.
    pub gait: Option<String>,
    pub speed_m_s: Option<f64>,
    pub treadmill: Option<bool>,
    /// Every check: identifier, outcome and the value it measured.
    pub checks: Vec<CheckRow>,
    pub verdict: Option<String>,
    pub reasons: Vec<String>,
    /// What the verdict rests on when it is not every check (a standing trial, a motion no gait
    /// the literature knows, a skeleton's feet), one line each.
    pub verdict_notes: Vec<String>,
    pub wall_ms: f64,
}

/// One check of a surveyed file.
#[derive(Clone, Debug, Serialize)]
pub struct CheckRow {
    pub id: crate::dynamics::verdict::CheckId,
    pub status: crate::dynamics::verdict::Status,
    pub value: Option<f64>,
}

fn lossy_path<S: serde::Serializer>(p: &Path, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&p.to_string_lossy())
}

/// Runs one file through every stage it can reach.
pub fn survey_file(path: &Path, opts: &AnalysisOptions) -> Row {
    let t0 = Instant::now();
    let mut row = Row {
        file: path.to_path_buf(),
        ..Default::default()
    };
    run(path, opts, &mut row);
    if path.to_str().is_none() {
        row.warnings.insert(
            0,
            format!(
                "the file's name is not UTF-8: shown as {}",
                path.to_string_lossy()
            ),
        );
    }
    row.wall_ms = t0.elapsed().as_secs_f64() * 1e3;
    row
}

fn run(path: &Path, opts: &AnalysisOptions, row: &mut Row) {
    let fail = |row: &mut Row, stage, message: String| row.error = Some(Failure { stage, message });
    // Looked at again just before it is opened: a file replaced by a pipe since the walk is not
    // opened (opening a pipe waits for a writer that may never come).
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => {}
        Ok(m) => return fail(row, Stage::Read, kind(&m).to_string()),
        Err(e) => return fail(row, Stage::Read, format!("{}: {e}", path.display())),
    }
    let trial = match io::open_capture(path, None, &OpenOptions::default()) {
        Ok(x) => x,
        Err(e) => return fail(row, Stage::Read, e.to_string()),
    };
    row.stages.push(Stage::Read);
    row.format = Some(trial.format.name().to_string());
    row.frames = Some(trial.frames());
    row.rate_hz = Some(trial.point_rate_hz);
    row.plates = trial.force_plates.len().max(trial.ground_reactions.len());
    row.plates_refused = trial
        .ground_reactions
        .iter()
        .filter(|g| g.refused())
        .count();
    row.warnings = trial.warnings.clone();
    if trial.frames() == 0 || trial.markers.count() == 0 {
        return fail(
            row,
            Stage::Read,
            "no markers: a force or storage file, not a marker trial".into(),
        );
    }
    let a = match analyze(&trial, opts) {
        Ok(a) => a,
        Err(AnalysisError::Model(e)) => return fail(row, Stage::Model, e.to_string()),
        Err(AnalysisError::Events(e)) => {
            row.stages.push(Stage::Model);
            return fail(row, Stage::Events, e);
        }
    };
    row.stages
        .extend([Stage::Model, Stage::Events, Stage::Analysis]);
    let m = &a.model;
    row.markerset = Some(m.markerset.clone());
    if let Some(found) = &m.found {
        row.roles = found
            .labels
            .iter()
            .map(|f| {
                format!(
                    "{} {}: {}",
                    f.role,
                    format!("{:?}", f.side).to_lowercase(),
                    f.label
                )
            })
            .collect();
    }
    row.notes = m.notes.iter().chain(&m.body.notes).cloned().collect();
    row.mass_kg = Some(m.body.mass_kg);
    row.mass_source = Some(format!("{:?}", m.body.mass_source).to_lowercase());
    row.events_method = Some(a.events_method.clone());
    let e = &a.events;
    row.events = Some([
        e.left.heel_strike.len(),
        e.left.toe_off.len(),
        e.right.heel_strike.len(),
        e.right.toe_off.len(),
    ]);
    if let Some(r) = &a.validation.rmse {
        let pc = |v: [f64; 3]| v.map(|x| x * 100.0);
        row.grf_rms_bw_percent = Some([pc(r.left_bw), pc(r.right_bw)]);
    }
    if let Some(meas) = &a.measured {
        let mut ratios = Vec::new();
        for (est, me, cov) in [
            (&a.estimate.left_n, &meas.left, &meas.left_covered),
            (&a.estimate.right_n, &meas.right, &meas.right_covered),
        ] {
            for i in 0..a.time_s.len() {
                let mv = me[i].dot(a.up);
                if cov[i] && mv > 0.2 * a.body_weight_n && est[i].is_finite() {
                    ratios.push(est[i].dot(a.up) / mv);
                }
            }
        }
        row.vertical_ratio_frames = ratios.len();
        if !ratios.is_empty() {
            ratios.sort_by(f64::total_cmp);
            row.vertical_ratio_median = Some(ratios[ratios.len() / 2]);
        }
    }
    let g = &a.validation.gait;
    row.gait = Some(format!("{} ({})", g.kind.name(), g.why));
    row.speed_m_s = Some(g.speed_m_s);
    row.treadmill = Some(events::Input::walk(&events::input_from_model(m, &trial)).treadmill);
    row.checks = a
        .validation
        .checks
        .iter()
        .map(|c| CheckRow {
            id: c.id,
            status: c.status,
            value: c.value,
        })
        .collect();
    row.verdict = Some(a.validation.verdict.to_string());
    row.reasons = a.validation.reasons.clone();
    row.verdict_notes = a.validation.notes.clone();
}

/// Why a file that is not a regular one is not surveyed: it is never opened (a pipe would wait
/// for a writer for ever, a device never ends).
fn kind(m: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = m.file_type();
        if t.is_fifo() {
            return "a FIFO (named pipe), never opened";
        }
        if t.is_socket() {
            return "a socket, never opened";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device, never opened";
        }
    }
    if m.is_dir() {
        "a folder"
    } else {
        "not a regular file, never opened"
    }
}

/// What identifies a file or folder however it is reached (links, `..`): its device and inode,
/// else (without them) its canonical path.
fn identity(p: &Path, m: &std::fs::Metadata) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let _ = p;
        format!("{}:{}", m.dev(), m.ino())
    }
    #[cfg(not(unix))]
    {
        let _ = m;
        std::fs::canonicalize(p)
            .map_or_else(|_| p.display().to_string(), |c| c.display().to_string())
    }
}

/// The motion files under `roots` (folders are walked, sorted), and the files that were not
/// taken (with why): force files beside a trial (`NAME_grf.mot`) are read with their trial.
///
/// Nothing is opened here, and only regular files are taken: the type of each entry is looked at
/// first (pipes, sockets and devices are listed with their kind, never opened). A folder or a
/// file reached again (a link to `.`, two links to one folder, a hard link) is taken once, by
/// device and inode, so that links make no loop and no file is surveyed twice.
pub fn files(roots: &[PathBuf]) -> (Vec<PathBuf>, Vec<(PathBuf, &'static str)>) {
    let mut out = Vec::new();
    let mut other = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut stack: Vec<PathBuf> = roots.iter().rev().cloned().collect();
    while let Some(p) = stack.pop() {
        let meta = match std::fs::symlink_metadata(&p) {
            Ok(l) if l.file_type().is_symlink() => match std::fs::metadata(&p) {
                Ok(m) => m,
                Err(_) => {
                    other.push((p, "a link to nothing (or a loop of links)"));
                    continue;
                }
            },
            Ok(m) => m,
            Err(_) => {
                other.push((p, "cannot be looked at"));
                continue;
            }
        };
        if !meta.is_dir() && !meta.is_file() {
            other.push((p, kind(&meta)));
            continue;
        }
        if !seen.insert(identity(&p, &meta)) {
            other.push((p, "already surveyed, reached again through a link"));
            continue;
        }
        if meta.is_dir() {
            let mut entries: Vec<PathBuf> = match std::fs::read_dir(&p) {
                Ok(rd) => rd.flatten().map(|e| e.path()).collect(),
                Err(_) => {
                    other.push((p, "a folder that cannot be read"));
                    continue;
                }
            };
            entries.sort();
            stack.extend(entries.into_iter().rev());
            continue;
        }
        let ext = p
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        match ext.as_str() {
            "c3d" | "trc" | "bvh" | "glb" | "gltf" => out.push(p),
            "mot" | "sto" => {
                let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("");
                let beside_trial = stem
                    .strip_suffix("_grf")
                    .is_some_and(|t| p.with_file_name(format!("{t}.trc")).is_file());
                if beside_trial {
                    other.push((p, "ground reactions read with the trial beside it"));
                } else {
                    out.push(p);
                }
            }
            _ => other.push((p, "not a motion file")),
        }
    }
    (out, other)
}

/// Surveys `files` on `threads` threads (0: every core), handing each row to `done` as soon as
/// it is finished (in the order they finish), on the calling thread; the rows come back in the
/// order of `files`. An error of `done` (an output that cannot be written) stops the survey:
/// the files not yet begun are not surveyed, and the error is returned.
pub fn survey_all(
    files: &[PathBuf],
    opts: &AnalysisOptions,
    threads: usize,
    mut done: impl FnMut(&Row) -> std::io::Result<()>,
) -> std::io::Result<Vec<Row>> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicBool, Ordering};
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| std::io::Error::other(format!("cannot start {threads} threads: {e}")))?;
    let stop = AtomicBool::new(false);
    let (tx, rx) = std::sync::mpsc::channel::<(usize, Row)>();
    let mut rows: Vec<Option<Row>> = vec![None; files.len()];
    let mut failed = None;
    std::thread::scope(|scope| {
        let stop = &stop;
        scope.spawn(move || {
            pool.install(|| {
                files
                    .par_iter()
                    .enumerate()
                    .for_each_with(tx, |tx, (i, f)| {
                        if !stop.load(Ordering::Relaxed) {
                            let _ = tx.send((i, survey_file(f, opts)));
                        }
                    });
            });
        });
        for (i, row) in rx {
            if failed.is_none() {
                if let Err(e) = done(&row) {
                    failed = Some(e);
                    stop.store(true, Ordering::Relaxed);
                }
            }
            rows[i] = Some(row);
        }
    });
    match failed {
        Some(e) => Err(e),
        None => Ok(rows.into_iter().flatten().collect()),
    }
}

/// The lines of the summary about the files not surveyed: each one that is not simply another
/// kind of file, with why, then how many other files there were.
pub fn skipped_text(other: &[(PathBuf, &'static str)]) -> String {
    let mut text = String::new();
    let ignored = other
        .iter()
        .filter(|(_, why)| *why == "not a motion file")
        .count();
    for (p, why) in other.iter().filter(|(_, why)| *why != "not a motion file") {
        text += &format!("not surveyed: {} ({why})\n", p.display());
    }
    if ignored > 0 {
        text += &format!("{ignored} other file(s) are not motion files\n");
    }
    text
}

/// The CSV header of [`csv_line`].
pub const CSV_HEADER: &str = "file,format,frames,rate_hz,reached,error_stage,error,markerset,mass_kg,mass_source,events_method,plates,plates_refused,vertical_rms_left_bw_pct,vertical_rms_right_bw_pct,vertical_ratio_median,vertical_ratio_frames,verdict,wall_ms\n";

/// A file's name for the summary (the whole path when it has none).
fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// The summary table printed at the end of a survey.
pub fn summary(rows: &[Row], wall_s: f64) -> String {
    let mut s = format!(
        "{:<58} {:>6} {:<9} {:>6} {:>5} {:>14} {:>6} verdict\n",
        "file", "frames", "reached", "mass", "plts", "GRF RMS %BW v", "ratio"
    );
    for r in rows {
        let name = file_name(&r.file);
        let reached = r
            .stages
            .last()
            .map_or("nothing".into(), |s| format!("{s:?}").to_lowercase());
        let grf = r.grf_rms_bw_percent.map_or("-".into(), |g| {
            let f = |v: f64| {
                if v.is_finite() {
                    format!("{v:.1}")
                } else {
                    "-".into()
                }
            };
            format!("{}/{}", f(g[0][0]), f(g[1][0]))
        });
        let tail = match (&r.verdict, &r.error) {
            (Some(v), _) => v.clone(),
            (None, Some(e)) => {
                format!("{}: {}", format!("{:?}", e.stage).to_lowercase(), e.message)
            }
            _ => String::new(),
        };
        s += &format!(
            "{:<58} {:>6} {:<9} {:>6} {:>5} {:>14} {:>6} {}\n",
            name.chars().take(58).collect::<String>(),
            r.frames.map_or("-".into(), |f| f.to_string()),
            reached,
            r.mass_kg.map_or("-".into(), |m| format!("{m:.1}")),
            r.plates,
            grf,
            r.vertical_ratio_median
                .map_or("-".into(), |v| format!("{v:.2}")),
            tail.chars().take(120).collect::<String>()
        );
    }
    let analysed = rows
        .iter()
        .filter(|r| r.stages.contains(&Stage::Analysis))
        .count();
    let stopped = |stage: Stage| {
        rows.iter()
            .filter(|r| r.error.as_ref().is_some_and(|e| e.stage == stage))
            .count()
    };
    let verdicts = |v: &str| {
        rows.iter()
            .filter(|r| r.verdict.as_deref() == Some(v))
            .count()
    };
    let refused: Vec<String> = rows
        .iter()
        .filter(|r| r.plates_refused > 0)
        .map(|r| {
            format!(
                "{} ({} of {})",
                file_name(&r.file),
                r.plates_refused,
                r.plates
            )
        })
        .collect();
    if !refused.is_empty() {
        s += &format!(
            "plates refused by the reader's checks (their warnings say why): {}\n",
            refused.join(", ")
        );
    }
    s += &checks_text(rows);
    s += &format!(
        "{} files: {} analysed ({} valid, {} not valid, {} cannot judge), {} stopped at the model, {} at the events, {} not read as marker trials; {:.2} s\n",
        rows.len(),
        analysed,
        verdicts("valid"),
        verdicts("not valid"),
        verdicts("cannot judge"),
        stopped(Stage::Model),
        stopped(Stage::Events),
        stopped(Stage::Read),
        wall_s
    );
    s
}

/// Two lines of the summary over the analysed rows: the checks that fail in most trials
/// ("checks failing most: id (n trials), …", most first, then in the checks' order), and how many
/// trials pass every physics check (family [`crate::dynamics::verdict::Family::Physics`]), with
/// how many fail one and how many have one that cannot judge and none that fails.
pub fn checks_text(rows: &[Row]) -> String {
    use crate::dynamics::verdict::{CheckId, Family, Status};
    let analysed: Vec<&Row> = rows
        .iter()
        .filter(|r| r.stages.contains(&Stage::Analysis))
        .collect();
    let mut failing: Vec<(CheckId, usize)> = Vec::new();
    for r in &analysed {
        let mut ids: Vec<CheckId> = r
            .checks
            .iter()
            .filter(|c| c.status == Status::Fail)
            .map(|c| c.id)
            .collect();
        ids.sort();
        ids.dedup();
        for id in ids {
            match failing.iter_mut().find(|(f, _)| *f == id) {
                Some((_, n)) => *n += 1,
                None => failing.push((id, 1)),
            }
        }
    }
    failing.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let most = if failing.is_empty() {
        "none".to_string()
    } else {
        failing
            .iter()
            .map(|(id, n)| format!("{id} ({n} {})", if *n == 1 { "trial" } else { "trials" }))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let physics = |r: &Row, status: Status| {
        r.checks
            .iter()
            .any(|c| c.id.family() == Family::Physics && c.status == status)
    };
    let fail = analysed.iter().filter(|r| physics(r, Status::Fail)).count();
    let unjudged = analysed
        .iter()
        .filter(|r| !physics(r, Status::Fail) && physics(r, Status::CannotJudge))
        .count();
    // A trial without any physics check does not pass them all.
    let pass = analysed
        .iter()
        .filter(|r| {
            let mut p = r.checks.iter().filter(|c| c.id.family() == Family::Physics);
            p.clone().next().is_some() && p.all(|c| c.status == Status::Pass)
        })
        .count();
    format!(
        "checks failing most: {most}\nphysics: {pass} of {} analysed pass every physics check ({fail} fail one or more, {unjudged} fail none but cannot judge one)\n",
        analysed.len()
    )
}

/// The CSV of a survey: one line per file, the scalar columns.
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(CSV_HEADER);
    for r in rows {
        s += &csv_line(r);
    }
    s
}

/// One row's CSV line (ending with a newline).
pub fn csv_line(r: &Row) -> String {
    let q = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
    let num = |v: Option<f64>| {
        v.filter(|x| x.is_finite())
            .map_or(String::new(), |x| format!("{x}"))
    };
    let g = r.grf_rms_bw_percent;
    let mut s = [
        q(&r.file.display().to_string()),
        r.format.clone().unwrap_or_default(),
        r.frames.map_or(String::new(), |f| f.to_string()),
        num(r.rate_hz),
        r.stages
            .last()
            .map_or(String::new(), |s| format!("{s:?}").to_lowercase()),
        r.error
            .as_ref()
            .map_or(String::new(), |e| format!("{:?}", e.stage).to_lowercase()),
        q(r.error.as_ref().map_or("", |e| e.message.as_str())),
        r.markerset.clone().unwrap_or_default(),
        num(r.mass_kg),
        r.mass_source.clone().unwrap_or_default(),
        r.events_method.clone().unwrap_or_default(),
        r.plates.to_string(),
        r.plates_refused.to_string(),
        num(g.map(|g| g[0][0])),
        num(g.map(|g| g[1][0])),
        num(r.vertical_ratio_median),
        r.vertical_ratio_frames.to_string(),
        r.verdict.clone().unwrap_or_default(),
        format!("{:.1}", r.wall_ms),
    ]
    .join(",");
    s += "\n";
    s
}
