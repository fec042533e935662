//! The biomechanical body: segments between articular centres, their lengths averaged over the
//! motion (Pronost & Dumont §4.1, the d_j/a_j of the chain), and masses, centres of mass and
//! inertias from de Leva 1996 scaled to the subject (§4.3, eq. 3: I = m·(l·r)²).
//!
//! Total mass and height come from the user, else the file, else an estimate: height from the
//! summed leg segment lengths against de Leva's mean lengths and stature, mass from height at
//! de Leva's sample body-mass index. The report says which (`*_source`). Segment masses are de
//! Leva fractions renormalised so that they sum to the total mass exactly. When the trial has no
//! arm landmarks, the arms' mass rides rigidly on the trunk (head-arms-trunk), and the report says
//! so. With [`Tables::Vaughan`], thighs, shanks and feet come from Vaughan et al.'s regressions
//! (eq. 1–2) on the segment lengths and the tape measurements a marker file does not carry
//! ([`LegTape`]; circumferences are estimated when not given, feet need both malleolus
//! measurements), and the other segments share the rest of the body mass in de Leva's
//! proportions.

use glam::DVec3;
use serde::Serialize;

use crate::io::osim::OsimModel;
use crate::model::anthropometry::{self as anthro, Segment};
use crate::model::markerset::Centres;
use crate::trial::{Sex, Subject};

/// Where a subject value came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Source {
    Given,
    File,
    /// Body weight measured by the force plates (see `dynamics::analysis::mass_from_plates`).
    Plates,
    /// The bodies of the scaled OpenSim model given with `--osim` (the mass its lab scaled it to).
    Model,
    Estimated,
}

/// The source of one segment's inertial parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum SegmentTable {
    #[serde(rename = "de Leva 1996")]
    DeLeva1996,
    #[serde(rename = "Vaughan 1999")]
    Vaughan1999,
    /// The scaled OpenSim model given with `--osim`.
    #[serde(rename = "OpenSim model")]
    OpenSimModel,
}

#[derive(Clone, Debug, Serialize)]
pub struct BodySegment {
    pub name: String,
    /// The centres the segment runs between (proximal → distal).
    pub proximal: String,
    pub distal: String,
    pub de_leva: Segment,
    /// The table that gave the mass, COM and inertia.
    pub table: SegmentTable,
    pub mass_kg: f64,
    /// Mean distance between the two centres over the frames where both exist.
    pub length_m: f64,
    pub com_from_proximal: f64,
    /// Principal moments about the COM in the segment frame: [about the antero-posterior axis
    /// (de Leva "sagittal"), about the longitudinal axis, about the medio-lateral axis
    /// ("transverse")].
    pub inertia_kg_m2: [f64; 3],
    /// Radius of a homogeneous cylinder of this mass and length (density 1050 kg/m³).
    pub radius_m: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Body {
    pub sex: Sex,
    pub mass_kg: f64,
    pub height_m: f64,
    pub mass_source: Source,
    pub height_source: Source,
    /// The tables asked for (a segment's own `table` says what it got).
    pub tables: Tables,
    pub segments: Vec<BodySegment>,
    /// What the model had to assume (arms riding on the trunk, estimated values …).
    pub notes: Vec<String>,
}

/// Segment name, proximal centre, distal centre, de Leva segment.
const LAYOUT: [(&str, &str, &str, Segment); 14] = [
    ("head", "neck", "head_top", Segment::Head),
    ("trunk", "mid_hip", "neck", Segment::Trunk),
    ("r_upper_arm", "r_shoulder", "r_elbow", Segment::UpperArm),
    ("l_upper_arm", "l_shoulder", "l_elbow", Segment::UpperArm),
    ("r_forearm", "r_elbow", "r_wrist", Segment::Forearm),
    ("l_forearm", "l_elbow", "l_wrist", Segment::Forearm),
    ("r_hand", "r_wrist", "r_hand_end", Segment::Hand),
    ("l_hand", "l_wrist", "l_hand_end", Segment::Hand),
    ("r_thigh", "r_hip", "r_knee", Segment::Thigh),
    ("l_thigh", "l_hip", "l_knee", Segment::Thigh),
    ("r_shank", "r_knee", "r_ankle", Segment::Shank),
    ("l_shank", "l_knee", "l_ankle", Segment::Shank),
    ("r_foot", "r_heel", "r_toe", Segment::Foot),
    ("l_foot", "l_heel", "l_toe", Segment::Foot),
];

fn anthro_sex(s: Sex) -> anthro::Sex {
    match s {
        Sex::Male => anthro::Sex::Male,
        Sex::Female => anthro::Sex::Female,
    }
}

/// Mean length between two centre trajectories (frames where both are finite).
pub fn mean_distance(a: &[DVec3], b: &[DVec3]) -> Option<f64> {
    let (mut s, mut n) = (0.0, 0);
    for (p, q) in a.iter().zip(b) {
        let d = (*p - *q).length();
        if d.is_finite() {
            s += d;
            n += 1;
        }
    }
    (n > 0).then(|| s / n as f64)
}

/// Which tables give the legs' inertial parameters. The rest of the body always follows
/// de Leva 1996 (the paper's eq. 3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Tables {
    /// de Leva 1996 for every segment.
    #[default]
    DeLeva,
    /// Vaughan et al. 1999 regressions (the paper's eq. 1–2) for thighs, shanks and feet, from
    /// the segment lengths and the tape measurements ([`LegTape`]); de Leva for the rest, which
    /// shares what the legs leave of the body mass.
    Vaughan,
    /// The scaled OpenSim model's (`--osim`) thighs, shanks and feet: each leg body's mass (the
    /// foot is talus + calcaneus + toes), the thigh's and shank's centre of mass along the
    /// segment and principal moments (the model's x, y, z: antero-posterior, longitudinal,
    /// medio-lateral); the feet's centre of mass and radii of gyration stay de Leva's. The rest
    /// shares what the legs leave of the body mass, in de Leva's proportions.
    Osim,
}

