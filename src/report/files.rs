//! The way in by file for the commands and the tests: each capture opened here
//! ([`io::open_capture`]: the motion and its ground reactions), the core given trials, and the
//! file named in the error when it cannot be read.

use std::path::{Path, PathBuf};

use anyhow::Result;

use crate::adapt::blend::{Blend, BlendReport};
use crate::adapt::Comparison;
use crate::dynamics::analysis::AnalysisOptions;
use crate::events::score::{ScoreTable, Scorer};
use crate::events::sources::{EventSources, EventsDoc};
use crate::events::SupportSet;
use crate::io::{self, OpenOptions};
use crate::model::pipeline::ModelOptions;

/// A file's capture and the detectors' input from its model. A plate whose force the analysis
/// finds out of step with the motion (`plates_keep_time_with_the_motion`) is refused here, and
/// said in the trial's warnings: its contacts are no reference for the motion's events (Table
/// 1's plates, the learned detector's labels).
pub fn event_sources(file: &Path, grf: Option<&Path>, opts: &ModelOptions) -> Result<EventSources> {
    let mut trial = io::open_capture(file, grf, &OpenOptions::default())?;
    refuse_plates_out_of_step(&mut trial, opts);
    Ok(EventSources::of(trial, opts)?)
}

/// Refuses the plates of `trial` that its analysis (default options but the model's `opts`)
/// finds out of step with the motion; a trial that cannot be analysed keeps its plates.
fn refuse_plates_out_of_step(trial: &mut crate::trial::Trial, opts: &ModelOptions) {
    if trial.ground_reactions.iter().all(|g| g.refused()) {
        return;
    }
    let aopts = AnalysisOptions {
        model: opts.clone(),
        ..AnalysisOptions::default()
    };
    let Ok(a) = crate::dynamics::analysis::analyze(trial, &aopts) else {
        return;
    };
    for name in &a.validation.plates_out_of_step {
        if let Some(g) = trial.ground_reactions.iter_mut().find(|g| &g.name == name) {
            g.refuse();
            trial.warnings.push(format!(
                "{name} refused for the events: its force is out of step with the motion's (plates_keep_time_with_the_motion)"
            ));
        }
    }
}

/// The `events --json` document of one file.
pub fn events_doc(
    file: &Path,
    grf: Option<&Path>,
    method: &str,
    support: SupportSet,
    opts: &ModelOptions,
) -> Result<EventsDoc> {
    let src = event_sources(file, grf, opts)?;
    Ok(crate::events::sources::events_doc(&src, method, support)?)
}

/// Table 1 over files (`events --score`), each file opened, scored and let go in turn.
pub fn score_files(
    files: &[PathBuf],
    support: SupportSet,
    reference: &str,
    opts: &ModelOptions,
) -> Result<ScoreTable> {
    let mut scorer = Scorer::new(support, reference);
    for f in files {
        // A capture that cannot be read or modelled, or has no reference events, is left out
        // with its reason; the table needs one capture at least.
        let added = event_sources(f, None, opts).and_then(|src| Ok(scorer.add(&src)?));
        if let Err(e) = added {
            scorer.skip(&f.display().to_string(), &format!("{e:#}"));
        }
    }
    let table = scorer.table();
    if table.trials == 0 {
        let why: Vec<String> = table
            .skipped
            .iter()
            .map(|s| format!("{}: {}", s.file, s.why))
            .collect();
        anyhow::bail!("no capture could be scored:\n  {}", why.join("\n  "));
    }
    Ok(table)
}

/// `compare ORIGINAL ADAPTED` on two files.
pub fn compare_files(
    original: &Path,
    adapted: &Path,
    opts: &AnalysisOptions,
) -> Result<Comparison> {
    let to = io::open_capture(original, None, &OpenOptions::default())?;
    let ta = io::open_capture(adapted, None, &OpenOptions::default())?;
    Ok(crate::adapt::compare_captures(&to, &ta, opts)?)
}

/// `blend` on files; the blend's trial written to `out` when given (atomically).
pub fn blend_files(
    files: &[PathBuf],
    weights: Option<&[f64]>,
    cycles: usize,
    out: Option<&Path>,
    opts: &AnalysisOptions,
) -> Result<BlendReport> {
    anyhow::ensure!(!files.is_empty(), "blend needs at least one trial");
    let trials = files
        .iter()
        .map(|f| io::open_capture(f, None, &OpenOptions::default()))
        .collect::<Result<Vec<_>, _>>()?;
    let (mut report, blend): (BlendReport, Blend) =
        crate::adapt::blend::blend_captures(&trials, weights, cycles, opts)?;
    if let Some(p) = out {
        io::write_atomic(p, io::trc::write(&blend.trial).as_bytes())?;
        report.out = Some(p.to_path_buf());
    }
    Ok(report)
}

/// The feet the user gave force-plate contacts in the window (the session beside `file`, its
/// `plates`), for `analyze` to judge the trial as the window does; with a warning when the
/// session cannot be read (its choices are then not used, and the file is left as it is).
pub fn plate_choices(file: &Path) -> (Vec<crate::session::PlateAssignment>, Option<String>) {
    let Some(path) = crate::session::path_beside(file) else {
        return (Vec::new(), None);
    };
    match crate::session::load(&path) {
        Ok(s) => (s.map(|s| s.plates).unwrap_or_default(), None),
        Err(e) => (
            Vec::new(),
            Some(format!("{e}: the plate choices it may hold are not used")),
        ),
    }
}
