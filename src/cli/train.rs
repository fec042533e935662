//! `locoproof train-events` (hidden): trains the learned contact detector on the data list
//! (`assets/events/data.tsv`: lab, then path from the repository's root, tab-separated), writes
//! the weights (`assets/events/weights.json`: the model of every lab and one per left-out lab),
//! and prints the leave-one-lab-out score beside `best`'s on the same trials.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::events::learned::{TrainOptions, Weights};
pub use crate::events::score::pooled;
use crate::events::score::Score;
use crate::events::train::LabTrial;
use crate::events::Events;

/// One line of the data list.
pub struct ListEntry {
    pub lab: String,
    /// The path as the list writes it (from the repository's root).
    pub file: String,
    pub path: PathBuf,
}

/// The data list's entries; paths are from the repository's root, the folder two above the list.
pub fn read_list(list: &Path) -> Result<Vec<ListEntry>> {
    let text =
        std::fs::read_to_string(list).with_context(|| format!("reading {}", list.display()))?;
    let root = list
        .parent()
        .and_then(Path::parent)
        .and_then(Path::parent)
        .unwrap_or(Path::new("."));
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim_end();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (lab, file) = line
            .split_once('\t')
            .with_context(|| format!("{} line {}: expected LAB<TAB>PATH", list.display(), k + 1))?;
        out.push(ListEntry {
            lab: lab.trim().to_string(),
            file: file.trim().to_string(),
            path: root.join(file.trim()),
        });
    }
    anyhow::ensure!(!out.is_empty(), "{}: no trials listed", list.display());
    Ok(out)
}

/// Files left out of the training: (file, reason).
pub type Skipped = Vec<(String, String)>;

/// The listed trials opened (each with its plates and events); a file that cannot be opened or
/// modelled is left out and said (the second list: file, reason), and so is one whose markers
/// are those of a trial listed before it (the same motion in two files counts once: in its
/// lab's weight and in the per-trial scores).
pub fn training_trials(list: &Path) -> Result<(Vec<LabTrial>, Skipped)> {
    let (mut trials, mut skipped) = (Vec::<LabTrial>::new(), Vec::new());
    for e in read_list(list)? {
        match crate::report::files::event_sources(&e.path, None, &Default::default())
            .and_then(|src| Ok(LabTrial::of(&e.lab, &e.file, &src)?))
        {
            Ok(t) => match trials.iter().find(|u| u.fingerprint == t.fingerprint) {
                Some(first) => skipped.push((
                    e.file,
                    format!("the same markers as {} (a capture counts once)", first.file),
                )),
                None => trials.push(t),
            },
            Err(err) => skipped.push((e.file, format!("{err:#}"))),
        }
    }
    Ok((trials, skipped))
}

/// Per trial, the learned detector's leave-one-lab-out score and `best`'s against the plates'
/// contacts and against the file's events (each where the trial has them).
pub struct TrialScores {
    pub lab: String,
    pub file: String,
    pub learned_plates: Option<Score>,
    pub learned_visual: Option<Score>,
    pub best_plates: Option<Score>,
    pub best_visual: Option<Score>,
}

pub fn lolo_scores(weights: &Weights, trials: &[LabTrial]) -> Vec<TrialScores> {
    scores_of(
        trials,
        crate::events::train::leave_one_lab_out(weights, trials),
    )
}

/// As [`lolo_scores`], but every trial detected by the model of every lab, its own included:
/// the in-sample figure, for comparison only.
pub fn in_sample_scores(weights: &Weights, trials: &[LabTrial]) -> Vec<TrialScores> {
    let det = trials
        .iter()
        .map(|t| crate::events::learned::detect(&t.input, &t.walk, &weights.model))
        .collect();
    scores_of(trials, det)
}

