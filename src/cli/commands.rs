//! One function per command: read the inputs, call the core, print or write. No command ever
//! writes onto one of its inputs ([`crate::io::write::refuse_inputs`]).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::Serialize;

use super::output::{print, print_json};
use super::{Command, JsonOut, JsonTarget, ModelArgs};
use crate::io::{self, write::refuse_inputs, write_atomic, OpenOptions};
use crate::model::pipeline::files_read_with;

/// Runs a non-GUI command. Returns `Ok(false)` when the command is the GUI (left to main).
pub fn run(cmd: &Command) -> Result<bool> {
    match cmd {
        Command::Inspect {
            file,
            static_trial,
            json,
        } => inspect(file, static_trial.as_deref(), json)?,
        Command::Forces {
            file,
            csv,
            baseline,
            cop_threshold_n,
            unchecked,
        } => forces(file, csv, *baseline, *cop_threshold_n, *unchecked)?,
        Command::Model { .. } => model(cmd)?,
        Command::Events { .. } => events(cmd)?,
        Command::Analyze { .. } => analyze(cmd)?,
        Command::Sweep {
            file,
            param,
            values,
            out,
            model,
        } => sweep(file, param, values.as_deref(), out, model)?,
        Command::Blend { .. } => blend(cmd)?,
        Command::Compare {
            original,
            adapted,
            model,
            json,
        } => compare(original, adapted, model, json)?,
        Command::Survey { .. } => survey(cmd)?,
        Command::Bench {
            hour_files: Some(dir),
            ..
        } => super::bench::write_hour_files(dir)?,
        Command::Bench { file, repeat, .. } => super::bench::run(file.as_deref(), *repeat)?,
        Command::TrainEvents { list, out, check } => {
            super::train::run(list, out.as_deref(), *check)?
        }
        #[cfg(feature = "gui")]
        Command::Gui { .. } => return Ok(false),
    }
    Ok(true)
}

/// Every file a command reads: for each trial, what [`files_read_with`] lists (the trial, the
/// ground reactions given by `grf` or beside it, their ExternalLoads XML, a glTF's buffers, the
/// session, the static trial beside it), and the files the model options name.
fn inputs_of(trials: &[&Path], grf: Option<&Path>, margs: Option<&ModelArgs>) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = trials
        .iter()
        .enumerate()
        .flat_map(|(i, f)| files_read_with(f, grf.filter(|_| i == 0)))
        .collect();
    out.extend(margs.map(ModelArgs::inputs).unwrap_or_default());
    out
}

/// The JSON document where `--json`/`--json-out` ask, else the text report on stdout.
fn emit(json: &JsonOut, doc: &impl Serialize, text: impl FnOnce() -> String) -> Result<()> {
    emit_with(json, doc, text, true)
}

/// [`emit`], pretty or compact (a long trial's series are large): the document is streamed to
/// its file, never held as text.
fn emit_with(
    json: &JsonOut,
    doc: &impl Serialize,
    text: impl FnOnce() -> String,
    pretty: bool,
) -> Result<()> {
    match json.target_quiet() {
        JsonTarget::Stdout => print_json(doc),
        JsonTarget::File(p) => {
            // Streamed into the temporary file: the document is never a string in memory.
            io::write::write_atomic_with(
                &p,
                |w| {
                    if pretty {
                        serde_json::to_writer_pretty(&mut *w, doc)
                    } else {
                        serde_json::to_writer(&mut *w, doc)
                    }
                    .map_err(std::io::Error::from)
                },
                |_| Ok(()),
            )?;
            print(&text())
        }
        JsonTarget::None => print(&text()),
    }
}

fn inspect(file: &Path, static_trial: Option<&Path>, json: &JsonOut) -> Result<()> {
    let mut inputs = inputs_of(&[file], None, None);
    inputs.extend(
        static_trial
            .map(|p| io::opened_with(p, None))
            .unwrap_or_default(),
    );
    refuse_inputs(json.file().as_deref(), &inputs)?;
    let t = io::open(file, &OpenOptions::default())?;
    let mut found = crate::model::landmarks::Found::of(&t.markers);
    found.by_geometry(&t.markers);
    // With a static trial: the landmarks its clusters carry, as the model would read them.
    let mut cast_note = None;
    if let Some(p) = static_trial {
        let st = io::open(p, &OpenOptions::default())?;
        match crate::model::cast::reconstruct(&t, &st) {
            Ok(c) => {
                found = crate::model::landmarks::Found::of(&c.markers);
                found.by_geometry(&c.markers);
                c.mark(&mut found);
                cast_note = Some(c.notes.join("\n"));
            }
            Err(e) => cast_note = Some(format!("clusters with the static trial: {e}")),
        }
    } else if let Some(Ok(c)) = crate::model::pipeline::motion_landmarks(&t) {
        // Without a static: the landmarks the motion gives (in-trial calibration, functional
        // centres), as the model reads them.
        found = crate::model::landmarks::Found::of(&c.markers);
        found.by_geometry(&c.markers);
        c.mark(&mut found);
        cast_note = Some(c.notes.join("\n"));
    }
    let mut doc = serde_json::to_value(crate::trial::summary::of(&t))?;
    doc["labels"] = crate::report::roles_json(&found);
    if let Some(n) = &cast_note {
        doc["cast"] = serde_json::Value::String(n.clone());
    }
    emit(json, &doc, || {
        let extra = cast_note.filter(|n| !n.is_empty()).map(|n| n + "\n");
        crate::trial::summary::text(&t)
            + &crate::report::roles_text(&found)
            + &extra.unwrap_or_default()
    })
}

