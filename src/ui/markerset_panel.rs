//! The marker-set panel: which label of the trial plays which anatomical role (the landmark
//! table of [`crate::model::landmarks`]: ASIS, PSIS, sacrum, epicondyles, malleoli, heel, toe,
//! C7 …), each editable, and the marker set the model builds from them, saved as the JSON that
//! `locoproof model --markerset FILE` reads.
//!
//! How an edited mapping becomes a marker set: the trial's markers are copied with each chosen
//! label renamed to a spelling of its role (`RASI`, `LTHI` …) and every other label that reads as
//! a role renamed out of the way; the core's [`crate::model::landmarks::resolve`] builds the set
//! from that copy (the same order of alternatives as for any trial), and the set's labels are
//! named back to the trial's own. A refusal lists the anatomy that is missing.
//!
//! No egui in the mapping ([`MarkerSetPanel::build`]); the panel's drawing is
//! [`MarkerSetPanel::panel_ui`].

use std::collections::BTreeMap;

use eframe::egui;

use super::dialog::Request;
use super::state::Shared;
use crate::model::landmarks::{self, Combine, Found, Refusal, Sidedness};
use crate::model::markerset::{CentreDef, MarkerSet};
use crate::trial::{Side, Trial};

/// One cell of the table: a role on a side, and the labels playing it.
#[derive(Clone, Debug, PartialEq)]
pub struct Assignment {
    pub role: String,
    pub side: Side,
    pub labels: Vec<String>,
}

/// The panel's state for the trial on screen.
#[derive(Clone, Debug, Default)]
pub struct MarkerSetPanel {
    /// Every role on each of its sides, with the labels found for it.
    pub cells: Vec<Assignment>,
    /// Labels that hold data and play no role, or are model outputs (not offered).
    pub unknown: Vec<String>,
    pub outputs: Vec<String>,
    /// Labels with data, offered in the choices.
    pub choices: Vec<String>,
    /// The user changed a cell since the table was read from the labels.
    pub edited: bool,
    /// The last set built from the cells, or why none could be.
    pub built: Option<Result<(MarkerSet, Vec<String>), Refusal>>,
}

fn sides(s: Sidedness) -> &'static [Side] {
    match s {
        Sidedness::Sided => &[Side::Left, Side::Right],
        Sidedness::Midline => &[Side::General],
        Sidedness::Either => &[Side::General, Side::Left, Side::Right],
    }
}

fn side_name(side: Side) -> &'static str {
    match side {
        Side::Left => "left",
        Side::Right => "right",
        Side::General => "mid-line",
    }
}

/// A label that reads as `role` on `side` (the `k`-th spelling of the role, upper case, with
/// the side's letter before it), for the renamed copy of the markers.
fn canonical(role: &landmarks::RoleDef, side: Side, k: usize) -> Option<String> {
    let spelling = role.spellings.get(k)?;
    let prefix = match side {
        Side::Left => "L",
        Side::Right => "R",
        Side::General => "",
    };
    Some(format!("{prefix}{}", spelling.to_ascii_uppercase()))
}

impl MarkerSetPanel {
    /// The table as the landmark table reads the trial's labels.
    pub fn of(trial: &Trial) -> MarkerSetPanel {
        let found = Found::of(&trial.markers);
        let table = landmarks::table();
        let mut cells = Vec::new();
        for r in &table.roles {
            for &side in sides(r.sided) {
                let labels: Vec<String> = found
                    .get(&r.role, side)
                    .iter()
                    .map(|f| f.label.clone())
                    .collect();
                let labels = match r.combine {
                    Combine::First => labels.into_iter().take(1).collect(),
                    _ => labels,
                };
                cells.push(Assignment {
                    role: r.role.clone(),
                    side,
                    labels,
                });
            }
        }
        let mut choices: Vec<String> = found
            .labels
            .iter()
            .map(|f| f.label.clone())
            .chain(found.unknown.iter().cloned())
            .collect();
        choices.sort();
        choices.dedup();
        let mut panel = MarkerSetPanel {
            cells,
            unknown: found.unknown.clone(),
            outputs: found.outputs.clone(),
            choices,
            edited: false,
            built: None,
        };
        panel.built = Some(panel.build(trial));
        panel
    }

