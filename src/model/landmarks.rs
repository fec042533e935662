//! Landmarks by anatomy, not by preset: every label of a trial is read as an anatomical role
//! (ASIS, PSIS, sacrum, epicondyles, malleoli, heel, toe, C7 …) from a table of the spellings
//! of the major systems (`assets/landmarks.json`), and the articular centres are built from
//! whatever landmarks are there, with alternatives in a fixed order ([`resolve`]).
//!
//! Matching: a label is normalised (subject prefix up to the last `:` removed, lower case,
//! spaces `.` `_` `-` removed); a sided role matches a side (`r`, `right`, `l`, `left`) before
//! or after one of its spellings (`RASI`, `R.ASIS`, `r asis`, `ASIS_R`, `R_IAS`, `RightASIS`).
//! A label that no spelling names is read by its parts ([`crate::model::grammar`]: side,
//! subject prefix, anatomical words whole or abbreviated to two letters or more, `l`/`m` for
//! lateral/medial: `R.TO`, `LLEPI`, `LKNL`); a spelling of the table is preferred to a reading
//! by parts for the same role. Every label found says how it was read ([`FoundLabel::how`]).
//! A label with no valid sample is absent. Labels that are a model's outputs stored as points
//! (Plug-in Gait angles, moments, powers, segment axes) are recognised as such
//! ([`LabelClass::Output`]) and never used.
//!
//! The order of the alternatives, per centre (the first that the trial has is used; each choice
//! is one line of [`Resolution::notes`]):
//! - pelvis frame: both ASIS, with both PSIS, else the sacrum, else one PSIS; with ASIS alone
//!   the frame takes the lab vertical (pelvic tilt ignored, said in the notes);
//! - hip: Harrington et al. 2007 (needs a posterior marker), else a hip joint centre point of
//!   the file (HJC), else Bell et al. 1990 from the ASIS alone;
//! - knee: mean of the lateral and medial epicondyles, else a knee joint centre point (KJC),
//!   else the lateral marker moved medially by half the knee width plus the marker's radius
//!   (the file's `RKneeWidth`/`LKneeWidth` or 100 mm; marker diameter from the file or 14 mm);
//! - ankle: likewise with the malleoli, an AJC point, or the lateral marker and half the ankle
//!   width (file, or 70 mm);
//! - heel: the calcaneus markers; without one the foot runs ankle → toe (the heel centre is the
//!   ankle's);
//! - toe: the toe markers, else the 2nd metatarsal head, else the mean of the 1st and 5th, else
//!   either;
//! - neck: C7 with the clavicle/jugular marker, else C7, else the clavicle, else the mid-point
//!   of the shoulders; without any, the trunk stands upright above the hips (see
//!   [`crate::model::pipeline`]);
//! - head, shoulders, elbows, wrists: used when present (their mass rides on the trunk
//!   otherwise, see [`crate::model::body`]).
//!
//! A trial without a pelvis (both ASIS), or without a knee, an ankle or a toe landmark on
//! either leg, is refused with the missing roles (and the nearest candidates among the labels
//! that play none), the labels that were tried, and every label seen with what it is or why it
//! fits no role ([`Refusal::seen`], [`why_unknown`]).

use std::collections::BTreeMap;
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

use crate::model::grammar::{describe, grammar, Reading};
use crate::model::markerset::{CentreDef, MarkerSet, PelvisDef};
use crate::trial::{Markers, Side, Subject};

const TABLE_JSON: &str = include_str!("../../assets/landmarks.json");

/// Typical adult knee width (across the epicondyles) when the file does not give the subject's.
pub const DEFAULT_KNEE_WIDTH_M: f64 = 0.100;
/// Typical adult ankle width (across the malleoli).
pub const DEFAULT_ANKLE_WIDTH_M: f64 = 0.070;
/// The most common marker diameter in gait labs.
pub const DEFAULT_MARKER_DIAMETER_M: f64 = 0.014;

#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
#[serde(untagged)]
enum SidedJson {
    Bool(bool),
    Word(String),
}

/// Whether a role belongs to one side of the body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sidedness {
    /// Left or right (`RASI`).
    Sided,
    /// One, on the mid-line (`SACR`, `C7`).
    Midline,
    /// On the mid-line or a pair (`CLAV` or `RCLA`/`LCLA`; head markers).
    Either,
}

/// How the labels found for one role become one point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Combine {
    /// The earliest spelling of the list that the trial has.
    First,
    /// The mean of every label found.
    Mean,
    /// Markers of a cluster (used only to calibrate a segment on a static trial).
    Cluster,
}

#[derive(Clone, Debug, Deserialize)]
struct RoleJson {
    role: String,
    sided: serde_json::Value,
    combine: Combine,
    what: String,
    spellings: Vec<String>,
}

#[derive(Clone, Debug, Deserialize)]
struct OutputsJson {
    suffixes: Vec<String>,
    prefixes: Vec<String>,
    exact: Vec<String>,
}

#[derive(Clone, Debug, Deserialize)]
struct TableJson {
    roles: Vec<RoleJson>,
    outputs: OutputsJson,
}

/// One anatomical role and its spellings.
#[derive(Clone, Debug)]
pub struct RoleDef {
    pub role: String,
    pub sided: Sidedness,
    pub combine: Combine,
    /// What the landmark is, in words.
    pub what: String,
    /// Normalised spellings, in order of preference.
    pub spellings: Vec<String>,
}

/// The role table (`assets/landmarks.json`).
#[derive(Clone, Debug)]
pub struct RoleTable {
    pub roles: Vec<RoleDef>,
    output_suffixes: Vec<String>,
    output_prefixes: Vec<String>,
    output_exact: Vec<String>,
}

