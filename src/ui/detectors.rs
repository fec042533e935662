//! The detector comparison panel: the heel strikes and toe offs of every detector beside a
//! reference (the hand labels, or the force plates), the paper's Table-1 scores on this trial
//! ([`crate::events::score::Score`]), and each method's thresholds, editable with instant
//! re-detection.
//!
//! The detectors run on the analysis's own model (its low-passed centres and angles), through
//! [`events::detect_all`] and [`events::from_trial_forces`], as `locoproof events` does. The
//! references are the hand labels, the file's own events and the force plates, each chosen by
//! name: the hand labels are never silently replaced by the file's events (with no labels the
//! panel says so and offers the others). Any row's events can be taken as the hand labels
//! ("use"), replacing them or added where no label is near, as one undoable change.
//! Changing a threshold does not change the analysis itself (it keeps the automatic choice).

use std::time::Instant;

use eframe::egui;

use crate::events::{self, score::Score, Events, Input, SupportSet, Thresholds, Walk};
use crate::session::Label;
use crate::trial::Trial;

/// The name of the force-plate contacts among the methods.
pub const FORCEPLATE: &str = "forceplate";
/// The name of the hand labels among the methods.
pub const VISUAL: &str = "visual";
/// The name of the file's own events (a C3D EVENT group) among the methods.
pub const FILE: &str = "file";

/// What the detections are scored against.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reference {
    /// The hand labels (the session's); none when there are none.
    HandLabels,
    /// The file's own heel strikes and toe offs (its C3D events).
    FileEvents,
    /// Contacts on the force plates (vertical force above the plate threshold).
    ForcePlates,
}

impl Reference {
    pub fn method(self) -> &'static str {
        match self {
            Reference::HandLabels => VISUAL,
            Reference::FileEvents => FILE,
            Reference::ForcePlates => FORCEPLATE,
        }
    }

    /// The reference a trial is first scored against: its hand labels, else its file's events,
    /// else its plates (else the hand labels, which say that there are none).
    pub fn first_for(hand: &[Label], trial: &Trial) -> Reference {
        if !hand.is_empty() {
            Reference::HandLabels
        } else if !events::from_labels(&trial.events).is_empty() {
            Reference::FileEvents
        } else if !trial.ground_reactions.is_empty() {
            Reference::ForcePlates
        } else {
            Reference::HandLabels
        }
    }
}

/// How a row's events become the hand labels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UseMode {
    /// They replace every label.
    Replace,
    /// Each is added unless a label of the same foot and event lies within [`NEAR_S`].
    AddWhereNone,
}

/// "Near" for [`UseMode::AddWhereNone`]: 50 ms, a quarter of the scoring's match window.
pub const NEAR_S: f64 = 0.05;

