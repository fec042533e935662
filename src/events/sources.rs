//! Every detector's events for one trial file: the kinematic methods on its model, the force
//! plates' contacts, and the visual reference (hand labels beside the file, else the file's own
//! events). Shared by `events`, `events --score` and the tests.

use std::path::Path;

use anyhow::Result;
use serde_json::{json, Value};

use crate::io::{self, OpenOptions};
use crate::trial::Trial;

/// Everything the detectors need from one trial file.
pub struct EventSources {
    /// The capture: the motion and its ground reactions ([`io::open_capture`]).
    pub trial: Trial,
    pub input: crate::events::Input,
}

pub fn event_sources(
    file: &Path,
    grf: Option<&Path>,
    opts: &crate::model::pipeline::ModelOptions,
) -> Result<EventSources> {
    let trial = io::open_capture(file, grf, &OpenOptions::default())?;
    let model = crate::model::pipeline::build(&trial, opts)?;
    let input = crate::events::input_from_model(&model, &trial);
    Ok(EventSources { trial, input })
}

/// Hand labels of a session file beside the trial (`NAME.EXT.locoproof.json`), if there is one;
/// a session that exists but cannot be read is an error (it is said, never taken as no labels).
pub fn session_labels(
    file: &Path,
) -> Result<Option<Vec<crate::session::Label>>, crate::session::SessionError> {
    let Some(path) = crate::session::path_beside(file) else {
        return Ok(None);
    };
    Ok(crate::session::load(&path)?.map(|s| s.labels))
}

/// All methods' events for one file. An unreadable session beside it is an error.
pub fn all_events(
    src: &EventSources,
    file: &Path,
    support: crate::events::SupportSet,
) -> Result<Vec<(String, crate::events::Events)>, crate::session::SessionError> {
    use crate::events;
    let thr = events::Thresholds::default();
    let walk = src.input.walk();
    let mut out: Vec<(String, events::Events)> =
        events::detect_all(&src.input, &walk, support, |_| thr)
            .into_iter()
            .map(|(m, e)| (m.to_string(), e))
            .collect();
    if let Some(e) = events::from_trial_forces(&src.trial, thr.force_n, Some(&src.input)) {
        out.push(("forceplate".into(), e));
    }
    let visual = events::visual_reference(
        &session_labels(file)?.unwrap_or_default(),
        &src.trial.events,
    );
    if let Some(v) = visual {
        out.push(("visual".into(), v));
    }
    Ok(out)
}

/// The `events --json` document.
pub fn events_json(
    file: &Path,
    grf: Option<&Path>,
    method: &str,
    support: crate::events::SupportSet,
    opts: &crate::model::pipeline::ModelOptions,
) -> Result<Value> {
    let src = event_sources(file, grf, opts)?;
    let all = all_events(&src, file, support)?;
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
