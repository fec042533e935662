//! Every detector's events for one capture: the kinematic methods on its model, the force
//! plates' contacts, and the visual reference (hand labels beside the trial's file, else the
//! file's own events). Shared by `events`, `events --score` and the tests; the file is opened at
//! the edge (`report::files`), here it is a trial.

use std::collections::BTreeMap;

use serde::Serialize;
use thiserror::Error;

use crate::trial::Trial;

/// Why the events of a capture could not be listed.
#[derive(Debug, Error)]
pub enum SourcesError {
    #[error(transparent)]
    Model(#[from] crate::model::pipeline::ModelError),
    #[error(transparent)]
    Session(#[from] crate::session::SessionError),
    #[error("method '{method}' gave nothing for this file (is there GRF / labels for it?)")]
    NothingFor { method: String },
}

/// Everything the detectors need from one capture.
pub struct EventSources {
    /// The capture: the motion and its ground reactions ([`crate::io::open_capture`]).
    pub trial: Trial,
    pub input: crate::events::Input,
}

impl EventSources {
    /// The detectors' input from the capture's model.
    pub fn of(
        trial: Trial,
        opts: &crate::model::pipeline::ModelOptions,
    ) -> Result<EventSources, crate::model::pipeline::ModelError> {
        let model = crate::model::pipeline::build(&trial, opts)?;
        let input = crate::events::input_from_model(&model, &trial);
        Ok(EventSources { trial, input })
    }
}

/// Hand labels of the session beside the trial's file (`NAME.EXT.locoproof.json`), if there is
/// one; a session that exists but cannot be read is an error (it is said, never taken as no
/// labels). A trial read from no file has none.
pub fn session_labels(
    trial: &Trial,
) -> Result<Option<Vec<crate::session::Label>>, crate::session::SessionError> {
    let Some(path) = trial.path.as_deref().and_then(crate::session::path_beside) else {
        return Ok(None);
    };
    Ok(crate::session::load(&path)?.map(|s| s.labels))
}

/// All methods' events for one capture. An unreadable session beside its file is an error.
pub fn all_events(
    src: &EventSources,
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
        &session_labels(&src.trial)?.unwrap_or_default(),
        &src.trial.events,
    );
    if let Some(v) = visual {
        out.push(("visual".into(), v));
    }
    Ok(out)
}

/// The `events --json` document: each method's events (by name), the support set, the method
/// chosen automatically and the walk.
#[derive(Debug, Serialize)]
pub struct EventsDoc {
    pub methods: BTreeMap<String, crate::events::Events>,
    pub support: &'static str,
    pub chosen: &'static str,
    pub walk: crate::events::Walk,
}

/// The events of `method` ("all" for every one) for one capture.
pub fn events_doc(
    src: &EventSources,
    method: &str,
    support: crate::events::SupportSet,
) -> Result<EventsDoc, SourcesError> {
    let methods: BTreeMap<String, crate::events::Events> = all_events(src, support)?
        .into_iter()
        .filter(|(name, _)| method == "all" || method == name)
        .collect();
    if methods.is_empty() {
        return Err(SourcesError::NothingFor {
            method: method.to_string(),
        });
    }
    let (chosen, _) = crate::events::choose(&src.input);
    Ok(EventsDoc {
        methods,
        support: support.name(),
        chosen,
        walk: src.input.walk(),
    })
}