/// Tape measurements for Vaughan's regressions, m, both legs alike. A missing circumference is
/// estimated (the equal-volume cylinder of de Leva's segment mass, see
/// [`anthro::estimate_circumferences`]); without both malleolus measurements the feet keep de
/// Leva's parameters. The report says which.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct LegTape {
    pub thigh_circumference_m: Option<f64>,
    pub calf_circumference_m: Option<f64>,
    pub malleolus_height_m: Option<f64>,
    pub malleolus_width_m: Option<f64>,
}

/// What the user says about the subject (each overrides the file).
#[derive(Clone, Copy, Debug, Default)]
pub struct SubjectInput {
    pub mass_kg: Option<f64>,
    pub height_m: Option<f64>,
    pub sex: Option<Sex>,
    pub tables: Tables,
    pub tape: LegTape,
}

/// Inertial parameters fixed by a regression for one layout entry.
#[derive(Clone, Copy, Debug)]
struct Fixed {
    table: SegmentTable,
    mass_kg: f64,
    com_from_proximal: f64,
    /// Same axes as [`BodySegment::inertia_kg_m2`].
    inertia_kg_m2: [f64; 3],
}

impl Fixed {
    fn from_vaughan(s: &anthro::SegmentInertia) -> Fixed {
        Fixed {
            table: SegmentTable::Vaughan1999,
            mass_kg: s.mass_kg,
            com_from_proximal: s.com_from_proximal,
            // [about the antero-posterior axis, longitudinal, medio-lateral].
            inertia_kg_m2: [
                s.inertia_abduction_kg_m2,
                s.inertia_rotation_kg_m2,
                s.inertia_flexion_kg_m2,
            ],
        }
    }
}