/// What the panel asked for in one frame.
#[derive(Clone, Debug, Default)]
pub struct Asked {
    /// A time to go to (a click on a method's name goes to its first event).
    pub seek: Option<f64>,
    /// A row's events to take as the hand labels: the method and its events.
    pub use_as_labels: Option<(&'static str, Events)>,
}

/// Both feet's heel strikes and toe offs of `e` as hand labels, in time order.
pub fn labels_of(e: &Events) -> Vec<Label> {
    use crate::session::{Foot, GaitEvent};
    let mut out = Vec::new();
    for (side, f) in [(Foot::Left, &e.left), (Foot::Right, &e.right)] {
        for (event, times) in [
            (GaitEvent::HeelStrike, &f.heel_strike),
            (GaitEvent::ToeOff, &f.toe_off),
        ] {
            out.extend(times.iter().filter(|t| t.is_finite()).map(|&time_s| Label {
                event,
                side,
                time_s,
            }));
        }
    }
    crate::session::sort_labels(&mut out);
    out
}

/// One detector's events on the trial and their score.
#[derive(Clone, Debug)]
pub struct MethodResult {
    pub method: &'static str,
    pub events: Events,
    /// Against the reference; `None` for the reference itself or without a reference.
    pub score: Option<Score>,
}

/// The plates' contacts of `trial` as `locoproof events` takes them, the plates named in
/// `out_of_step` refused (their force keeps no time with the motion).
fn plate_events(
    trial: &Trial,
    out_of_step: &[String],
    force_n: f64,
    input: &Input,
) -> Option<Events> {
    if out_of_step.is_empty() {
        return events::from_trial_forces(trial, force_n, Some(input));
    }
    let mut series = trial.ground_reactions.clone();
    for g in series.iter_mut().filter(|g| out_of_step.contains(&g.name)) {
        g.refuse();
    }
    Some(events::from_force(
        &series,
        &trial.force_plates,
        trial.vertical_axis.unit(),
        force_n,
        Some(input),
    ))
}

/// The detectors' input, built once per analysis.
struct Source {
    input: Input,
    walk: Walk,
    rate_hz: f64,
    /// The plates the analysis found out of step with the motion: no reference here, as in
    /// Table 1 (`report::files::event_sources`).
    out_of_step: Vec<String>,
}

pub struct DetectorPanel {
    pub support: SupportSet,
    pub reference: Reference,
    /// How "use" takes a row's events as the hand labels.
    pub use_mode: UseMode,
    /// Each method's thresholds (only the ones it reads matter): the kinematic methods, then
    /// the force plates.
    pub thresholds: Vec<(&'static str, Thresholds)>,
    /// Methods drawn on the timeline's detector track.
    pub shown: Vec<(&'static str, bool)>,
    /// The last detection: every available method (the reference among them, unscored).
    pub results: Vec<MethodResult>,
    /// Why the scores are missing (no reference, no analysis…).
    pub problem: Option<String>,
    /// Wall time of the last re-detection and scoring, ms.
    pub redetect_ms: f64,
    /// The lab whose held-out model scored the `learned` row: the trial is one the shipped
    /// model was trained on, so its own detection would score in sample (as in Table 1).
    pub learned_held_out: Option<String>,
    source: Option<Source>,
    /// The analysis generation and hand labels the results were computed for.
    computed_for: Option<(u64, Vec<Label>)>,
    dirty: bool,
}

impl Default for DetectorPanel {
    fn default() -> Self {
        let methods = events::METHODS
            .iter()
            .copied()
            .chain([FORCEPLATE, FILE, VISUAL]);
        DetectorPanel {
            support: SupportSet::HeelToe,
            reference: Reference::HandLabels,
            use_mode: UseMode::AddWhereNone,
            thresholds: events::METHODS
                .iter()
                .copied()
                .chain([FORCEPLATE])
                .map(|m| (m, Thresholds::default()))
                .collect(),
            // The hand labels are already on the label track, the file's events on the file's.
            shown: methods.map(|m| (m, m != VISUAL && m != FILE)).collect(),
            results: Vec::new(),
            problem: None,
            redetect_ms: 0.0,
            learned_held_out: None,
            source: None,
            computed_for: None,
            dirty: true,
        }
    }
}

impl DetectorPanel {
    pub fn thresholds_of(&self, method: &str) -> Thresholds {
        self.thresholds
            .iter()
            .find(|(m, _)| *m == method)
            .map_or_else(Thresholds::default, |(_, t)| *t)
    }

    pub fn thresholds_mut(&mut self, method: &str) -> Option<&mut Thresholds> {
        self.dirty = true;
        self.thresholds
            .iter_mut()
            .find(|(m, _)| *m == method)
            .map(|(_, t)| t)
    }

    pub fn is_shown(&self, method: &str) -> bool {
        self.shown.iter().any(|(m, s)| *m == method && *s)
    }

    pub fn result(&self, method: &str) -> Option<&MethodResult> {
        self.results.iter().find(|r| r.method == method)
    }

    /// The reference's events, when there are any.
    pub fn reference_events(&self) -> Option<&Events> {
        self.result(self.reference.method()).map(|r| &r.events)
    }

    /// Asks for a re-detection at the next [`Self::refresh`].
    pub fn invalidate(&mut self) {
        self.dirty = true;
    }

    /// Brings the results up to date with the trial on screen: the detectors' input is rebuilt
    /// when the analysis changed (`generation`), the events when a threshold, the support set,
    /// the reference or the hand labels changed. `true` when it re-detected.
    pub fn refresh(
        &mut self,
        trial: &Trial,
        analysis: Option<&crate::dynamics::analysis::Analysis>,
        generation: u64,
        hand: &[Label],
    ) -> bool {
        let up_to_date = self
            .computed_for
            .as_ref()
            .is_some_and(|(g, h)| *g == generation && h.as_slice() == hand);
        if up_to_date && !self.dirty {
            return false;
        }
        if self
            .computed_for
            .as_ref()
            .is_none_or(|(g, _)| *g != generation)
        {
            self.source = analysis.map(|a| {
                let input = events::input_from_model(&a.model, trial);
                Source {
                    walk: input.walk(),
                    input,
                    rate_hz: trial.point_rate_hz,
                    out_of_step: a.validation.plates_out_of_step.clone(),
                }
            });
        }
        self.computed_for = Some((generation, hand.to_vec()));
        self.dirty = false;
        self.detect(trial, hand);
        true
    }

    /// Runs every detector and scores it against the reference.
    fn detect(&mut self, trial: &Trial, hand: &[Label]) {
        let started = Instant::now();
        self.results.clear();
        self.problem = None;
        let Some(src) = &self.source else {
            // No model: the kinematic detectors cannot run, but the plates' contacts (where a
            // record names its foot) and the file's or hand's events are still shown.
            self.problem = Some(
                "no model of this trial: the kinematic detectors need one; the plates' contacts are on the track's plates row".into(),
            );
            let force_n = self
                .thresholds
                .iter()
                .find(|(m, _)| *m == FORCEPLATE)
                .map_or_else(Thresholds::default, |(_, t)| *t)
                .force_n;
            if let Some(e) = events::from_trial_forces(trial, force_n, None) {
                self.results.push(MethodResult {
                    method: FORCEPLATE,
                    events: e,
                    score: None,
                });
            }
            for (method, e) in references(hand, trial) {
                self.results.push(MethodResult {
                    method,
                    events: e,
                    score: None,
                });
            }
            self.redetect_ms = started.elapsed().as_secs_f64() * 1e3;
            return;
        };
        let thresholds = self.thresholds.clone();
        let of = |m: &str| {
            thresholds
                .iter()
                .find(|(n, _)| *n == m)
                .map_or_else(Thresholds::default, |(_, t)| *t)
        };
        let mut all: Vec<(&'static str, Events)> =
            events::detect_all(&src.input, &src.walk, self.support, of);
        if let Some(e) = plate_events(trial, &src.out_of_step, of(FORCEPLATE).force_n, &src.input) {
            all.push((FORCEPLATE, e));
        }
        all.extend(references(hand, trial));
        let reference = self.reference.method();
        let refe = all.iter().find(|(m, _)| *m == reference).map(|(_, e)| e);
        if refe.is_none() {
            self.problem = Some(match self.reference {
                Reference::HandLabels => {
                    "no hand labels: label with Q W O P or take a row's events as labels (use), or score against the file's events or the force plates".into()
                }
                Reference::FileEvents => {
                    "the file has no heel strike or toe off of a known foot among its events".into()
                }
                Reference::ForcePlates => "this trial has no force plates".into(),
            });
        }
        // A trial the learned detector was trained on: its row scored by the model that left
        // its lab out (its events, for "use", stay the shipped model's).
        let held_out = events::learned::shipped().ok().and_then(|w| {
            let (model, lab) = w.model_for(&events::learned::fingerprint(trial));
            let lab = lab?.to_string();
            Some((lab, events::learned::detect(&src.input, &src.walk, model)?))
        });
        self.learned_held_out = held_out.as_ref().map(|(lab, _)| lab.clone());
        self.results = all
            .iter()
            .map(|(m, e)| MethodResult {
                method: m,
                events: e.clone(),
                score: refe.filter(|_| *m != reference).map(|r| {
                    let scored = match &held_out {
                        Some((_, h)) if *m == "learned" => h,
                        _ => e,
                    };
                    let mut s = Score::default();
                    s.add(r, scored, src.rate_hz);
                    s
                }),
            })
            .collect();
        self.redetect_ms = started.elapsed().as_secs_f64() * 1e3;
    }

    /// Fits `method`'s heel-strike and toe-off thresholds to the reference on this trial
    /// ([`events::score::fit_thresholds`]); `best` takes the heel-strike threshold of `speed`.
    pub fn fit(&mut self, method: &str) -> Result<(), String> {
        let src = self.source.as_ref().ok_or("no analysis")?;
        let refe = self
            .reference_events()
            .ok_or("no reference to fit to")?
            .clone();
        let fitted = if method == "best" { "speed" } else { method };
        let (hs, to) = events::score::fit_thresholds(&src.input, &refe, fitted, self.support)
            .ok_or_else(|| format!("{method} has no thresholds to fit"))?;
        let t = self
            .thresholds_mut(method)
            .ok_or_else(|| format!("unknown method {method}"))?;
        match method {
            "speed" => {
                t.speed_heel_strike_m_s = hs;
                t.speed_toe_off_m_s = to;
            }
            "best" => t.speed_heel_strike_m_s = hs,
            _ => {
                t.height_heel_strike = hs;
                t.height_toe_off = to;
            }
        }
        Ok(())
    }

    /// The panel: reference and support choice, the score table (a row's events can be taken
    /// as the hand labels), the thresholds. `has_plates`, `has_file_events`: which references
    /// the trial has.
    pub fn ui(&mut self, ui: &mut egui::Ui, has_plates: bool, has_file_events: bool) -> Asked {
        let mut asked = Asked::default();
        ui.strong("Detector comparison");
        let before = (self.reference, self.support);
        ui.horizontal_wrapped(|ui| {
            ui.label("reference");
            ui.radio_value(&mut self.reference, Reference::HandLabels, "hand labels")
                .on_hover_text("the session's hand labels only (never the file's events)");
            ui.add_enabled_ui(has_file_events, |ui| {
                ui.radio_value(&mut self.reference, Reference::FileEvents, "file's events")
                    .on_disabled_hover_text(
                        "the file has no heel strike or toe off of a known foot",
                    );
            });
            ui.add_enabled_ui(has_plates, |ui| {
                ui.radio_value(&mut self.reference, Reference::ForcePlates, "force plates")
                    .on_disabled_hover_text("this trial has no force plates");
            });
        });
        ui.horizontal(|ui| {
            let label = ui.label("support points");
            egui::ComboBox::from_id_salt("support_set")
                .selected_text(self.support.name())
                .show_ui(ui, |ui| {
                    for s in SupportSet::ALL {
                        ui.selectable_value(&mut self.support, s, s.name());
                    }
                })
                .response
                .labelled_by(label.id);
        });
        if (self.reference, self.support) != before {
            self.dirty = true;
        }
        if let Some(p) = &self.problem {
            ui.colored_label(egui::Color32::from_rgb(255, 170, 90), p);
        }
        if let Some(lab) = &self.learned_held_out {
            ui.label(
                egui::RichText::new(format!(
                    "learned: trained on this trial, so scored by its model without the lab {lab} (out of sample)"
                ))
                .small()
                .weak(),
            );
        }
        if let Some(src) = self.source.as_ref().filter(|s| !s.out_of_step.is_empty()) {
            ui.label(
                egui::RichText::new(format!(
                    "forceplate: {} left out, out of step with the motion (the verdict's plates_keep_time_with_the_motion)",
                    src.out_of_step.join(", ")
                ))
                .small()
                .weak(),
            );
        }
        let reference_count = self.reference_events().map_or(0, Events::count);
        ui.label(
            egui::RichText::new(format!(
                "{} against the {}; re-detection and scoring of {}: {:.2} ms",
                super::count(reference_count, "reference event", None),
                match self.reference {
                    Reference::HandLabels => "hand labels",
                    Reference::FileEvents => "file's events",
                    Reference::ForcePlates => "force plates",
                },
                super::count(self.results.len(), "method", None),
                self.redetect_ms
            ))
            .small()
            .weak(),
        );
        self.use_mode_ui(ui);
        self.table_ui(ui, &mut asked);
        ui.add_space(4.0);
        self.thresholds_ui(ui);
        asked
    }

    /// How "use" takes a row's events as the hand labels.
    fn use_mode_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.label("use as labels:");
            ui.radio_value(&mut self.use_mode, UseMode::AddWhereNone, "add where none is near")
                .on_hover_text(format!(
                    "each event becomes a label unless a label of the same foot and event lies within {:.0} ms",
                    NEAR_S * 1e3
                ));
            ui.radio_value(&mut self.use_mode, UseMode::Replace, "replace all labels")
                .on_hover_text("the row's events replace every hand label (Ctrl+Z brings them back)");
        });
    }