fn forces(
    file: &Path,
    csv: &Path,
    baseline: bool,
    cop_threshold_n: f64,
    unchecked: bool,
) -> Result<()> {
    anyhow::ensure!(
        cop_threshold_n.is_finite() && cop_threshold_n >= 0.0,
        "--cop-threshold-n must be a force in newtons, not {}",
        crate::adapt::number(cop_threshold_n)
    );
    refuse_inputs([csv], &inputs_of(&[file], None, None))?;
    let mut opts = OpenOptions::default();
    opts.c3d.baseline_correction = baseline;
    opts.c3d.cop_threshold_n = cop_threshold_n;
    opts.c3d.check = !unchecked;
    let t = io::open(file, &opts)?;
    for w in &t.warnings {
        super::output::note(&format!("warning: {w}"));
    }
    anyhow::ensure!(
        !t.ground_reactions.is_empty(),
        "{}: the file has no force plates or ground reaction columns",
        file.display()
    );
    // Streamed into the temporary file (an hour of plates at 1 kHz is hundreds of MB of text).
    io::write::write_atomic_with(
        csv,
        |w| io::csv::write_forces(&t, w).map_err(std::io::Error::other),
        |_| Ok(()),
    )?;
    let samples = t.ground_reactions.iter().map(|g| g.len()).max();
    super::output::note(&format!(
        "wrote {} ({} series, {} samples)",
        csv.display(),
        t.ground_reactions.len(),
        samples.unwrap_or(0)
    ));
    Ok(())
}

fn model(cmd: &Command) -> Result<()> {
    let Command::Model {
        file,
        model: margs,
        cutoff_hz,
        angles,
        dof,
        save_markerset,
        json,
    } = cmd
    else {
        unreachable!("model() is given a Model command");
    };
    let save_markerset = save_markerset.as_deref();
    refuse_inputs(
        save_markerset.into_iter().chain(json.file().as_deref()),
        &inputs_of(&[file], None, Some(margs)),
    )?;
    let t = io::open(file, &OpenOptions::default())?;
    let mut opts = margs.options()?;
    opts.dof = *dof;
    opts.cutoff_hz = Some(*cutoff_hz);
    let m = crate::model::pipeline::build(&t, &opts)?;
    if let Some(p) = save_markerset {
        write_atomic(p, serde_json::to_string_pretty(&m.set)?.as_bytes())?;
    }
    emit(json, &crate::report::model_json(&m, *angles), || {
        crate::report::model_text(&m)
    })
}

fn events(cmd: &Command) -> Result<()> {
    let Command::Events {
        files,
        method,
        support,
        grf,
        score,
        reference,
        model: margs,
        json,
    } = cmd
    else {
        unreachable!("events() is given an Events command");
    };
    let grf = grf.as_deref();
    let score_reference = score.then_some(reference.as_str());
    anyhow::ensure!(!files.is_empty(), "give at least one trial file");
    let trials: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    refuse_inputs(
        json.file().as_deref(),
        &inputs_of(&trials, grf, Some(margs)),
    )?;
    let support = crate::events::SupportSet::parse(support).context("unknown support set")?;
    let opts = margs.options()?;
    if let Some(reference) = score_reference {
        let table = crate::report::files::score_files(files, support, reference, &opts)?;
        let table = serde_json::to_value(table)?;
        return emit(json, &table, || {
            crate::report::score_text(&table) + &learned_note(&table["learned"])
        });
    }
    anyhow::ensure!(files.len() == 1, "without --score, give one file");
    let doc = crate::report::files::events_doc(&files[0], grf, method, support, &opts)?;
    let doc = serde_json::to_value(doc)?;
    emit(json, &doc, || crate::report::events_text(&doc))
}