/// Vaughan's thigh, shank and foot of both legs, by layout index, with what was estimated.
fn vaughan_legs(
    lengths: &[(usize, f64)],
    mass_kg: f64,
    sex: anthro::Sex,
    tape: &LegTape,
    notes: &mut Vec<String>,
) -> Vec<(usize, Fixed)> {
    let length = |name: &str| {
        let i = LAYOUT.iter().position(|(n, ..)| *n == name)?;
        lengths.iter().find(|(j, _)| *j == i).map(|&(_, l)| (i, l))
    };
    let mut fixed = Vec::new();
    for side in ["r", "l"] {
        let (Some((ti, thigh_m)), Some((si, shank_m))) = (
            length(&format!("{side}_thigh")),
            length(&format!("{side}_shank")),
        ) else {
            notes.push(format!(
                "Vaughan: {side} thigh or shank centres missing; that leg keeps de Leva's tables"
            ));
            continue;
        };
        let (thigh_c, calf_c) = anthro::estimate_circumferences(mass_kg, sex, thigh_m, shank_m);
        let foot = length(&format!("{side}_foot"));
        let measures = anthro::LegMeasures {
            total_mass_kg: mass_kg,
            thigh_length_m: thigh_m,
            mid_thigh_circumference_m: tape.thigh_circumference_m.unwrap_or(thigh_c),
            calf_length_m: shank_m,
            calf_circumference_m: tape.calf_circumference_m.unwrap_or(calf_c),
            // Only the foot's own equations use these three; placeholders when absent.
            foot_length_m: foot.map_or(1.0, |(_, l)| l),
            malleolus_height_m: tape.malleolus_height_m.unwrap_or(1.0),
            malleolus_width_m: tape.malleolus_width_m.unwrap_or(1.0),
            knee_diameter_m: None,
            foot_breadth_m: None,
        };
        match anthro::try_vaughan_leg(&measures) {
            Ok(leg) => {
                fixed.push((ti, Fixed::from_vaughan(&leg.thigh)));
                fixed.push((si, Fixed::from_vaughan(&leg.calf)));
                match (foot, tape.malleolus_height_m, tape.malleolus_width_m) {
                    (Some((fi, _)), Some(_), Some(_)) => {
                        fixed.push((fi, Fixed::from_vaughan(&leg.foot)))
                    }
                    (None, ..) => {}
                    _ => notes.push(format!(
                        "Vaughan: {side} foot keeps de Leva's tables (malleolus height and width \
                         not given)"
                    )),
                }
            }
            Err(e) => notes.push(format!(
                "Vaughan: {side} leg keeps de Leva's tables: the regression gives {e}"
            )),
        }
    }
    if !fixed.is_empty() {
        let estimated: Vec<&str> = [
            ("thigh circumference", tape.thigh_circumference_m),
            ("calf circumference", tape.calf_circumference_m),
        ]
        .iter()
        .filter(|(_, v)| v.is_none())
        .map(|(n, _)| *n)
        .collect();
        if !estimated.is_empty() {
            notes.push(format!(
                "Vaughan: {} estimated (equal-volume cylinder of de Leva's segment mass)",
                estimated.join(" and ")
            ));
        }
    }
    fixed
}

/// Adds the derived centres the layout needs: `mid_hip`, and `*_hand_end` along the forearm.
pub fn add_derived_centres(c: &mut Centres) {
    let mut extra: Vec<(String, Vec<DVec3>)> = Vec::new();
    if let (Some(r), Some(l)) = (c.trajectory("r_hip"), c.trajectory("l_hip")) {
        extra.push((
            "mid_hip".into(),
            r.iter().zip(l).map(|(a, b)| (*a + *b) / 2.0).collect(),
        ));
    }
    for side in ["r", "l"] {
        if let (Some(e), Some(w)) = (
            c.trajectory(&format!("{side}_elbow")),
            c.trajectory(&format!("{side}_wrist")),
        ) {
            // de Leva's hand (wrist → 3rd metacarpale) is 0.30 of the forearm length on average
            // (male 80.3 / 268.9 mm): the hand runs on along the forearm.
            let end = e
                .iter()
                .zip(w)
                .map(|(e, w)| *w + (*w - *e) * 0.30)
                .collect();
            extra.push((format!("{side}_hand_end"), end));
        }
    }
    for (name, t) in extra {
        c.push(&name, t);
    }
}