    fn table_ui(&mut self, ui: &mut egui::Ui, asked: &mut Asked) {
        let dash = || "–".to_string();
        let ms = |v: f64| {
            if v.is_finite() {
                format!("{v:.1}")
            } else {
                dash()
            }
        };
        egui::Grid::new("detector_scores")
            // No stripes: their fills under the text cost 4–6 ms a frame on a software renderer.
            .striped(false)
            .num_columns(9)
            .spacing([10.0, 3.0])
            .show(ui, |ui| {
                table_header_ui(ui);
                let best = self
                    .results
                    .iter()
                    .filter_map(|r| r.score.as_ref().map(|s| (r.method, s)))
                    .filter(|(_, s)| s.mean_abs_error_ms.is_finite())
                    .min_by(|a, b| {
                        (a.1.failures, a.1.mean_abs_error_ms)
                            .partial_cmp(&(b.1.failures, b.1.mean_abs_error_ms))
                            .unwrap_or(std::cmp::Ordering::Equal)
                    })
                    .map(|(m, _)| m);
                for r in &self.results {
                    // First, so that a narrow panel does not hide it.
                    if r.method != VISUAL && !r.events.is_empty() {
                        let name = format!("use {} as labels", r.method);
                        let button = ui.small_button("use").on_hover_text(&name);
                        button.widget_info(|| {
                            egui::WidgetInfo::labeled(egui::Role::Button, true, &name)
                        });
                        if button.clicked() {
                            asked.use_as_labels = Some((r.method, r.events.clone()));
                        }
                    } else {
                        ui.label("");
                    }
                    let name = egui::RichText::new(r.method).monospace();
                    let name = if Some(r.method) == best {
                        name.color(egui::Color32::LIGHT_GREEN)
                    } else {
                        name
                    };
                    let first = [&r.events.left, &r.events.right]
                        .iter()
                        .flat_map(|f| f.heel_strike.iter().chain(&f.toe_off))
                        .copied()
                        .fold(f64::INFINITY, f64::min);
                    if ui
                        .add(egui::Button::new(name).frame(false))
                        .on_hover_text(format!(
                            "{}: left {} HS / {} TO, right {} HS / {} TO",
                            r.method,
                            r.events.left.heel_strike.len(),
                            r.events.left.toe_off.len(),
                            r.events.right.heel_strike.len(),
                            r.events.right.toe_off.len()
                        ))
                        .clicked()
                        && first.is_finite()
                    {
                        asked.seek = Some(first);
                    }
                    match &r.score {
                        Some(s) => {
                            ui.label(format!("{}/{}", s.errors_s.len(), s.contacts));
                            let fail = ui.label(s.failures.to_string());
                            fail.on_hover_text(format!(
                                "{} missed, {} spurious",
                                s.missing, s.spurious
                            ));
                            ui.label(ms(s.mean_abs_error_ms));
                            ui.label(ms(s.heel_strike_mae_ms));
                            ui.label(ms(s.toe_off_mae_ms));
                            ui.label(ms(sd_abs_ms(&s.errors_s)));
                        }
                        None if r.method == self.reference.method() => {
                            ui.label(super::count(r.events.count(), "event", None));
                            ui.label("reference");
                            for _ in 0..4 {
                                ui.label("");
                            }
                        }
                        None => {
                            for _ in 0..6 {
                                ui.label(dash());
                            }
                        }
                    }
                    if let Some((_, shown)) = self.shown.iter_mut().find(|(m, _)| *m == r.method) {
                        let label = format!("show {} on the timeline", r.method);
                        ui.checkbox(shown, "")
                            .on_hover_text(&label)
                            .widget_info(|| {
                                egui::WidgetInfo::selected(
                                    egui::Role::CheckBox,
                                    true,
                                    *shown,
                                    &label,
                                )
                            });
                    } else {
                        ui.label("");
                    }
                    ui.end_row();
                }
            });
    }