impl RoleTable {
    /// Parses a role table (the embedded one, or a user's with the same layout).
    pub fn parse(json: &str) -> Result<RoleTable, String> {
        let t: TableJson = serde_json::from_str(json).map_err(|e| e.to_string())?;
        let roles = t
            .roles
            .into_iter()
            .map(|r| {
                let sided = match serde_json::from_value::<SidedJson>(r.sided.clone()) {
                    Ok(SidedJson::Bool(true)) => Sidedness::Sided,
                    Ok(SidedJson::Bool(false)) => Sidedness::Midline,
                    Ok(SidedJson::Word(w)) if w == "either" => Sidedness::Either,
                    _ => {
                        return Err(format!(
                            "role {}: 'sided' is true, false or \"either\"",
                            r.role
                        ))
                    }
                };
                Ok(RoleDef {
                    role: r.role,
                    sided,
                    combine: r.combine,
                    what: r.what,
                    spellings: r.spellings.iter().map(|s| normalise(s)).collect(),
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(RoleTable {
            roles,
            output_suffixes: t.outputs.suffixes,
            output_prefixes: t.outputs.prefixes,
            output_exact: t.outputs.exact,
        })
    }
    pub fn role(&self, role: &str) -> Option<&RoleDef> {
        self.roles.iter().find(|r| r.role == role)
    }
}

/// The embedded role table.
pub fn table() -> &'static RoleTable {
    static TABLE: OnceLock<RoleTable> = OnceLock::new();
    // The embedded table is checked by a test (`the_table_parses`); a broken build of it is a
    // programming error, not user input.
    TABLE.get_or_init(|| RoleTable::parse(TABLE_JSON).expect("assets/landmarks.json is valid"))
}

/// A label normalised for matching: no subject prefix, lower case, no spaces, dots,
/// underscores or hyphens.
pub fn normalise(label: &str) -> String {
    let bare = label.rsplit(':').next().unwrap_or(label);
    bare.chars()
        .filter(|c| !matches!(c, ' ' | '.' | '_' | '-' | '\t'))
        .flat_map(char::to_lowercase)
        .collect()
}

/// What one label of a trial is.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "class", rename_all = "snake_case")]
pub enum LabelClass {
    /// An anatomical landmark (or a joint-centre point) playing `role` on `side`
    /// (`General` for the mid-line); `rank` is the spelling's place in the role's list.
    Landmark {
        role: String,
        side: Side,
        #[serde(skip)]
        rank: usize,
    },
    /// A model's output stored as a point (angles, moments, powers, axes): not a marker.
    Output,
    /// Not in the table (a cluster marker of a custom set, an unlabelled `*12` …).
    Unknown,
}

/// The ways a label reads as a side and a rest (normalised): a side word or letter first
/// (`RASI`, `R.ASIS`, `r asis`, `RightASIS`), or last after a separator or as a word
/// (`ASIS_R`, `asis r`, `ASISRight`). A bare trailing letter is not a side: `LFEL` is Plug-in
/// Gait's left femur axis, not an `LFE` on the left.
fn side_splits(label: &str) -> Vec<(Side, String)> {
    let bare = label.rsplit(':').next().unwrap_or(label).trim();
    let lower = bare.to_lowercase();
    let mut out = Vec::new();
    for (side, word, letter) in [(Side::Right, "right", 'r'), (Side::Left, "left", 'l')] {
        if let Some(rest) = lower.strip_prefix(word) {
            out.push((side, normalise(rest)));
        }
        if let Some(rest) = lower.strip_prefix(letter) {
            out.push((side, normalise(rest)));
        }
        if let Some(rest) = lower.strip_suffix(word) {
            out.push((side, normalise(rest)));
        }
        if let Some(rest) = lower.strip_suffix(letter) {
            if rest.ends_with([' ', '.', '_', '-']) {
                out.push((side, normalise(rest)));
            }
        }
    }
    out.retain(|(_, r)| !r.is_empty());
    out
}

/// Classifies one label against a role table.
pub fn classify_with(table: &RoleTable, label: &str) -> LabelClass {
    classify_how(table, label).0
}

/// Classifies one label and says how a landmark's role was read: the table's spelling, or
/// the label's parts by the grammar ([`crate::model::grammar`]) when no spelling names it.
pub fn classify_how(table: &RoleTable, label: &str) -> (LabelClass, String) {
    let n = normalise(label);
    if n.is_empty() {
        return (LabelClass::Unknown, String::new());
    }
    let splits = side_splits(label);
    // A sided reading first (`lmal` is the left malleolus, not a lateral one without a side).
    for (side, rest) in &splits {
        for r in &table.roles {
            if r.sided == Sidedness::Midline {
                continue;
            }
            if let Some(rank) = r.spellings.iter().position(|s| s == rest) {
                return (
                    LabelClass::Landmark {
                        role: r.role.clone(),
                        side: *side,
                        rank,
                    },
                    format!("{} + the table's spelling '{rest}'", side_word(*side)),
                );
            }
        }
    }
    for r in &table.roles {
        if r.sided == Sidedness::Sided {
            continue;
        }
        if let Some(rank) = r.spellings.iter().position(|s| *s == n) {
            return (
                LabelClass::Landmark {
                    role: r.role.clone(),
                    side: Side::General,
                    rank,
                },
                format!("the table's spelling '{n}'"),
            );
        }
    }
    let is_output = |x: &str| {
        table.output_exact.iter().any(|e| e == x)
            || table
                .output_suffixes
                .iter()
                .any(|s| x.ends_with(s.as_str()))
            || table
                .output_prefixes
                .iter()
                .any(|p| x.starts_with(p.as_str()))
    };
    if is_output(&n) || splits.iter().any(|(_, rest)| is_output(rest)) {
        return (LabelClass::Output, String::new());
    }
    // By its parts: the first side reading whose rest names a role of the table.
    for (side, rest) in &splits {
        if let Reading::Role { role, parts } = grammar().read(rest) {
            if let Some(r) = table.role(&role).filter(|r| r.sided != Sidedness::Midline) {
                return (
                    LabelClass::Landmark {
                        role: r.role.clone(),
                        side: *side,
                        // After every spelling of the table: a listed label is preferred.
                        rank: r.spellings.len(),
                    },
                    format!("{} + its parts {}", side_word(*side), describe(&parts)),
                );
            }
        }
    }
    (LabelClass::Unknown, String::new())
}

/// Why a label that plays no role fits none: no side, or what the grammar made of its parts.
pub fn why_unknown(label: &str) -> String {
    let splits = side_splits(label);
    if splits.is_empty() {
        return "no side (r, right, l, left) before or after its name, and no mid-line spelling"
            .into();
    }
    let mut why = Vec::new();
    for (side, rest) in &splits {
        let w = match grammar().read(rest) {
            Reading::Role { role, .. } => format!("'{rest}' reads as {role}, not a role on a side"),
            Reading::NoRole { parts } => {
                format!("its parts {} name no landmark", describe(&parts))
            }
            Reading::Ambiguous { roles } => {
                format!("'{rest}' reads as {} (ambiguous)", roles.join(" or "))
            }
            Reading::Unread { .. } if rest.chars().any(|c| c.is_ascii_digit()) => {
                format!("'{rest}' is numbered (a cluster marker)")
            }
            Reading::Unread { read, rest: left } => {
                if read.is_empty() {
                    format!("'{left}' is no spelling and no word of the vocabulary")
                } else {
                    format!("after '{read}', '{left}' is no word of the vocabulary")
                }
            }
        };
        why.push(format!("as {} {w}", side_word(*side)));
    }
    why.dedup();
    why.join("; ")
}

/// Classifies one label against the embedded table.
pub fn classify(label: &str) -> LabelClass {
    classify_with(table(), label)
}

/// One label of the trial that plays a role.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FoundLabel {
    pub label: String,
    pub role: String,
    pub side: Side,
    #[serde(skip)]
    pub rank: usize,
    /// The marker's index in the trial.
    #[serde(skip)]
    pub marker: usize,
    /// How the label was read as its role (the table's spelling, or its parts).
    pub how: String,
}

/// The roles a trial's labels play (only labels with valid samples; repeated labels once).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Found {
    pub labels: Vec<FoundLabel>,
    /// Labels that hold no valid sample.
    pub empty: Vec<String>,
    /// Labels recognised as model outputs.
    pub outputs: Vec<String>,
    /// Labels that play no known role.
    pub unknown: Vec<String>,
}

impl Found {
    /// Reads every label of a trial.
    pub fn of(markers: &Markers) -> Found {
        Found::with_table(table(), markers)
    }
    pub fn with_table(table: &RoleTable, markers: &Markers) -> Found {
        let mut out = Found::default();
        for (i, label) in markers.labels.iter().enumerate() {
            let (class, how) = classify_how(table, label);
            if class == LabelClass::Output {
                out.outputs.push(label.clone());
                continue;
            }
            if !markers.has_data(i) {
                if !out.labels.iter().any(|f| &f.label == label) && !out.empty.contains(label) {
                    out.empty.push(label.clone());
                }
                continue;
            }
            if out.labels.iter().any(|f| &f.label == label) {
                continue;
            }
            out.empty.retain(|l| l != label);
            match class {
                LabelClass::Landmark { role, side, rank } => out.labels.push(FoundLabel {
                    label: label.clone(),
                    role,
                    side,
                    rank,
                    marker: i,
                    how,
                }),
                _ => out.unknown.push(label.clone()),
            }
        }
        out
    }
    /// The labels of a role on a side (`General`: the mid-line ones), best spelling first.
    pub fn get(&self, role: &str, side: Side) -> Vec<&FoundLabel> {
        let mut v: Vec<&FoundLabel> = self
            .labels
            .iter()
            .filter(|f| f.role == role && f.side == side)
            .collect();
        v.sort_by_key(|f| f.rank);
        v
    }
    /// The role's label names on a side as the role combines them (`first`: one).
    fn names(&self, role: &str, side: Side) -> Vec<String> {
        let v = self.get(role, side);
        let combine = table().role(role).map_or(Combine::First, |r| r.combine);
        match combine {
            Combine::First => v.first().map(|f| vec![f.label.clone()]).unwrap_or_default(),
            Combine::Mean | Combine::Cluster => v.iter().map(|f| f.label.clone()).collect(),
        }
    }
    /// Every label of a role, whatever the side (mid-line and pairs).
    fn names_any_side(&self, role: &str) -> Vec<String> {
        let mut v: Vec<&FoundLabel> = self.labels.iter().filter(|f| f.role == role).collect();
        v.sort_by_key(|f| f.rank);
        v.iter().map(|f| f.label.clone()).collect()
    }
}

impl Found {
    /// The roles a side lacks that markers no label names play by their trajectories
    /// ([`crate::model::geometry`]): toe, heel, epicondyles. Needs both ASIS and the side's
    /// ankle marker; each role found says "geometry: …" in its how.
    pub fn by_geometry(&mut self, markers: &Markers) {
        let one = |role: &str, side: Side| self.get(role, side).first().map(|f| f.marker);
        let (Some(rasi), Some(lasi)) = (one("asis", Side::Right), one("asis", Side::Left)) else {
            return;
        };
        let sides = crate::model::geometry::SIDES;
        let per = |f: &dyn Fn(Side) -> bool| [f(sides[0]), f(sides[1])];
        let has = |roles: &[&str], side: Side| roles.iter().any(|r| one(r, side).is_some());
        let known = crate::model::geometry::Known {
            rasi,
            lasi,
            ankle: sides.map(|s| {
                one("ankle_lat", s)
                    .or_else(|| one("ankle_med", s))
                    .or_else(|| one("ajc", s))
            }),
            lacks_toe: per(&|s| !has(&["toe", "mt1", "mt2", "mt5"], s)),
            lacks_heel: per(&|s| !has(&["heel"], s)),
            lacks_epicondyles: per(&|s| !has(&["knee_lat", "knee_med", "kjc"], s)),
        };
        let candidates: Vec<usize> = self
            .unknown
            .iter()
            .filter_map(|l| {
                (0..markers.count()).find(|&i| &markers.labels[i] == l && markers.has_data(i))
            })
            .collect();
        for g in crate::model::geometry::guess(markers, &known, &candidates) {
            let label = markers.labels[g.marker].clone();
            self.unknown.retain(|l| *l != label);
            self.labels.push(FoundLabel {
                label,
                role: g.role.to_string(),
                side: g.side,
                rank: usize::MAX,
                marker: g.marker,
                how: g.how,
            });
        }
    }
}

/// A marker set made from the trial's landmarks, with one note per choice or substitution.
#[derive(Clone, Debug, Serialize)]
pub struct Resolution {
    pub set: MarkerSet,
    pub notes: Vec<String>,
    pub found: Found,
}

/// Why no model can be built from these labels.
#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
#[error("no model: the trial lacks {}; labels tried: {}{}", missing.join("; "), if tried.is_empty() { "none".to_string() } else { tried.join(" ") }, seen_text(seen))]
pub struct Refusal {
    /// What anatomy is missing, in words (one entry per segment; the nearest candidates
    /// among the labels that play no role, when some are near).
    pub missing: Vec<String>,
    /// Whether both ASIS are missing (no pelvis).
    pub pelvis: bool,
    /// What each leg that lacks a part lacks, typed (the words are in `missing`).
    pub legs: Vec<LegLacks>,
    /// The labels that play a role (what the trial has).
    pub tried: Vec<String>,
    /// Every label of the trial, once, and what it is or why it fits no role.
    pub seen: Vec<SeenLabel>,
}

/// The parts of a leg a marker set is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LegPart {
    Hip,
    Knee,
    Ankle,
    Toe,
}