/// How Table 1's learned row was scored (always out of sample).
fn learned_note(l: &serde_json::Value) -> String {
    let n = |k: &str| l[k].as_u64().unwrap_or(0);
    format!(
        "learned: {} trials of its training data scored leave-one-lab-out (the model trained without their lab: {}), {} trials it was never trained on\n",
        n("held_out_trials"),
        l["held_out_labs"]
            .as_array()
            .map(|a| a.iter().filter_map(|v| v.as_str()).collect::<Vec<_>>().join(", "))
            .unwrap_or_default(),
        n("unseen_trials")
    )
}

fn analyze(cmd: &Command) -> Result<()> {
    let Command::Analyze {
        file,
        grf,
        model: margs,
        events,
        plates,
        plates_mode,
        double_support,
        json,
        every,
        summary,
        sto,
        glb,
    } = cmd
    else {
        unreachable!("analyze() is given an Analyze command");
    };
    let inputs = inputs_of(&[file], grf.as_deref(), Some(margs));
    let sto_files: Vec<PathBuf> = sto
        .iter()
        .flat_map(|d| crate::report::sto::FILES.iter().map(|f| d.join(f)))
        .collect();
    let json_file = json.file();
    let outputs = json_file.iter().chain(glb).chain(&sto_files);
    refuse_inputs(outputs.map(PathBuf::as_path), &inputs)?;
    let mut t = io::open_capture(file, grf.as_deref(), &OpenOptions::default())?;
    if plates_mode == "ignore" {
        t = t.without_plates();
    }
    // What the readers corrected or refused (a plate refused leaves its foot unmeasured: said,
    // not only seen as a missing comparison).
    for w in &t.warnings {
        super::output::note(&format!("warning: {w}"));
    }
    crate::trial::assign_plates(&mut t, plates).map_err(anyhow::Error::msg)?;
    let mut opts = crate::dynamics::analysis::AnalysisOptions {
        model: margs.options()?,
        events: events.clone(),
        ..Default::default()
    };
    opts.double_support = crate::dynamics::DoubleSupport::parse(double_support)
        .context("unknown double-support method")?;
    // The feet the window's user gave plate contacts, as the window judges the trial.
    let (choices, unread) = crate::report::files::plate_choices(file);
    if let Some(w) = unread {
        super::output::note(&format!("warning: {w}"));
    }
    opts.plate_choices = choices;
    let (t, a) = crate::dynamics::analysis::analyze_consuming(t, &opts)?;
    if let Some(dir) = sto {
        crate::report::sto::write_sto_files(&a, dir)?;
    }
    if let Some(p) = glb {
        let scene = crate::report::glb::scene_of(&a, t.vertical_axis, t.first_frame_time_s);
        write_atomic(p, &crate::io::gltf::write_glb(&scene))?;
    }
    let doc = crate::report::analysis_doc::AnalysisDoc {
        a: &a,
        opts: crate::report::analysis_doc::DocOptions {
            every: *every as usize,
            summary: *summary,
        },
    };
    let long = a.time_s.len() / (*every as usize).max(1) > 20_000;
    if let (true, JsonTarget::File(p)) = (long, json.target_quiet()) {
        // Compact and streamed: the same bytes as serde's compact writer, in bounded memory.
        io::write::write_atomic_with(&p, |w| doc.write_compact(w), |_| Ok(()))?;
        return print(&crate::report::analysis_text(&a));
    }
    emit_with(json, &doc, || crate::report::analysis_text(&a), !long)
}

fn sweep(
    file: &Path,
    param: &str,
    values: Option<&[f64]>,
    out: &Path,
    margs: &ModelArgs,
) -> Result<()> {
    let p = crate::adapt::Param::parse(param).context("unknown parameter")?;
    let values = values.map_or_else(|| p.default_values(), <[f64]>::to_vec);
    for &v in &values {
        p.check(v)
            .map_err(|why| anyhow::anyhow!("--values: {why}"))?;
    }
    let outputs: Vec<PathBuf> = crate::report::sweep::FILES
        .iter()
        .map(|f| out.join(f))
        .collect();
    let inputs = inputs_of(&[file], None, Some(margs));
    refuse_inputs(outputs.iter().map(PathBuf::as_path), &inputs)?;
    let t = io::open_capture(file, None, &OpenOptions::default())?;
    let opts = crate::dynamics::analysis::AnalysisOptions {
        model: margs.options()?,
        ..Default::default()
    };
    let bar = indicatif::ProgressBar::new(values.len() as u64);
    bar.set_message(format!("sweep {param}"));
    let (original, rows) =
        crate::adapt::sweep(&t, p, &values, &opts, |k| bar.set_position(k as u64))?;
    bar.finish_and_clear();
    crate::report::sweep::write_sweep(out, p, &original, &rows)?;
    let mut text = crate::report::sweep::sweep_text(p, &rows);
    text += &format!("wrote {}\n", out.display());
    print(&text)
}