/// The legs of a scaled OpenSim model ([`Tables::Osim`]), by layout index, with what was
/// assumed. The model's masses are scaled to the body mass when the two differ.
fn osim_legs(
    lengths: &[(usize, f64)],
    mass_kg: f64,
    sex: anthro::Sex,
    model: &OsimModel,
    notes: &mut Vec<String>,
) -> Vec<(usize, Fixed)> {
    let total = model.mass_kg();
    let scale = if total > 0.0 { mass_kg / total } else { 1.0 };
    if (scale - 1.0).abs() > 0.005 {
        notes.push(format!(
            "OpenSim model {}: its bodies weigh {total:.1} kg; its leg masses and inertias are scaled by {scale:.3} to {mass_kg:.1} kg",
            model.name
        ));
    }
    let body = |name: &str| model.bodies.iter().find(|b| b.name == name);
    let mut fixed = Vec::new();
    for side in ["r", "l"] {
        let (Some(hip), Some(knee)) = (model.leg_joint("hip", side), model.leg_joint("knee", side))
        else {
            notes.push(format!(
                "OpenSim model {}: no hip or knee on side {side}; that leg keeps de Leva's tables",
                model.name
            ));
            continue;
        };
        let ankle = model
            .joints
            .iter()
            .find(|j| j.parent_body == knee.child_body);
        // Thigh and shank: the body's COM below its proximal joint's centre along the body's y
        // axis (OpenSim's long axis, pointing up), as a fraction of this trial's segment length.
        for (segment, b, proximal_in_body) in [
            ("thigh", &hip.child_body, hip.centre_in_child_m),
            ("shank", &knee.child_body, knee.centre_in_child_m),
        ] {
            let name = format!("{side}_{segment}");
            let (Some(i), Some(b)) = (LAYOUT.iter().position(|(n, ..)| *n == name), body(b)) else {
                continue;
            };
            let Some(&(_, length_m)) = lengths.iter().find(|(j, _)| *j == i) else {
                continue;
            };
            let below_m = proximal_in_body.y - b.mass_center_m.y;
            fixed.push((
                i,
                Fixed {
                    table: SegmentTable::OpenSimModel,
                    mass_kg: b.mass_kg * scale,
                    com_from_proximal: (below_m / length_m).clamp(0.0, 1.0),
                    inertia_kg_m2: b.inertia_kg_m2.map(|x| x * scale),
                },
            ));
        }
        // Foot: every body below the ankle (talus, calcaneus, toes); COM and gyration de Leva's.
        let name = format!("{side}_foot");
        if let (Some(i), Some(a)) = (LAYOUT.iter().position(|(n, ..)| *n == name), ankle) {
            let mut below = vec![a.child_body.clone()];
            let mut k = 0;
            while k < below.len() {
                let parent = below[k].clone();
                below.extend(
                    model
                        .joints
                        .iter()
                        .filter(|j| j.parent_body == parent)
                        .map(|j| j.child_body.clone()),
                );
                k += 1;
            }
            let m: f64 = below
                .iter()
                .filter_map(|n| body(n))
                .map(|b| b.mass_kg)
                .sum();
            if let Some(&(_, length_m)) = lengths.iter().find(|(j, _)| *j == i) {
                let row = anthro::de_leva(sex, Segment::Foot);
                let m = m * scale;
                fixed.push((
                    i,
                    Fixed {
                        table: SegmentTable::OpenSimModel,
                        mass_kg: m,
                        com_from_proximal: row.com_from_proximal,
                        inertia_kg_m2: row.principal_inertia_kg_m2(m, length_m),
                    },
                ));
                notes.push(format!(
                    "{name}: mass of the model's {} ({m:.2} kg); its centre of mass and radii of gyration de Leva's",
                    below.join(" + ")
                ));
            }
        }
    }
    fixed
}

/// Below this height a subject is most likely a child (said in the notes when the mass is
/// estimated from it), m.
pub const CHILD_HEIGHT_M: f64 = 1.5;

/// The subject, settled before the body is built: each value and where it came from. Mass and
/// height in the body's order: given, the file's, the `--osim` model's bodies (mass), what the
/// plates weighed (mass), else estimated (height from the legs' segment lengths against de Leva's
/// mean lengths and stature, mass from height at de Leva's sample body-mass index).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SettledSubject {
    pub sex: Sex,
    /// `Given` or `File`; `Estimated` when neither says it (male tables are used).
    pub sex_source: Source,
    pub mass_kg: f64,
    pub mass_source: Source,
    pub height_m: f64,
    pub height_source: Source,
}

/// The mean lengths of the layout's segments whose two centres exist, by layout index.
fn segment_lengths(centres: &Centres) -> Vec<(usize, f64)> {
    LAYOUT
        .iter()
        .enumerate()
        .filter_map(|(i, (_, p, d, _))| {
            let (a, b) = (centres.trajectory(p)?, centres.trajectory(d)?);
            mean_distance(a, b).map(|l| (i, l))
        })
        .collect()
}