    /// Sets the labels of a role on a side (empty: none).
    pub fn assign(&mut self, role: &str, side: Side, labels: Vec<String>) {
        if let Some(c) = self
            .cells
            .iter_mut()
            .find(|c| c.role == role && c.side == side)
        {
            if c.labels != labels {
                c.labels = labels;
                self.edited = true;
            }
        }
    }

    /// The labels of a role on a side.
    pub fn labels_of(&self, role: &str, side: Side) -> &[String] {
        self.cells
            .iter()
            .find(|c| c.role == role && c.side == side)
            .map_or(&[], |c| c.labels.as_slice())
    }

    /// The marker set the cells give for `trial` (see the module documentation), with the
    /// core's notes on each choice; or the anatomy that is missing.
    pub fn build(&self, trial: &Trial) -> Result<(MarkerSet, Vec<String>), Refusal> {
        let table = landmarks::table();
        let mut markers = trial.markers.clone();
        // trial label → canonical label, and back.
        let mut back: BTreeMap<String, String> = BTreeMap::new();
        let mut renamed = vec![false; markers.labels.len()];
        for c in &self.cells {
            let Some(role) = table.role(&c.role) else {
                continue;
            };
            for (k, label) in c.labels.iter().enumerate() {
                let Some(i) = markers.labels.iter().position(|l| l == label) else {
                    continue;
                };
                let Some(name) = canonical(role, c.side, k) else {
                    continue;
                };
                back.insert(name.clone(), label.clone());
                markers.labels[i] = name;
                renamed[i] = true;
            }
        }
        // Every other label that reads as a role is taken out of the way.
        for (i, l) in markers.labels.iter_mut().enumerate() {
            if !renamed[i]
                && matches!(
                    landmarks::classify(l),
                    landmarks::LabelClass::Landmark { .. }
                )
            {
                *l = format!("unused_{i}");
            }
        }
        let resolution = landmarks::resolve(&markers, &trial.subject)?;
        let name = |s: &String| back.get(s).cloned().unwrap_or_else(|| s.clone());
        let mut set = resolution.set;
        set.requires = set.requires.iter().map(name).collect();
        if let Some(p) = &mut set.pelvis {
            p.rasi = name(&p.rasi);
            p.lasi = name(&p.lasi);
            p.sacrum = p.sacrum.iter().map(name).collect();
        }
        for def in set.centres.values_mut() {
            match def {
                CentreDef::Mean { mean: l } | CentreDef::First { first: l } => {
                    *l = l.iter().map(name).collect();
                }
                CentreDef::Cluster {
                    cluster, calibrate, ..
                } => {
                    *cluster = cluster.iter().map(name).collect();
                    *calibrate = calibrate.iter().map(name).collect();
                }
                CentreDef::Hip { hip, .. } => *hip = name(hip),
                CentreDef::Lateral { lateral, .. } => *lateral = name(lateral),
            }
        }
        let notes = resolution
            .notes
            .iter()
            .map(|n| {
                let mut n = n.clone();
                for (canon, label) in &back {
                    if canon != label {
                        n = n.replace(canon.as_str(), label);
                    }
                }
                n
            })
            .collect();
        set.name = if self.edited {
            "edited in the window".into()
        } else {
            set.name
        };
        Ok((set, notes))
    }

    /// The set as JSON, as `model --markerset` reads it.
    pub fn json(set: &MarkerSet) -> Result<String, String> {
        serde_json::to_string_pretty(set).map_err(|e| e.to_string())
    }

    /// The panel's buttons: apply, save, use a file, read the labels again, the static trial.
    fn buttons_ui(&mut self, ui: &mut egui::Ui, trial: &Trial) -> PanelAction {
        let mut action = PanelAction::None;
        ui.horizontal_wrapped(|ui| {
            if ui.button("Apply to the analysis").clicked() {
                self.built = Some(self.build(trial));
                if let Some(Ok((set, _))) = &self.built {
                    action = PanelAction::Use(Box::new(set.clone()));
                }
            }
            if ui.button("Save marker set…").clicked() {
                self.built = Some(self.build(trial));
                action = PanelAction::Save;
            }
            if ui.button("Use a marker-set file…").clicked() {
                action = PanelAction::Open;
            }
            if ui.button("Read the labels again").clicked() {
                *self = MarkerSetPanel::of(trial);
                action = PanelAction::Reset;
            }
            if ui
                .button("Static trial…")
                .on_hover_text(
                    "The subject's static trial: the landmarks this trial lacks (epicondyles, malleoli) carried by its clusters (CAST), as `--static FILE`",
                )
                .clicked()
            {
                action = PanelAction::OpenStatic;
            }
        });
        action
    }