/// Why a leg's part has no landmark.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", content = "labels", rename_all = "snake_case")]
pub enum LackKind {
    /// No label of the side comes near any of the part's spellings.
    Absent,
    /// Labels that play no role begin as one of the part's spellings does (the nearest
    /// candidates: a misspelling, most likely).
    Near(Vec<String>),
    /// The side carries a cluster its landmarks could ride on: a static trial would give them
    /// ([`crate::model::cast`]).
    StaticWouldGive,
}

/// One part a leg lacks, why, and the words said.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Lack {
    pub part: LegPart,
    pub kind: LackKind,
    pub text: String,
}

/// What one leg lacks.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LegLacks {
    pub side: Side,
    pub lacks: Vec<Lack>,
}

impl Refusal {
    /// What is missing, by segment and part, in a few words ("pelvis", "right knee, ankle").
    pub fn parts(&self) -> String {
        let mut out: Vec<String> = Vec::new();
        if self.pelvis {
            out.push("pelvis".into());
        }
        for leg in &self.legs {
            let parts: Vec<&str> = leg
                .lacks
                .iter()
                .map(|l| match l.part {
                    LegPart::Hip => "hip",
                    LegPart::Knee => "knee",
                    LegPart::Ankle => "ankle",
                    LegPart::Toe => "toe",
                })
                .collect();
            out.push(format!("{} {}", side_word(leg.side), parts.join(", ")));
        }
        out.join("; ")
    }
}