/// Settles the subject (see [`SettledSubject`]) from what the user said, the file's subject, the
/// scaled OpenSim model, what the plates weighed (`plates_mass_kg`, used only when neither the
/// user, the file nor the model gives a mass) and the centres (for the estimates).
pub fn settle(
    input: &SubjectInput,
    subject_file: &Subject,
    osim: Option<&OsimModel>,
    plates_mass_kg: Option<f64>,
    centres: &Centres,
) -> SettledSubject {
    let (sex, sex_source) = match (input.sex, subject_file.sex) {
        (Some(s), _) => (s, Source::Given),
        (None, Some(s)) => (s, Source::File),
        (None, None) => (Sex::Male, Source::Estimated),
    };
    let asex = anthro_sex(sex);
    let (height_m, height_source) = match (input.height_m, subject_file.height_m) {
        (Some(h), _) => (h, Source::Given),
        (None, Some(h)) => (h, Source::File),
        (None, None) => {
            let leg: Vec<(Segment, f64)> = segment_lengths(centres)
                .into_iter()
                .filter(|(i, _)| matches!(LAYOUT[*i].3, Segment::Thigh | Segment::Shank))
                .map(|(i, l)| (LAYOUT[i].3, l))
                .collect();
            let h = anthro::estimate_height_from_segment_lengths(asex, &leg)
                .unwrap_or(anthro::de_leva_reference_stature_m(asex));
            (h, Source::Estimated)
        }
    };
    let osim_mass_kg = osim
        .map(OsimModel::mass_kg)
        .filter(|kg| (5.0..=500.0).contains(kg));
    let (mass_kg, mass_source) = match (input.mass_kg, subject_file.mass_kg) {
        (Some(m), _) => (m, Source::Given),
        (None, Some(m)) => (m, Source::File),
        (None, None) => match (osim_mass_kg, plates_mass_kg) {
            (Some(m), _) => (m, Source::Model),
            (None, Some(m)) => (m, Source::Plates),
            (None, None) => (
                anthro::estimate_mass_from_height(height_m, asex),
                Source::Estimated,
            ),
        },
    };
    SettledSubject {
        sex,
        sex_source,
        mass_kg,
        mass_source,
        height_m,
        height_source,
    }
}

/// The legs' inertial parameters the asked tables fix (none for de Leva's), by layout index.
fn fixed_legs(
    lengths: &[(usize, f64)],
    subject: &SettledSubject,
    input: &SubjectInput,
    osim: Option<&OsimModel>,
    notes: &mut Vec<String>,
) -> Vec<(usize, Fixed)> {
    let asex = anthro_sex(subject.sex);
    match input.tables {
        Tables::DeLeva => Vec::new(),
        Tables::Vaughan => vaughan_legs(lengths, subject.mass_kg, asex, &input.tape, notes),
        Tables::Osim => match osim {
            Some(model) => osim_legs(lengths, subject.mass_kg, asex, model, notes),
            None => {
                notes.push(
                    "the OpenSim model's legs need --osim MODEL: de Leva's tables used".into(),
                );
                Vec::new()
            }
        },
    }
}

/// The segments present, with their masses, centres of mass and inertias: the fixed legs' own,
/// the others sharing what the fixed leave of the body mass in de Leva's proportions; a missing
/// segment's mass rides on the trunk (head-arms-trunk).
fn segments(
    lengths: &[(usize, f64)],
    fixed: &[(usize, Fixed)],
    mass_kg: f64,
    sex: Sex,
    notes: &mut Vec<String>,
) -> Vec<BodySegment> {
    let asex = anthro_sex(sex);
    let fixed_of = |i: usize| fixed.iter().find(|(j, _)| *j == i).map(|(_, f)| *f);
    let mut segments = Vec::new();
    let mut trunk_extra = 0.0;
    let free_mass_kg = mass_kg - fixed.iter().map(|(_, f)| f.mass_kg).sum::<f64>();
    let free_fraction: f64 = LAYOUT
        .iter()
        .enumerate()
        .filter(|(i, _)| fixed_of(*i).is_none())
        .map(|(_, (_, _, _, s))| anthro::de_leva(asex, *s).mass_fraction)
        .sum();
    if free_mass_kg <= 0.0 {
        notes.push(format!(
            "the regressions' leg masses exceed the body mass ({mass_kg:.1} kg): the rest of the \
             body is given no mass"
        ));
    }
    for (i, (name, p, d, seg)) in LAYOUT.iter().enumerate() {
        let row = anthro::de_leva(asex, *seg);
        let fixed_here = fixed_of(i);
        let m = match fixed_here {
            Some(f) => f.mass_kg,
            None => free_mass_kg.max(0.0) * row.mass_fraction / free_fraction,
        };
        let Some(&(_, length_m)) = lengths.iter().find(|(j, _)| *j == i) else {
            if *seg == Segment::Head || *seg == Segment::Trunk {
                notes.push(format!(
                    "{name}: centres {p}/{d} missing; its mass rides on the trunk"
                ));
            } else {
                notes.push(format!(
                    "{name}: no landmarks; its mass rides rigidly on the trunk (head-arms-trunk)"
                ));
            }
            trunk_extra += m;
            continue;
        };
        let (inertia, com_from_proximal, table) = match fixed_here {
            Some(f) => (f.inertia_kg_m2, f.com_from_proximal, f.table),
            None => (
                row.principal_inertia_kg_m2(m, length_m),
                row.com_from_proximal,
                SegmentTable::DeLeva1996,
            ),
        };
        segments.push(BodySegment {
            name: (*name).into(),
            proximal: (*p).into(),
            distal: (*d).into(),
            de_leva: *seg,
            table,
            mass_kg: m,
            length_m,
            com_from_proximal,
            inertia_kg_m2: inertia,
            radius_m: anthro::cylinder_radius_m(m, length_m, anthro::SEGMENT_DENSITY_KG_M3),
        });
    }
    carry_on_trunk(&mut segments, trunk_extra, notes);
    segments
}