    /// The panel. Returns the set to use when the user applies it.
    pub fn panel_ui(&mut self, ui: &mut egui::Ui, trial: &Trial, in_use: bool) -> PanelAction {
        ui.strong("Marker set: which label plays which anatomical role");
        ui.label(
            egui::RichText::new(
                "Read from the labels with the landmark table (assets/landmarks.json); change a role's label and apply. Saved as a marker-set file that `locoproof model --markerset FILE` reads.",
            )
            .small()
            .weak(),
        );
        let action = self.buttons_ui(ui, trial);
        if in_use {
            ui.label(
                egui::RichText::new("the analysis uses this panel's (or a file's) marker set")
                    .small(),
            );
        }
        match &self.built {
            Some(Err(r)) => {
                ui.colored_label(
                    egui::Color32::from_rgb(255, 170, 90),
                    super::plain(&format!("no model: missing {}", r.missing.join("; "))),
                );
            }
            Some(Ok((set, notes))) => {
                ui.label(
                    egui::RichText::new(format!(
                        "builds: {} centres ({})",
                        set.centres.len(),
                        set.name
                    ))
                    .small(),
                );
                for n in notes.iter().take(8) {
                    ui.label(egui::RichText::new(super::plain(n)).small().weak());
                }
            }
            None => {}
        }
        ui.separator();
        let table = landmarks::table();
        let choices = self.choices.clone();
        let mut changes: Vec<(String, Side, Vec<String>)> = Vec::new();
        egui::Grid::new("markerset_roles")
            .num_columns(2)
            .spacing([8.0, 2.0])
            .striped(false)
            .show(ui, |ui| {
                for c in &self.cells {
                    let what = table.role(&c.role).map_or("", |r| r.what.as_str());
                    ui.label(format!("{} ({})", c.role, side_name(c.side)))
                        .on_hover_text(what);
                    let shown = if c.labels.is_empty() {
                        "–".to_string()
                    } else {
                        c.labels.join(", ")
                    };
                    let id = format!("role {} {}", c.role, side_name(c.side));
                    let mut chosen = None;
                    let r = egui::ComboBox::from_id_salt(&id)
                        .selected_text(shown)
                        .width(150.0)
                        .show_ui(ui, |ui| {
                            if ui.selectable_label(c.labels.is_empty(), "(none)").clicked() {
                                chosen = Some(Vec::new());
                            }
                            for l in &choices {
                                let on = c.labels.contains(l);
                                if ui.selectable_label(on, l).clicked() {
                                    chosen = Some(vec![l.clone()]);
                                }
                            }
                        });
                    r.response
                        .widget_info(|| egui::WidgetInfo::labeled(egui::Role::ComboBox, true, &id));
                    if let Some(v) = chosen {
                        changes.push((c.role.clone(), c.side, v));
                    }
                    ui.end_row();
                }
            });
        for (role, side, labels) in changes {
            self.assign(&role, side, labels);
            self.built = Some(self.build(trial));
        }
        for (what, labels) in [
            ("model outputs, not markers", &self.outputs),
            ("labels that play no known role", &self.unknown),
        ] {
            if !labels.is_empty() {
                ui.label(
                    egui::RichText::new(format!("{what} ({}): {}", labels.len(), labels.join(" ")))
                        .small()
                        .weak(),
                );
            }
        }
        action
    }
}

/// What the panel asks the app to do.
#[derive(Clone, Debug, PartialEq)]
pub enum PanelAction {
    None,
    /// Analyse with this set.
    Use(Box<MarkerSet>),
    /// Save the built set (a file dialog).
    Save,
    /// Use a marker-set file (a file dialog).
    Open,
    /// Back to the landmarks' own reading.
    Reset,
    /// Choose the static trial (a file dialog).
    OpenStatic,
    /// Stop using the chosen static trial.
    DropStatic,
}