/// One label of a refused trial and what became of it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeenLabel {
    pub label: String,
    pub why: String,
}

fn seen_text(seen: &[SeenLabel]) -> String {
    if seen.is_empty() {
        return String::new();
    }
    let each: Vec<String> = seen
        .iter()
        .map(|s| format!("{} ({})", s.label, s.why))
        .collect();
    format!("; labels seen: {}", each.join(", "))
}

impl Found {
    /// Every label of the trial once, with its role and how, or why it plays none.
    pub fn seen(&self, markers: &Markers) -> Vec<SeenLabel> {
        let mut out: Vec<SeenLabel> = Vec::new();
        for label in &markers.labels {
            if out.iter().any(|s| &s.label == label) {
                continue;
            }
            let why = if let Some(f) = self.labels.iter().find(|f| &f.label == label) {
                format!("{} {}: {}", f.role, side_word(f.side), f.how)
            } else if self.outputs.contains(label) {
                "a model's output stored as a point, not a marker".into()
            } else if self.empty.contains(label) {
                "holds no valid sample".into()
            } else {
                why_unknown(label)
            };
            out.push(SeenLabel {
                label: label.clone(),
                why,
            });
        }
        out
    }
    /// Labels that play no role, on `side`, whose name begins as a spelling of one of
    /// `roles` does (three letters after the side): the nearest candidates for a missing role.
    fn near(&self, side: Side, roles: &[&str]) -> Vec<String> {
        let starts: Vec<&str> = roles
            .iter()
            .filter_map(|r| table().role(r))
            .flat_map(|r| r.spellings.iter())
            .filter_map(|s| s.get(..3))
            .collect();
        let mut out: Vec<String> = Vec::new();
        for l in &self.unknown {
            let near = side_splits(l)
                .iter()
                .any(|(s, rest)| *s == side && rest.get(..3).is_some_and(|p| starts.contains(&p)));
            // A label repeated in the file is named once.
            if near && !out.contains(l) {
                out.push(l.clone());
            }
        }
        out
    }
}