fn scores_of(trials: &[LabTrial], held: Vec<Option<Events>>) -> Vec<TrialScores> {
    trials
        .iter()
        .zip(held)
        .map(|(t, learned)| {
            let best = crate::events::detect_with(
                &t.input,
                &t.walk,
                "best",
                crate::events::SupportSet::HeelToe,
                &Default::default(),
            );
            let score = |r: &Option<Events>, d: &Option<Events>| {
                let (r, d) = (r.as_ref()?, d.clone().unwrap_or_default());
                let mut s = Score::default();
                s.add(r, &d, t.input.rate_hz);
                Some(s)
            };
            TrialScores {
                lab: t.lab.clone(),
                file: t.file.clone(),
                learned_plates: score(&t.plates, &learned),
                learned_visual: score(&t.visual, &learned),
                best_plates: score(&t.plates, &best),
                best_visual: score(&t.visual, &best),
            }
        })
        .collect()
}

fn line(name: &str, s: &Score) -> String {
    let mean = |v: &[f64]| 1000.0 * v.iter().sum::<f64>() / v.len() as f64;
    format!(
        "  {name:<14} {:>4} events  missed {:>5.1} %  spurious {:>3}  HS MAE {:>6.1} ms (bias {:>+6.1})  TO MAE {:>6.1} ms (bias {:>+6.1})\n",
        s.contacts,
        100.0 * s.missing as f64 / s.contacts.max(1) as f64,
        s.spurious,
        s.heel_strike_mae_ms,
        mean(&s.heel_strike_errors_s),
        s.toe_off_mae_ms,
        mean(&s.toe_off_errors_s)
    )
}

/// The leave-one-lab-out report: per trial, then pooled, for both references.
pub fn lolo_text(scores: &[TrialScores]) -> String {
    let mut s = String::from(
        "leave-one-lab-out (each trial detected by the model trained without its lab):\n",
    );
    for t in scores {
        s += &format!("{} [{}]\n", t.file, t.lab);
        for (name, x) in [
            ("learned/plates", &t.learned_plates),
            ("best/plates", &t.best_plates),
            ("learned/events", &t.learned_visual),
            ("best/events", &t.best_visual),
        ] {
            if let Some(x) = x {
                s += &line(name, x);
            }
        }
    }
    s += "pooled over the trials:\n";
    type Pick = fn(&TrialScores) -> &Option<Score>;
    let picks: [(&str, Pick); 4] = [
        ("learned/plates", |t| &t.learned_plates),
        ("best/plates", |t| &t.best_plates),
        ("learned/events", |t| &t.learned_visual),
        ("best/events", |t| &t.best_visual),
    ];
    for (name, pick) in picks {
        s += &line(
            name,
            &pooled(scores.iter().filter_map(|t| pick(t).as_ref())),
        );
    }
    s
}

/// The command: train, report, then write the weights (or, with `check`, compare them with the
/// file's and fail on a difference).
pub fn run(list: &Path, out: Option<&Path>, check: bool) -> Result<()> {
    let (trials, skipped) = training_trials(list)?;
    for (f, why) in &skipped {
        eprintln!("left out {f}: {why}");
    }
    anyhow::ensure!(
        !trials.is_empty(),
        "no trial of {} could be read",
        list.display()
    );
    let weights = crate::events::train::train(&trials, &TrainOptions::default());
    print!("{}", lolo_text(&lolo_scores(&weights, &trials)));
    let inside = in_sample_scores(&weights, &trials);
    println!(
        "in sample (every trial detected by the model trained on all labs, its own included):"
    );
    for (name, pick) in [("learned/plates", 0), ("learned/events", 1)] {
        let all = inside.iter().filter_map(|t| {
            if pick == 0 {
                t.learned_plates.as_ref()
            } else {
                t.learned_visual.as_ref()
            }
        });
        print!("{}", line(name, &pooled(all)));
    }
    let out = out.map_or_else(|| list.with_file_name("weights.json"), Path::to_path_buf);
    let text = serde_json::to_string(&weights)? + "\n";
    if check {
        let old =
            std::fs::read_to_string(&out).with_context(|| format!("reading {}", out.display()))?;
        let old = Weights::from_json(&old).with_context(|| out.display().to_string())?;
        anyhow::ensure!(
            old == weights,
            "{}: the weights differ from the retrained ones",
            out.display()
        );
        println!("{}: reproduced", out.display());
        return Ok(());
    }
    crate::io::write_atomic(&out, text.as_bytes())?;
    println!(
        "wrote {} ({} trials, {} bytes)",
        out.display(),
        trials.len(),
        text.len()
    );
    Ok(())
}