/// Adds the mass of the segments that have no centres to the trunk (its inertia scaled alike).
fn carry_on_trunk(segments: &mut [BodySegment], extra_kg: f64, notes: &mut Vec<String>) {
    if extra_kg <= 0.0 {
        return;
    }
    if let Some(t) = segments.iter_mut().find(|s| s.name == "trunk") {
        let scale = (t.mass_kg + extra_kg) / t.mass_kg;
        t.mass_kg += extra_kg;
        for i in &mut t.inertia_kg_m2 {
            *i *= scale;
        }
        t.radius_m =
            anthro::cylinder_radius_m(t.mass_kg, t.length_m, anthro::SEGMENT_DENSITY_KG_M3);
    } else {
        notes.push(format!(
            "{extra_kg:.1} kg of upper body has no segment to ride on"
        ));
    }
}

/// What the report says about where the subject's height and mass came from.
fn subject_notes(subject: &SettledSubject, notes: &mut Vec<String>) {
    let (height_m, mass_kg) = (subject.height_m, subject.mass_kg);
    match subject.height_source {
        Source::Estimated => notes.push(format!(
            "height estimated from leg segment lengths: {height_m:.3} m"
        )),
        Source::File => notes.push("height from the file".into()),
        Source::Given | Source::Plates | Source::Model => {}
    }
    if subject.mass_source == Source::Model {
        notes.push(format!(
            "mass {mass_kg:.1} kg: the scaled OpenSim model's bodies"
        ));
    }
    if subject.mass_source == Source::Estimated {
        notes.push(format!(
            "mass estimated from height at de Leva's sample BMI: {mass_kg:.1} kg"
        ));
        // De Leva's sample is young adults; below 1.5 m the subject is most likely a child,
        // whose BMI is lower (about 16 kg/m² at 1.3 m): the estimate is then too high.
        if height_m < CHILD_HEIGHT_M {
            notes.push(format!(
                "a height of {height_m:.2} m is most likely a child's: de Leva's tables and BMI are for adults, so the estimated mass is likely too high (give --mass)"
            ));
        }
    }
}

/// The segments' masses and centres of mass (and inertias) for a settled subject, without the
/// body's notes: what the plates' weighing needs of the body's mass distribution
/// (`dynamics::analysis`), from the same step as [`build`]'s segments.
pub fn mass_distribution(
    centres: &Centres,
    subject: &SettledSubject,
    input: &SubjectInput,
    osim: Option<&OsimModel>,
) -> Vec<BodySegment> {
    let lengths = segment_lengths(centres);
    let mut ignored = Vec::new();
    let fixed = fixed_legs(&lengths, subject, input, osim, &mut ignored);
    segments(&lengths, &fixed, subject.mass_kg, subject.sex, &mut ignored)
}

/// The body of a settled subject on the centres (with `add_derived_centres` applied): the
/// segments, their masses and inertias from the tables `input` asks for, and what was assumed.
pub fn build(
    centres: &Centres,
    subject: &SettledSubject,
    input: &SubjectInput,
    osim: Option<&OsimModel>,
) -> Body {
    let mut notes = Vec::new();
    if subject.sex_source == Source::Estimated {
        notes.push("sex unknown: male tables used".into());
    }
    let lengths = segment_lengths(centres);
    let fixed = fixed_legs(&lengths, subject, input, osim, &mut notes);
    let segments = segments(&lengths, &fixed, subject.mass_kg, subject.sex, &mut notes);
    subject_notes(subject, &mut notes);
    Body {
        sex: subject.sex,
        mass_kg: subject.mass_kg,
        height_m: subject.height_m,
        mass_source: subject.mass_source,
        height_source: subject.height_source,
        tables: input.tables,
        segments,
        notes,
    }
}