fn near_text(near: &[String]) -> String {
    if near.is_empty() {
        String::new()
    } else {
        format!(" (nearest: {})", near.join(" "))
    }
}

fn side_word(side: Side) -> &'static str {
    match side {
        Side::Left => "left",
        Side::Right => "right",
        Side::General => "mid-line",
    }
}

fn prefix(side: Side) -> &'static str {
    if side == Side::Left {
        "l"
    } else {
        "r"
    }
}

/// A marker set being made from the landmarks found: its centres, the notes on what stood in
/// for what, and what is missing.
struct Making<'a> {
    found: &'a Found,
    notes: Vec<String>,
    missing: Vec<String>,
    centres: BTreeMap<String, CentreDef>,
}

impl Making<'_> {
    fn one(&self, role: &str, side: Side) -> Option<String> {
        self.found.names(role, side).into_iter().next()
    }

    /// The pelvis (both ASIS, and the posterior landmarks: both PSIS, else the sacrum, else one
    /// PSIS), with its posterior landmarks.
    fn pelvis(&mut self) -> (Option<PelvisDef>, Vec<String>) {
        let (rasi, lasi) = (self.one("asis", Side::Right), self.one("asis", Side::Left));
        let posterior: Vec<String> =
            match (self.one("psis", Side::Right), self.one("psis", Side::Left)) {
                (Some(r), Some(l)) => vec![r, l],
                (r, l) => match self.one("sacrum", Side::General) {
                    Some(s) => {
                        self.notes.push(format!(
                            "pelvis: sacrum marker {s} in place of the two PSIS"
                        ));
                        vec![s]
                    }
                    None => match r.or(l) {
                        Some(p) => {
                            self.notes
                                .push(format!("pelvis: one PSIS ({p}) as the posterior landmark"));
                            vec![p]
                        }
                        None => Vec::new(),
                    },
                },
            };
        let pelvis = match (&rasi, &lasi) {
            (Some(r), Some(l)) => Some(PelvisDef {
                rasi: r.clone(),
                lasi: l.clone(),
                sacrum: posterior.clone(),
            }),
            _ => {
                self.missing
                    .push("pelvis: both ASIS (anterior superior iliac spines)".to_string());
                None
            }
        };
        if pelvis.is_some() && posterior.is_empty() {
            self.notes.push(
                "pelvis: no PSIS or sacrum marker: the pelvis frame takes the lab vertical (its tilt \
                 is ignored) and the hips are placed by Bell et al. 1990"
                    .into(),
            );
        }
        (pelvis, posterior)
    }

    /// A hip: Harrington et al. 2007 with posterior landmarks, else the file's hip joint centre,
    /// else Bell et al. 1990; none without a pelvis.
    fn hip(&mut self, side: Side, pelvis: bool, posterior: bool) {
        let p = prefix(side);
        let word = side_word(side);
        let hip = if !pelvis {
            None
        } else if posterior {
            Some(CentreDef::Hip {
                hip: "harrington2007".into(),
                side: word.into(),
            })
        } else if let Some(h) = self.one("hjc", side) {
            self.notes
                .push(format!("{p}_hip: the file's hip joint centre {h}"));
            Some(CentreDef::Mean { mean: vec![h] })
        } else {
            Some(CentreDef::Hip {
                hip: "bell1990".into(),
                side: word.into(),
            })
        };
        if let Some(h) = hip {
            self.centres.insert(format!("{p}_hip"), h);
        }
    }

    /// A knee or an ankle (`roles`: lateral, medial, joint-centre roles): both condyles, a
    /// joint-centre point, or a lateral marker moved medially by `offset_m` (with a pelvis);
    /// what it lacks otherwise.
    fn condyles(
        &mut self,
        side: Side,
        joint: &str,
        (lat, med, jc): (&str, &str, &str),
        offset_m: f64,
        width_typical: bool,
        pelvis: bool,
    ) -> Option<Lack> {
        let name = format!("{}_{joint}", prefix(side));
        let def = match (self.one(lat, side), self.one(med, side), self.one(jc, side)) {
            (Some(l), Some(m), _) => Some(CentreDef::Mean { mean: vec![l, m] }),
            (_, _, Some(c)) => {
                self.notes
                    .push(format!("{name}: the file's joint centre {c}"));
                Some(CentreDef::Mean { mean: vec![c] })
            }
            (Some(l), None, None) if pelvis => {
                self.notes.push(format!(
                    "{name}: lateral marker {l} moved medially by {:.0} mm (half the {joint} width{} plus the marker's radius)",
                    offset_m * 1000.0,
                    if width_typical { ", typical adult value" } else { " from the file" }
                ));
                Some(CentreDef::Lateral {
                    lateral: l,
                    offset_m,
                })
            }
            _ => None,
        };
        match def {
            Some(d) => {
                self.centres.insert(name, d);
                None
            }
            None => {
                let near = self.found.near(side, &[lat, med, jc]);
                let clusters = self.clusters_text(side, joint);
                let kind = if !clusters.is_empty() {
                    LackKind::StaticWouldGive
                } else if !near.is_empty() {
                    LackKind::Near(near.clone())
                } else {
                    LackKind::Absent
                };
                Some(Lack {
                    part: if joint == "knee" {
                        LegPart::Knee
                    } else {
                        LegPart::Ankle
                    },
                    kind,
                    text: format!(
                        "{joint} (epicondyles/malleoli, a joint centre, or a lateral marker){}{clusters}",
                        near_text(&near),
                    ),
                })
            }
        }
    }

    /// What a static trial would give a joint the labels lack, when the side carries clusters
    /// the joint's landmarks could ride on ([`crate::model::cast`]).
    fn clusters_text(&self, side: Side, joint: &str) -> String {
        let roles: &[&str] = if joint == "knee" {
            &["shank", "thigh"]
        } else {
            &["midfoot", "shank"]
        };
        let with: Vec<String> = roles
            .iter()
            .filter_map(|r| {
                let l = self.found.get(r, side);
                (l.len() >= 3 || (*r == "midfoot" && !l.is_empty())).then(|| {
                    let names: Vec<&str> = l.iter().map(|f| f.label.as_str()).collect();
                    format!("the {r} cluster {}", names.join(" "))
                })
            })
            .collect();
        if with.is_empty() {
            String::new()
        } else {
            format!(
                "; a static trial of the subject (--static FILE) would give its landmarks on {}",
                with.join(" or ")
            )
        }
    }

    /// Heel and toe (a toe marker, else the second metatarsal head, else the first and fifth);
    /// what the foot lacks.
    fn foot(&mut self, side: Side) -> Option<Lack> {
        let p = prefix(side);
        let heel = self.found.names("heel", side);
        let toe = {
            let t = self.found.names("toe", side);
            if !t.is_empty() {
                t
            } else if let Some(m2) = self.one("mt2", side) {
                vec![m2]
            } else {
                match (self.one("mt1", side), self.one("mt5", side)) {
                    (Some(a), Some(b)) => vec![a, b],
                    (a, b) => a.or(b).into_iter().collect(),
                }
            }
        };
        let lacks = if toe.is_empty() {
            let near = self.found.near(side, &["toe", "mt1", "mt2", "mt5"]);
            Some(Lack {
                part: LegPart::Toe,
                text: format!("toe (a toe or metatarsal-head marker){}", near_text(&near)),
                kind: if near.is_empty() {
                    LackKind::Absent
                } else {
                    LackKind::Near(near)
                },
            })
        } else {
            self.centres
                .insert(format!("{p}_toe"), CentreDef::Mean { mean: toe });
            None
        };
        if heel.is_empty() {
            if self.centres.contains_key(&format!("{p}_ankle")) {
                self.notes.push(format!(
                    "{p}_heel: no heel marker: the foot runs ankle → toe (the heel centre is the ankle's)"
                ));
            }
        } else {
            self.centres
                .insert(format!("{p}_heel"), CentreDef::Mean { mean: heel });
        }
        lacks
    }

    /// An arm, when it is there: shoulder, elbow, wrist.
    fn arm(&mut self, side: Side) {
        let p = prefix(side);
        let Some(s) = self.one("shoulder", side) else {
            return;
        };
        self.centres
            .insert(format!("{p}_shoulder"), CentreDef::Mean { mean: vec![s] });
        let elbow: Vec<String> = [self.one("elbow_lat", side), self.one("elbow_med", side)]
            .into_iter()
            .flatten()
            .collect();
        let wrist = self.found.names("wrist", side);
        if !elbow.is_empty() {
            self.centres
                .insert(format!("{p}_elbow"), CentreDef::Mean { mean: elbow });
            if !wrist.is_empty() {
                self.centres
                    .insert(format!("{p}_wrist"), CentreDef::Mean { mean: wrist });
            }
        }
    }

    /// Trunk and head: the neck from C7 and the clavicle, else the shoulders' mid-point.
    fn trunk(&mut self) {
        let c7 = self.one("c7", Side::General);
        let clav = self.found.names_any_side("clavicle");
        let neck = match (c7, clav.is_empty()) {
            (Some(c), false) => Some(std::iter::once(c).chain(clav).collect()),
            (Some(c), true) => Some(vec![c]),
            (None, false) => Some(clav),
            (None, true) => match (
                self.one("shoulder", Side::Right),
                self.one("shoulder", Side::Left),
            ) {
                (Some(r), Some(l)) => {
                    self.notes.push(
                        "neck: no C7 or clavicle marker: the mid-point of the shoulders".into(),
                    );
                    Some(vec![r, l])
                }
                _ => None,
            },
        };
        if let Some(n) = neck {
            self.centres
                .insert("neck".into(), CentreDef::Mean { mean: n });
            let head = self.found.names_any_side("head");
            if !head.is_empty() {
                self.centres
                    .insert("head_top".into(), CentreDef::Mean { mean: head });
            }
        }
    }
}