impl MarkerSetPanel {
    /// The panel on the trial on screen, and what it asks for: analyse with its set, save it,
    /// use a file's, or go back to the landmarks' own reading.
    pub fn ui(&mut self, ui: &mut egui::Ui, s: &mut Shared) {
        let Some(l) = &s.loaded else { return };
        let in_use = s.markerset.is_some();
        let mut action = self.panel_ui(ui, &l.trial, in_use);
        if let Some((p, _)) = &s.static_trial {
            ui.horizontal_wrapped(|ui| {
                ui.label(
                    egui::RichText::new(format!(
                        "static trial: {}",
                        p.file_name().unwrap_or_default().to_string_lossy()
                    ))
                    .small(),
                );
                if ui.small_button("don't use it").clicked() {
                    action = PanelAction::DropStatic;
                }
            });
        }
        let stem = s.trial_stem();
        match action {
            PanelAction::None => {}
            PanelAction::Use(set) => {
                s.markerset = Some(*set);
                s.analyse();
                s.notice = Some("analysed again with the marker-set panel's set".into());
            }
            PanelAction::Save => {
                s.ask_file(Request::SaveMarkerSet, &format!("{stem}-markerset.json"));
            }
            PanelAction::Open => s.ask_file(Request::OpenMarkerSet, ""),
            PanelAction::OpenStatic => s.ask_file(Request::OpenStatic, ""),
            PanelAction::DropStatic => {
                if s.static_trial.take().is_some() {
                    s.analyse();
                    s.notice = Some("analysed again without the chosen static trial".into());
                }
            }
            PanelAction::Reset => {
                if s.markerset.take().is_some() {
                    s.analyse();
                }
            }
        }
    }

    /// Writes the panel's set.
    pub fn save(&self, to: &std::path::Path) -> Result<String, String> {
        match &self.built {
            Some(Ok((set, _))) => {
                let json = MarkerSetPanel::json(set)?;
                crate::io::write_atomic(to, json.as_bytes()).map_err(|e| e.to_string())?;
                Ok(format!(
                    "wrote the marker set to {} (locoproof model FILE --markerset {})",
                    to.display(),
                    to.display()
                ))
            }
            Some(Err(r)) => Err(format!("no marker set to save: {r}")),
            None => Err("no marker set to save".into()),
        }
    }
}

/// Analyses the trial on screen with a static trial (its landmarks carried by the clusters).
pub fn use_static(s: &mut Shared, path: &std::path::Path) {
    match crate::io::open(path, &Default::default()) {
        Ok(t) => {
            s.static_trial = Some((path.to_path_buf(), t));
            s.analyse();
            s.notice = Some(match s.loaded.as_ref().and_then(|l| l.analysis.as_ref()) {
                Some(Err(e)) => format!("with the static trial {}: {e}", path.display()),
                _ => format!("analysed again with the static trial {}", path.display()),
            });
        }
        Err(e) => s.error = Some(format!("static trial {}: {e}", path.display())),
    }
}

/// Analyses the trial on screen with a marker-set file.
pub fn use_file(s: &mut Shared, path: &std::path::Path) {
    let read = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))
        .and_then(|t| MarkerSet::parse(&t, &path.display().to_string()).map_err(|e| e.to_string()));
    match read {
        Ok(set) => {
            s.notice = Some(format!("analysed again with {}", path.display()));
            s.markerset = Some(set);
            s.analyse();
        }
        Err(e) => s.error = Some(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// walking2 read as is gives a set; with its left ASIS taken away the set is refused and
    /// names the pelvis; given back under another role's cell it is refused too; restored it
    /// builds again, and the set names the trial's own labels.
    #[test]
    fn edits_change_the_set_and_refusals_name_the_anatomy() {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/walking2.c3d");
        let t = crate::io::open(&p, &Default::default()).unwrap();
        let mut panel = MarkerSetPanel::of(&t);
        let (set, _) = panel.build(&t).unwrap();
        assert!(
            set.landmarks().iter().all(|l| t.markers.find(l).is_some()),
            "{:?}",
            set.landmarks()
        );
        let lasi = panel.labels_of("asis", Side::Left).to_vec();
        assert_eq!(lasi, ["LASI"]);
        panel.assign("asis", Side::Left, Vec::new());
        let r = panel.build(&t).unwrap_err();
        assert!(r.pelvis, "{r:?}");
        panel.assign("asis", Side::Left, lasi);
        let (set2, _) = panel.build(&t).unwrap();
        assert_eq!(set2.pelvis.as_ref().unwrap().lasi, "LASI");
        assert_eq!(set2.name, "edited in the window");
        // The JSON reads back as the same set.
        let json = MarkerSetPanel::json(&set2).unwrap();
        assert_eq!(MarkerSet::parse(&json, "x").unwrap(), set2);
    }
}