fn blend(cmd: &Command) -> Result<()> {
    let Command::Blend {
        files,
        weights,
        cycles,
        out,
        model: margs,
        json,
    } = cmd
    else {
        unreachable!("blend() is given a Blend command");
    };
    let (weights, cycles, out) = (weights.as_deref(), *cycles as usize, out.as_deref());
    let trials: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    let inputs = inputs_of(&trials, None, Some(margs));
    let json_file = json.file();
    refuse_inputs(out.into_iter().chain(json_file.as_deref()), &inputs)?;
    let opts = crate::dynamics::analysis::AnalysisOptions {
        model: margs.options()?,
        ..Default::default()
    };
    let doc = crate::report::files::blend_files(files, weights, cycles, out, &opts)?;
    let doc = serde_json::to_value(doc)?;
    emit(json, &doc, || crate::report::blend_text(&doc))
}

fn compare(original: &Path, adapted: &Path, margs: &ModelArgs, json: &JsonOut) -> Result<()> {
    let inputs = inputs_of(&[original, adapted], None, Some(margs));
    refuse_inputs(json.file().as_deref(), &inputs)?;
    let opts = crate::dynamics::analysis::AnalysisOptions {
        model: margs.options()?,
        ..Default::default()
    };
    let doc = crate::report::files::compare_files(original, adapted, &opts)?;
    let doc = serde_json::to_value(doc)?;
    emit(json, &doc, || crate::report::compare_text(&doc))
}

fn survey(cmd: &Command) -> Result<()> {
    let Command::Survey {
        paths,
        jobs,
        jsonl,
        csv,
        model: margs,
    } = cmd
    else {
        unreachable!("survey() is given a Survey command");
    };
    use crate::report::survey;
    anyhow::ensure!(!paths.is_empty(), "give folders or files to survey");
    let t0 = std::time::Instant::now();
    let (files, other) = survey::files(paths);
    // Every file a trial's survey may open, for every trial, is protected from the outputs and
    // from the partial files they are written to.
    let trials: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    let inputs = inputs_of(&trials, None, Some(margs));
    let outputs: Vec<PathBuf> = jsonl
        .iter()
        .chain(csv)
        .flat_map(|p| [p.clone(), io::write::partial_path(p)])
        .collect();
    refuse_inputs(outputs.iter().map(PathBuf::as_path), &inputs)?;
    let opts = crate::dynamics::analysis::AnalysisOptions {
        model: margs.options()?,
        ..Default::default()
    };
    let threads = survey_threads(*jobs);
    let mut jsonl = jsonl
        .as_deref()
        .map(io::write::StreamFile::create)
        .transpose()?;
    let mut csv = csv
        .as_deref()
        .map(io::write::StreamFile::create)
        .transpose()?;
    if let Some(c) = &mut csv {
        c.append(survey::CSV_HEADER.as_bytes())?;
    }
    for s in jsonl.iter().chain(&csv) {
        super::output::note(&format!(
            "rows are written to {} as they finish (an interrupted survey keeps them there)",
            s.partial().display()
        ));
    }
    let bar = indicatif::ProgressBar::new(files.len() as u64);
    let rows = survey::survey_all(&files, &opts, threads, |r| {
        bar.inc(1);
        if let Some(j) = &mut jsonl {
            let line = serde_json::to_string(r)? + "\n";
            j.append(line.as_bytes()).map_err(std::io::Error::other)?;
        }
        if let Some(c) = &mut csv {
            c.append(survey::csv_line(r).as_bytes())
                .map_err(std::io::Error::other)?;
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    for s in jsonl.into_iter().chain(csv) {
        s.finish()?;
    }
    let text = survey::summary(&rows, t0.elapsed().as_secs_f64()) + &survey::skipped_text(&other);
    print(&text)
}

/// Threads for `survey --jobs`: none or 0 is every core; more than the cores is capped to them,
/// with a note (each thread holds a trial in memory and more do not go faster).
fn survey_threads(jobs: Option<usize>) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    match jobs {
        None | Some(0) => cores,
        Some(j) if j > cores => {
            super::output::note(&format!(
                "--jobs {j}: capped at {cores}, the cores this machine has (more threads only \
                 hold more trials in memory)"
            ));
            cores
        }
        Some(j) => j,
    }
}