/// Builds a marker set from the landmarks the trial has (see the module documentation for the
/// order of the alternatives).
pub fn resolve(markers: &Markers, subject: &Subject) -> Result<Resolution, Refusal> {
    let mut found = Found::of(markers);
    found.by_geometry(markers);
    let mut m = Making {
        found: &found,
        notes: Vec::new(),
        missing: Vec::new(),
        centres: BTreeMap::new(),
    };
    let (pelvis, posterior) = m.pelvis();
    let pelvis_missing = pelvis.is_none();
    let marker_radius_m = subject
        .marker_diameter_m
        .unwrap_or(DEFAULT_MARKER_DIAMETER_M)
        / 2.0;
    let knee_offset_m =
        subject.knee_width_m.unwrap_or(DEFAULT_KNEE_WIDTH_M) / 2.0 + marker_radius_m;
    let ankle_offset_m =
        subject.ankle_width_m.unwrap_or(DEFAULT_ANKLE_WIDTH_M) / 2.0 + marker_radius_m;
    let mut legs_missing = Vec::new();
    for side in [Side::Right, Side::Left] {
        m.hip(side, pelvis.is_some(), !posterior.is_empty());
        let lacks: Vec<Lack> = [
            m.condyles(
                side,
                "knee",
                ("knee_lat", "knee_med", "kjc"),
                knee_offset_m,
                subject.knee_width_m.is_none(),
                pelvis.is_some(),
            ),
            m.condyles(
                side,
                "ankle",
                ("ankle_lat", "ankle_med", "ajc"),
                ankle_offset_m,
                subject.ankle_width_m.is_none(),
                pelvis.is_some(),
            ),
            m.foot(side),
        ]
        .into_iter()
        .flatten()
        .collect();
        if !lacks.is_empty() {
            legs_missing.push((side, lacks));
        }
        m.arm(side);
    }
    // A leg with nothing of a knee, an ankle or a toe (no label near one, no cluster a static
    // could carry them on) is not instrumented: with a pelvis and the other leg whole, a
    // one-sided set, the observed leg modelled alone.
    let bare = |l: &[Lack]| l.len() == 3 && l.iter().all(|x| x.kind == LackKind::Absent);
    if pelvis.is_some() && legs_missing.len() == 1 && bare(&legs_missing[0].1) {
        let (side, _) = legs_missing.remove(0);
        m.notes.push(format!(
            "one-sided set: the {} leg has no knee, ankle or toe landmark; the {} leg is modelled \
             alone (what needs both legs cannot be judged)",
            side_word(side),
            side_word(if side == Side::Left {
                Side::Right
            } else {
                Side::Left
            })
        ));
        let p = prefix(side);
        m.centres.remove(&format!("{p}_heel"));
    }
    if legs_missing.len() == 2 && bare(&legs_missing[0].1) && bare(&legs_missing[1].1) {
        m.missing
            .push("legs: no knee, ankle or toe landmark on either leg".into());
    } else {
        for (side, lacks) in &legs_missing {
            let texts: Vec<&str> = lacks.iter().map(|l| l.text.as_str()).collect();
            m.missing
                .push(format!("{} leg: {}", side_word(*side), texts.join(", ")));
        }
    }
    m.trunk();
    let Making {
        notes,
        missing,
        centres,
        ..
    } = m;
    if !missing.is_empty() {
        return Err(Refusal {
            pelvis: pelvis_missing,
            legs: legs_missing
                .into_iter()
                .map(|(side, lacks)| LegLacks { side, lacks })
                .collect(),
            missing,
            tried: found.labels.iter().map(|f| f.label.clone()).collect(),
            seen: found.seen(markers),
        });
    }
    let requires: Vec<String> = centres
        .values()
        .flat_map(|d| match d {
            CentreDef::Mean { mean } => mean.clone(),
            CentreDef::Lateral { lateral, .. } => vec![lateral.clone()],
            _ => Vec::new(),
        })
        .collect();
    Ok(Resolution {
        set: MarkerSet {
            name: "anatomy".into(),
            description: "made from the trial's anatomical landmarks (assets/landmarks.json)"
                .into(),
            requires,
            pelvis,
            centres,
            optional: Vec::new(),
        },
        notes,
        found,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_parses() {
        let t = RoleTable::parse(TABLE_JSON).unwrap();
        assert!(t.roles.len() > 20);
        // Every spelling belongs to one role only (per sidedness), or matching would depend
        // on the table's order.
        for a in &t.roles {
            for b in &t.roles {
                if a.role >= b.role {
                    continue;
                }
                for s in &a.spellings {
                    assert!(
                        !b.spellings.contains(s),
                        "{s} is a spelling of both {} and {}",
                        a.role,
                        b.role
                    );
                }
            }
        }
    }

    fn role(label: &str) -> Option<(String, Side)> {
        match classify(label) {
            LabelClass::Landmark { role, side, .. } => Some((role, side)),
            _ => None,
        }
    }

    /// The systems' spellings of the same landmark land on one role.
    #[test]
    fn spellings_of_the_systems() {
        let r = |s: &str| Some((s.to_string(), Side::Right));
        let l = |s: &str| Some((s.to_string(), Side::Left));
        for label in [
            "RASI",
            "R.ASIS",
            "r asis",
            "R_IAS",
            "ASIS_R",
            "RightASIS",
            "Matt:RASI",
        ] {
            assert_eq!(role(label), r("asis"), "{label}");
        }
        assert_eq!(role("LPSI"), l("psis"));
        assert_eq!(role("SACR"), Some(("sacrum".to_string(), Side::General)));
        assert_eq!(
            role("V.Sacral"),
            Some(("sacrum".to_string(), Side::General))
        );
        assert_eq!(role("RLFC"), r("knee_lat"));
        assert_eq!(role("R_FLE"), r("knee_lat"));
        assert_eq!(role("RKneL"), r("knee_lat"));
        assert_eq!(role("RMFC"), r("knee_med"));
        assert_eq!(role("R_FME"), r("knee_med"));
        assert_eq!(role("R.Knee"), r("knee_lat"));
        assert_eq!(role("LLMAL"), l("ankle_lat"));
        assert_eq!(role("L_FAL"), l("ankle_lat"));
        assert_eq!(role("LMMAL"), l("ankle_med"));
        assert_eq!(role("L_TAM"), l("ankle_med"));
        assert_eq!(role("RANK"), r("ankle_lat"));
        assert_eq!(role("r mall"), r("ankle_lat"));
        assert_eq!(role("RHEE"), r("heel"));
        assert_eq!(role("R_FCC"), r("heel"));
        assert_eq!(role("LCAL"), l("heel"));
        assert_eq!(role("R_FM1"), r("mt1"));
        assert_eq!(role("r met"), r("mt2"));
        assert_eq!(role("R.Toe.Tip"), r("toe"));
        assert_eq!(role("RHJC"), r("hjc"));
        assert_eq!(role("IS070607:LKNE"), l("knee_lat"));
        assert_eq!(role("C7"), Some(("c7".to_string(), Side::General)));
        assert_eq!(role("RCLA"), r("clavicle"));
        assert_eq!(role("CLAV"), Some(("clavicle".to_string(), Side::General)));
        assert_eq!(role("Top.Head"), Some(("head".to_string(), Side::General)));
    }

    /// Plug-in Gait's outputs stored as points are not markers.
    #[test]
    fn model_outputs_are_not_landmarks() {
        for label in [
            "LHipAngles",
            "Matt:RKneeMoment",
            "LAnklePower",
            "RGroundReactionForce",
            "PELO",
            "LFEP",
            "RTIA",
            "AXISXPelvis",
            "ORIGINLCal",
            "LFEL",
        ] {
            assert_eq!(classify(label), LabelClass::Output, "{label}");
        }
        assert_eq!(classify("*12"), LabelClass::Unknown);
    }

    fn markers(labels: &[&str]) -> Markers {
        let mut m = Markers::new(labels.iter().map(|s| s.to_string()).collect(), 2);
        for f in 0..2 {
            for k in 0..labels.len() {
                m.set(f, k, glam::DVec3::new(k as f64, f as f64, 1.0));
            }
        }
        m
    }

    /// A lower-body Plug-in Gait set with a sacrum and no heels resolves, and each
    /// substitution is said.
    #[test]
    fn a_lower_body_set_with_a_sacrum_and_no_heels() {
        let m = markers(&[
            "RASI", "LASI", "SACR", "RKNE", "LKNE", "RANK", "LANK", "RTOE", "LTOE", "RTHI",
        ]);
        let r = resolve(&m, &Subject::default()).unwrap();
        assert_eq!(r.set.pelvis.as_ref().unwrap().sacrum, vec!["SACR"]);
        assert!(r.notes.iter().any(|n| n.contains("sacrum marker SACR")));
        assert!(r.notes.iter().any(|n| n.contains("r_heel: no heel marker")));
        assert!(matches!(r.set.centres["r_knee"], CentreDef::Lateral { .. }));
        assert!(!r.set.centres.contains_key("neck"));
    }

    /// No pelvis, or a leg in part: refused with what is missing and what was tried. A leg
    /// with nothing at all beside a whole one is a one-sided set, modelled alone.
    #[test]
    fn refusals_name_the_missing_anatomy() {
        let e = resolve(
            &markers(&["RKNE", "LKNE", "RANK", "LANK"]),
            &Subject::default(),
        )
        .unwrap_err();
        assert!(e.missing[0].contains("both ASIS"), "{e}");
        assert!(e.pelvis);
        assert!(e.tried.contains(&"RKNE".to_string()));
        let one = resolve(
            &markers(&["RASI", "LASI", "SACR", "RKNE", "RANK", "RTOE"]),
            &Subject::default(),
        )
        .unwrap();
        assert!(one.notes.iter().any(|n| n.contains("one-sided set")));
        assert!(one.set.centres.contains_key("r_toe"));
        assert!(!one.set.centres.contains_key("l_knee"));
        let e = resolve(
            &markers(&["RASI", "LASI", "SACR", "RKNE", "RANK", "RTOE", "LKNE"]),
            &Subject::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("left leg"), "{e}");
        // Typed: the left leg lacks its ankle and toe, with nothing near; the pelvis is there.
        assert!(!e.pelvis);
        assert_eq!(e.legs.len(), 1);
        assert_eq!(e.legs[0].side, Side::Left);
        let parts: Vec<LegPart> = e.legs[0].lacks.iter().map(|l| l.part).collect();
        assert_eq!(parts, [LegPart::Ankle, LegPart::Toe]);
        assert!(e.legs[0].lacks.iter().all(|l| l.kind == LackKind::Absent));
        assert_eq!(e.parts(), "left ankle, toe");
        // A label that begins as a knee's spelling is near; clusters would carry a static's.
        let e = resolve(
            &markers(&[
                "RASI", "LASI", "SACR", "RKNE", "RANK", "RTOE", "LKNEX", "LANK", "LTOE", "LTH1",
                "LTH2", "LTH3",
            ]),
            &Subject::default(),
        )
        .unwrap_err();
        assert_eq!(e.legs[0].lacks[0].part, LegPart::Knee);
        assert_eq!(e.legs[0].lacks[0].kind, LackKind::StaticWouldGive);
        let e = resolve(
            &markers(&[
                "RASI", "LASI", "SACR", "RKNE", "RANK", "RTOE", "LKNEX", "LANK", "LTOE",
            ]),
            &Subject::default(),
        )
        .unwrap_err();
        assert_eq!(
            e.legs[0].lacks[0].kind,
            LackKind::Near(vec!["LKNEX".to_string()])
        );
        // Neither leg has anything: one line for both, and typed per leg.
        let e = resolve(&markers(&["RASI", "LASI", "SACR"]), &Subject::default()).unwrap_err();
        assert!(e.to_string().contains("legs: no knee, ankle or toe"), "{e}");
        assert_eq!(e.legs.len(), 2);
    }

    /// A label that holds no sample is absent; a repeated label is read once, where it holds
    /// data.
    #[test]
    fn empty_and_repeated_labels() {
        let mut m = markers(&["RHEE", "RANK", "RANK"]);
        for f in 0..2 {
            m.set(f, 0, glam::DVec3::NAN);
            m.set(f, 1, glam::DVec3::NAN);
        }
        let found = Found::of(&m);
        assert_eq!(found.empty, vec!["RHEE"]);
        assert_eq!(found.get("ankle_lat", Side::Right)[0].marker, 2);
        assert_eq!(m.find("RANK"), Some(2));
        assert_eq!(m.find("RHEE"), None);
    }
}