    fn thresholds_ui(&mut self, ui: &mut egui::Ui) {
        ui.strong("Thresholds")
            .on_hover_text("Table 2 defaults; every change re-detects at once");
        let mut fit = None;
        let mut changed = false;
        egui::Grid::new("detector_thresholds")
            .num_columns(6)
            .spacing([6.0, 3.0])
            .show(ui, |ui| {
                for (method, t) in &mut self.thresholds {
                    match *method {
                        "speed" => {
                            ui.monospace("speed");
                            changed |=
                                edit(ui, "speed HS <", &mut t.speed_heel_strike_m_s, SPEED_M_S);
                            changed |= edit(ui, "speed TO >", &mut t.speed_toe_off_m_s, SPEED_M_S);
                        }
                        "height" => {
                            ui.monospace("height");
                            let mut hs = t.height_heel_strike * 100.0;
                            let mut to = t.height_toe_off * 100.0;
                            if edit(ui, "height HS <", &mut hs, HEIGHT_PERCENT) {
                                t.height_heel_strike = hs / 100.0;
                                changed = true;
                            }
                            if edit(ui, "height TO >", &mut to, HEIGHT_PERCENT) {
                                t.height_toe_off = to / 100.0;
                                changed = true;
                            }
                        }
                        "best" => {
                            ui.monospace("best");
                            changed |=
                                edit(ui, "best HS <", &mut t.speed_heel_strike_m_s, SPEED_M_S);
                            ui.label(egui::RichText::new("TO by zeni").weak());
                            ui.label("");
                        }
                        FORCEPLATE => {
                            ui.monospace(FORCEPLATE);
                            changed |= edit(ui, "plates >", &mut t.force_n, FORCE_N);
                            ui.label("");
                            ui.label("");
                        }
                        _ => continue,
                    }
                    if matches!(*method, "speed" | "height" | "best")
                        && ui
                            .button(format!("Fit {method}"))
                            .on_hover_text(
                                "the thresholds that best fit the reference on this trial",
                            )
                            .clicked()
                    {
                        fit = Some(*method);
                    }
                    ui.end_row();
                }
            });
        ui.label(
            egui::RichText::new(
                "HS < : a heel strike when the value falls below; TO > : a toe off when it rises above. \
config, zeni and oconnor have no threshold (extrema).",
            )
            .small()
            .weak(),
        );
        if ui.button("Table 2 defaults").clicked() {
            for (_, t) in &mut self.thresholds {
                *t = Thresholds::default();
            }
            changed = true;
        }
        if changed {
            self.dirty = true;
        }
        if let Some(m) = fit {
            if let Err(e) = self.fit(m) {
                self.problem = Some(format!("cannot fit {m}: {e}"));
            }
        }
    }
}

/// The score table's header row, each column's meaning on hover.
fn table_header_ui(ui: &mut egui::Ui) {
    for (head, tip) in [
        (
            "labels",
            "use: take this row's events as the hand labels (see \"use as labels\" above); then move, delete or add labels on the timeline",
        ),
        ("method", "click: go to its first event"),
        (
            "found",
            "reference events matched within 200 ms / reference events",
        ),
        (
            "fail",
            "failures: reference events missed + detections with no reference event",
        ),
        ("err ms", "mean absolute error, ms"),
        ("HS ms", "heel strikes: mean absolute error, ms"),
        ("TO ms", "toe offs: mean absolute error, ms"),
        (
            "S.D. ms",
            "standard deviation of the absolute errors, ms (the command line's \
             events --score also gives them in frames)",
        ),
        ("track", "draw on the timeline"),
    ] {
        ui.strong(head).on_hover_text(tip);
    }
    ui.end_row();
}

/// The references beside the detectors: the hand labels and the file's own events, each when
/// there are any.
fn references(hand: &[Label], trial: &Trial) -> Vec<(&'static str, Events)> {
    let mut out = Vec::new();
    let labels = events::from_session_labels(hand);
    if !labels.is_empty() {
        out.push((VISUAL, labels));
    }
    let file = events::from_labels(&trial.events);
    if !file.is_empty() {
        out.push((FILE, file));
    }
    out
}

/// A threshold editor's range, drag step and unit.
struct Edit {
    range: std::ops::RangeInclusive<f64>,
    step: f64,
    suffix: &'static str,
}

const SPEED_M_S: Edit = Edit {
    range: 0.02..=4.0,
    step: 0.01,
    suffix: " m/s",
};
const HEIGHT_PERCENT: Edit = Edit {
    range: 0.5..=80.0,
    step: 0.1,
    suffix: " %",
};
const FORCE_N: Edit = Edit {
    range: 1.0..=400.0,
    step: 0.5,
    suffix: " N",
};

/// A label and its value editor (named by the label for accessibility); `true` when changed.
fn edit(ui: &mut egui::Ui, name: &str, v: &mut f64, e: Edit) -> bool {
    let label = ui.label(name);
    ui.add(
        egui::DragValue::new(v)
            .range(e.range)
            .speed(e.step)
            .max_decimals(3)
            .suffix(e.suffix),
    )
    .labelled_by(label.id)
    .changed()
}

/// The standard deviation of the absolute errors (seconds) in ms, as Table 1's S.D. (population
/// form, as the core's `sd_frames`); NaN without errors.
pub fn sd_abs_ms(errors_s: &[f64]) -> f64 {
    if errors_s.is_empty() {
        return f64::NAN;
    }
    let n = errors_s.len() as f64;
    let m = errors_s.iter().map(|e| e.abs()).sum::<f64>() / n;
    let v = errors_s.iter().map(|e| (e.abs() - m).powi(2)).sum::<f64>() / n;
    v.sqrt() * 1000.0
}
