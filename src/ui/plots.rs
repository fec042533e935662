//! The plots under the 3D view: ground reactions (vertical, fore-aft, lateral) and the sagittal
//! hip, knee and ankle moments, in N or % body weight and N·m or N·m/kg, over time or over the
//! gait cycle (heel strike to heel strike of the same foot, 0–100 %).
//!
//! One colour per foot (the left foot's blue, the right's orange; plates that no foot was given
//! to in colours of their own); measured and estimated told apart by the line's style: measured
//! solid, estimated dashed, the adapted motion dotted in the ghost's colours. The hand labels
//! are vertical lines (solid at a heel strike, dashed at a toe off, in the foot's colour), the
//! file's own events thin grey lines, the current time a line in the text colour. Hovering
//! reads the value; a click sets the time.
//!
//! Curves from the model (estimates, moments) are drawn where the model has every articular
//! centre, less the 0.2 s at each end that the analysis also leaves out of its figures
//! ([`crate::dynamics::analysis::TRIM_S`]): there the low-pass filter and the
//! derivatives run off the data's end (walking2's knee moment reaches −600 N·m in the last
//! 50 ms of its markers). A value that is not physical is drawn as computed and said: an
//! estimated vertical force below zero (the ground cannot pull).
//!
//! Tick labels take the decimals of the tick step ([`crate::plot::tick_label`]), and time ticks
//! stop at the data's end.

use std::cell::Cell;
use std::rc::Rc;

use eframe::egui;
use egui_plot::{HLine, Line, LineStyle, Plot, PlotPoints, VLine};
use glam::DVec3;

use super::decimate::{self, Scale};
use super::dialog::Request;
use super::state::{Loaded, Shared};
use super::timeline::{self, plate_colour};
use crate::dynamics::analysis::Analysis;
use crate::session::{Foot, GaitEvent};

/// Which curves the plot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PlotChoice {
    Vertical,
    ForeAft,
    Lateral,
    HipAngle,
    KneeAngle,
    AnkleAngle,
    HipAdduction,
    KneeAdduction,
    AnkleInversion,
    HipRotation,
    KneeRotation,
    AnkleRotation,
    Hip,
    Knee,
    Ankle,
}

impl PlotChoice {
    pub const ALL: [PlotChoice; 15] = [
        PlotChoice::Vertical,
        PlotChoice::ForeAft,
        PlotChoice::Lateral,
        PlotChoice::HipAngle,
        PlotChoice::KneeAngle,
        PlotChoice::AnkleAngle,
        PlotChoice::HipAdduction,
        PlotChoice::KneeAdduction,
        PlotChoice::AnkleInversion,
        PlotChoice::HipRotation,
        PlotChoice::KneeRotation,
        PlotChoice::AnkleRotation,
        PlotChoice::Hip,
        PlotChoice::Knee,
        PlotChoice::Ankle,
    ];

    /// The choices as the menus group them (a heading each): ground reactions, the angles by
    /// plane, the moments.
    pub const GROUPS: [(&'static str, &'static [PlotChoice]); 5] = [
        (
            "ground reactions",
            &[
                PlotChoice::Vertical,
                PlotChoice::ForeAft,
                PlotChoice::Lateral,
            ],
        ),
        (
            "angles, sagittal",
            &[
                PlotChoice::HipAngle,
                PlotChoice::KneeAngle,
                PlotChoice::AnkleAngle,
            ],
        ),
        (
            "angles, frontal",
            &[
                PlotChoice::HipAdduction,
                PlotChoice::KneeAdduction,
                PlotChoice::AnkleInversion,
            ],
        ),
        (
            "angles, transverse",
            &[
                PlotChoice::HipRotation,
                PlotChoice::KneeRotation,
                PlotChoice::AnkleRotation,
            ],
        ),
        (
            "moments, sagittal",
            &[PlotChoice::Hip, PlotChoice::Knee, PlotChoice::Ankle],
        ),
    ];

    /// The choice named `name` (its button's text, or with dashes for spaces: `knee-angle`).
    pub fn parse(name: &str) -> Option<PlotChoice> {
        let name = name.trim();
        PlotChoice::ALL
            .into_iter()
            .find(|c| c.name() == name || c.name().replace(' ', "-") == name)
    }

    /// A joint angle (from the model, in degrees on screen): the sagittal three, and the
    /// frontal and transverse ones.
    pub fn is_angle(self) -> bool {
        self.angle_field().is_some()
    }

    /// The model's angle this choice draws ([`crate::model::angles::SideAngles::by_name`]).
    pub fn angle_field(self) -> Option<&'static str> {
        Some(match self {
            PlotChoice::HipAngle => "hip_flexion_deg",
            PlotChoice::KneeAngle => "knee_flexion_deg",
            PlotChoice::AnkleAngle => "ankle_dorsiflexion_deg",
            PlotChoice::HipAdduction => "hip_adduction_deg",
            PlotChoice::KneeAdduction => "knee_adduction_deg",
            PlotChoice::AnkleInversion => "ankle_inversion_deg",
            PlotChoice::HipRotation => "hip_rotation_deg",
            PlotChoice::KneeRotation => "knee_rotation_deg",
            PlotChoice::AnkleRotation => "ankle_rotation_deg",
            _ => return None,
        })
    }

    /// The quantity of the stored normative bands this choice is drawn against
    /// ([`crate::events::cycles::Norms`]), if any.
    pub fn norm_quantity(self) -> Option<&'static str> {
        // An angle's band is stored under the model's name for it (the stored norms say which
        // angles they band; the others get a note).
        match self {
            PlotChoice::Hip => Some("hip_moment_nm_per_kg"),
            PlotChoice::Knee => Some("knee_moment_nm_per_kg"),
            PlotChoice::Ankle => Some("ankle_moment_nm_per_kg"),
            _ => self.angle_field(),
        }
    }

    /// The button's text.
    pub fn name(self) -> &'static str {
        match self {
            PlotChoice::Vertical => "vertical GRF",
            PlotChoice::ForeAft => "fore-aft GRF",
            PlotChoice::Lateral => "lateral GRF",
            PlotChoice::HipAngle => "hip angle",
            PlotChoice::KneeAngle => "knee angle",
            PlotChoice::AnkleAngle => "ankle angle",
            PlotChoice::HipAdduction => "hip adduction",
            PlotChoice::KneeAdduction => "knee adduction",
            PlotChoice::AnkleInversion => "ankle inversion",
            PlotChoice::HipRotation => "hip rotation",
            PlotChoice::KneeRotation => "knee rotation",
            PlotChoice::AnkleRotation => "ankle rotation",
            PlotChoice::Hip => "hip moment",
            PlotChoice::Knee => "knee moment",
            PlotChoice::Ankle => "ankle moment",
        }
    }

    pub fn is_grf(self) -> bool {
        matches!(
            self,
            PlotChoice::Vertical | PlotChoice::ForeAft | PlotChoice::Lateral
        )
    }

    /// What the positive direction means.
    pub fn sign(self) -> &'static str {
        match self {
            PlotChoice::Vertical => "up +",
            PlotChoice::ForeAft => "forward +",
            PlotChoice::Lateral => "to the right +",
            PlotChoice::HipAngle | PlotChoice::KneeAngle => "flexion +",
            PlotChoice::AnkleAngle => "dorsiflexion +",
            PlotChoice::HipAdduction => "adduction + (the knee toward the mid-line)",
            PlotChoice::KneeAdduction => "adduction (varus) + (the ankle toward the mid-line)",
            PlotChoice::AnkleInversion => "inversion + (the sole toward the mid-line)",
            PlotChoice::HipRotation | PlotChoice::KneeRotation => {
                "internal rotation + (the front toward the mid-line)"
            }
            PlotChoice::AnkleRotation => {
                "internal rotation + (the toes toward the mid-line, relative to the tibia)"
            }
            PlotChoice::Hip => "extension +",
            PlotChoice::Knee => "extension +",
            PlotChoice::Ankle => "plantar flexion +",
        }
    }

    /// The y axis' name with its unit (short: the plot is a few lines high; the sign is said
    /// under the plot).
    pub fn y_label(self, normalised: bool) -> String {
        if self.is_angle() {
            return format!("{} (deg)", self.name());
        }
        let unit = match (self.is_grf(), normalised) {
            (true, false) => "N",
            (true, true) => "% BW",
            (false, false) => "N·m",
            (false, true) => "N·m/kg",
        };
        format!("{} ({unit})", self.name())
    }

    /// The component of a force along this choice's axis.
    fn component(self, v: DVec3, axes: (DVec3, DVec3, DVec3)) -> f64 {
        let (up, forward, right) = axes;
        match self {
            PlotChoice::ForeAft => v.dot(forward),
            PlotChoice::Lateral => v.dot(right),
            _ => v.dot(up),
        }
    }
}

/// How the plot shows its curves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PlotView {
    /// % body weight and N·m/kg instead of N and N·m.
    pub normalised: bool,
    /// Over the gait cycle (0–100 %) instead of time.
    pub gait_cycle: bool,
}

/// One curve of the plot.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub colour: egui::Color32,
    /// (time s or % cycle, value); NaN where there is no value (the line breaks there).
    pub points: Vec<[f64; 2]>,
    pub kind: SeriesKind,
    pub side: Option<Foot>,
    /// One gait cycle among others (drawn thin and faint, under their mean), out of the legend.
    pub thin: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeriesKind {
    Measured,
    Estimated,
    /// The adapted motion's estimate, frame by frame with the original.
    Adapted,
}

impl SeriesKind {
    /// The line's style: measured solid, estimated dashed, adapted dotted. Each dash is a
    /// shape of its own (ten triangles for the software rasteriser): 10 px dashes, not 7, cut a
    /// third of them.
    pub fn style(self) -> LineStyle {
        match self {
            SeriesKind::Measured => LineStyle::Solid,
            SeriesKind::Estimated => LineStyle::Dashed { length: 10.0 },
            SeriesKind::Adapted => LineStyle::Dotted { spacing: 4.0 },
        }
    }
    pub fn width(self) -> f32 {
        match self {
            SeriesKind::Measured => 1.6,
            SeriesKind::Estimated => 2.0,
            SeriesKind::Adapted => 2.0,
        }
    }
}

/// Everything the plot draws, and what it says under the curves.
#[derive(Clone, Debug, Default)]
pub struct PlotData {
    pub series: Vec<Series>,
    pub x_label: String,
    pub y_label: String,
    /// The x range of the data (time, or 0–100 %).
    pub x_range: (f64, f64),
    /// Lines of explanation (what is drawn where, what is missing and why).
    pub notes: Vec<String>,
    /// Values drawn that are not physical, said.
    pub warnings: Vec<String>,
    /// The estimated vertical force goes below zero: a line at 0 says the ground cannot pull.
    pub zero_line: bool,
    /// Filled bands under the curves (over the gait cycle: ± 1 SD over the cycles, the
    /// normative band).
    pub areas: Vec<Area>,
}

/// A filled band between two curves over the same x values.
#[derive(Clone, Debug)]
pub struct Area {
    pub name: String,
    pub colour: egui::Color32,
    pub x: Vec<f64>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

/// The adapted curves' colours: the ghost's cyan for the left foot, a light yellow for the
/// right (distinct from the feet's blue and orange).
pub fn adapted_colour(side: Foot) -> egui::Color32 {
    match side {
        Foot::Left => egui::Color32::from_rgb(120, 235, 235),
        Foot::Right => egui::Color32::from_rgb(245, 225, 110),
    }
}

/// Frames where the analysis's curves are drawn: where the model has every centre, less the
/// analysis's trim at each end of that run. `None` when there is no such frame.
pub fn drawn_frames(a: &Analysis) -> Option<(usize, usize)> {
    let c = &a.model.centres;
    let valid = |f: usize| (0..c.names.len()).all(|k| c.at(f, k).is_finite());
    let first = (0..c.frames).find(|&f| valid(f))?;
    let last = (0..c.frames).rev().find(|&f| valid(f))?;
    let trim = (crate::dynamics::analysis::TRIM_S * a.rate_hz).round() as usize;
    let (a0, a1) = (first + trim, last.saturating_sub(trim));
    (a1 > a0).then_some((a0, a1))
}

/// Splits a curve at its NaN values into runs of finite points.
pub fn finite_runs(points: &[[f64; 2]]) -> Vec<Vec<[f64; 2]>> {
    let mut out: Vec<Vec<[f64; 2]>> = Vec::new();
    let mut run = Vec::new();
    for p in points {
        if p[0].is_finite() && p[1].is_finite() {
            run.push(*p);
        } else if !run.is_empty() {
            out.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        out.push(run);
    }
    out
}

/// The value of a curve (sorted by x) at `x`, linearly interpolated; NaN outside it or next to a
/// NaN.
fn value_at(points: &[[f64; 2]], x: f64) -> f64 {
    let i = points.partition_point(|p| p[0] < x);
    if i == 0 {
        return if points.first().is_some_and(|p| p[0] == x) {
            points[0][1]
        } else {
            f64::NAN
        };
    }
    let Some(b) = points.get(i) else {
        return f64::NAN;
    };
    let a = points[i - 1];
    let span = b[0] - a[0];
    if span <= 0.0 {
        return a[1];
    }
    a[1] + (b[1] - a[1]) * (x - a[0]) / span
}

/// A curve over time cut into gait cycles (heel strike to the next heel strike of the same
/// foot), each resampled at 0, 1, …, 100 %; cycles separated by a NaN point.
pub fn over_cycles(points: &[[f64; 2]], heel_strikes: &[f64]) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    for w in heel_strikes.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        if t1 <= t0 {
            continue;
        }
        for p in 0..=100 {
            let t = t0 + (t1 - t0) * f64::from(p) / 100.0;
            out.push([f64::from(p), value_at(points, t)]);
        }
        out.push([f64::NAN, f64::NAN]);
    }
    out
}

/// The heel strikes of one foot that the gait cycles run between, and where they come from:
/// the hand labels when there are two of that foot, else the file's own events, else the
/// analysis's detected events (its detector named), else the contacts on plates of that foot.
pub fn cycle_strikes(l: &Loaded, side: Foot) -> (Vec<f64>, String) {
    let mut hand: Vec<f64> = l
        .labels
        .labels()
        .iter()
        .filter(|x| x.side == side && x.event == GaitEvent::HeelStrike)
        .map(|x| x.time_s)
        .collect();
    hand.sort_by(f64::total_cmp);
    if hand.len() >= 2 {
        return (hand, "the hand labels".into());
    }
    let trial_side = match side {
        Foot::Left => crate::trial::Side::Left,
        Foot::Right => crate::trial::Side::Right,
    };
    let file = crate::events::from_labels(&l.trial.events);
    if file.foot(trial_side).heel_strike.len() >= 2 {
        return (
            file.foot(trial_side).heel_strike.clone(),
            "the file's events".into(),
        );
    }
    if let Some(Ok(a)) = &l.analysis {
        let e = &a.events.foot(trial_side).heel_strike;
        if e.len() >= 2 {
            return (e.clone(), format!("the detectors ({})", a.events_method));
        }
    }
    let plates: Vec<f64> = l
        .facts
        .plate_contacts
        .iter()
        .filter(|c| c.side == Some(side))
        .map(|c| c.on_s)
        .collect();
    (plates, "the plate contacts".into())
}

/// The plot's data for the trial on screen (see the module documentation).
pub fn plot_data(
    l: &Loaded,
    choice: PlotChoice,
    view: PlotView,
    adapted: Option<&Analysis>,
) -> PlotData {
    let mut data = PlotData::default();
    let analysed = l.analysed();
    let mass_kg = analysed
        .map(|a| a.model.body.mass_kg)
        .or(l.trial.subject.mass_kg)
        .filter(|m| m.is_finite() && *m > 0.0);
    let normalised = view.normalised && mass_kg.is_some();
    if view.normalised && !normalised {
        data.notes
            .push("% BW and N·m/kg need the body mass: set it in the subject panel".into());
    }
    let scale = match (normalised, choice.is_grf(), mass_kg) {
        _ if choice.is_angle() => 1.0,
        (true, true, Some(m)) => 100.0 / (m * crate::dynamics::GRAVITY_M_S2),
        (true, false, Some(m)) => 1.0 / m,
        _ => 1.0,
    };
    data.y_label = choice.y_label(normalised);
    data.notes
        .push(format!("{}: {}", choice.name(), choice.sign()));
    let mut curves = Curves {
        choice,
        scale,
        span: analysed.and_then(drawn_frames),
        series: Vec::new(),
    };
    if choice.is_grf() {
        curves.measured_grf(l, analysed, &mut data.notes);
        if let Some(a) = analysed {
            curves.estimated_grf(a, adapted);
        }
    } else if let Some(a) = analysed {
        if choice.is_angle() {
            curves.angles(a, adapted);
            missing_angle_notes(&mut data.notes, a, choice);
        } else {
            curves.moments(a, adapted);
        }
    }
    if !choice.is_angle() {
        one_sided(&mut curves.series, analysed, &mut data.notes);
    }
    let span = curves.span;
    data.series = curves.series;
    model_note(&mut data.notes, l, choice, span);
    if choice == PlotChoice::Vertical {
        pull_warnings(&mut data, mass_kg, scale, normalised);
    }
    if view.gait_cycle {
        // The bands are per kilogram: drawn in the curve's unit (× the mass in N·m).
        let band_scale = if choice.is_angle() {
            Some(1.0)
        } else {
            mass_kg.map(|m| m * scale)
        };
        on_gait_cycle(&mut data, l, choice, band_scale);
    } else {
        on_time(&mut data, l);
    }
    if data
        .series
        .iter()
        .all(|s| finite_runs(&s.points).is_empty())
    {
        data.notes.insert(
            0,
            format!(
                "nothing to plot for the {}: {}",
                choice.name(),
                if choice.is_grf() {
                    "no plates and no model"
                } else if choice.is_angle() {
                    "the angles need a model"
                } else {
                    "the moments need a model"
                }
            ),
        );
    }
    data
}

/// The curves of one plot as they are made: what they show, the unit's scale, the frames the
/// model's curves are drawn at.
struct Curves {
    choice: PlotChoice,
    scale: f64,
    /// [`drawn_frames`] of the analysis.
    span: Option<(usize, usize)>,
    series: Vec<Series>,
}

impl Curves {
    fn push(
        &mut self,
        name: String,
        colour: egui::Color32,
        points: Vec<[f64; 2]>,
        kind: SeriesKind,
        side: Option<Foot>,
    ) {
        self.series.push(Series {
            name,
            colour,
            points,
            kind,
            side,
            thin: false,
        });
    }

    /// A curve of the analysis at its frames (NaN outside the drawn span).
    fn frame_curve(&self, a: &Analysis, v: &dyn Fn(usize) -> f64) -> Vec<[f64; 2]> {
        a.time_s
            .iter()
            .enumerate()
            .map(|(f, t)| {
                let inside = self.span.is_some_and(|(a0, a1)| (a0..=a1).contains(&f));
                [*t, if inside { v(f) * self.scale } else { f64::NAN }]
            })
            .collect()
    }

    /// What the plates (or a per-foot GRF file) measured, each series as recorded; a plate
    /// takes its foot's colour when the analysis gave all its contacts to one foot.
    fn measured_grf(&mut self, l: &Loaded, analysed: Option<&Analysis>, notes: &mut Vec<String>) {
        let Some(src) = super::facts::force_source(&l.trial) else {
            return;
        };
        let ax = &l.facts.axes;
        let axes = match analysed {
            Some(a) => (a.up, a.progression, a.progression.cross(a.up)),
            None => (ax.up, ax.forward, ax.right),
        };
        if self.choice != PlotChoice::Vertical && analysed.is_none() {
            notes.push(format!("plates in the lab: forward is {}", ax.source));
        }
        let contact_side = |name: &str| -> Option<crate::trial::Side> {
            let m = analysed?.measured.as_ref()?;
            let mut sides = m
                .contacts
                .iter()
                .filter(|c| c.series == name)
                .map(|c| c.side);
            let first = sides.next()??;
            sides.all(|s| s == Some(first)).then_some(first)
        };
        for (gi, g) in src.ground_reactions.iter().enumerate() {
            let step = (g.rate_hz / 200.0).max(1.0) as usize;
            let pts = (0..g.len())
                .step_by(step)
                .map(|i| {
                    [
                        g.time_s(i),
                        self.choice.component(g.force_n[i], axes) * self.scale,
                    ]
                })
                .collect();
            let side = g
                .side
                .or_else(|| contact_side(&g.name))
                .and_then(|s| match s {
                    crate::trial::Side::Left => Some(Foot::Left),
                    crate::trial::Side::Right => Some(Foot::Right),
                    crate::trial::Side::General => None,
                });
            let (name, c) = match side {
                Some(f) => (
                    format!("measured {} ({})", f.name(), g.name),
                    timeline::foot_colour(f),
                ),
                None => (format!("measured {}", g.name), plate_colour(gi)),
            };
            self.push(name, c, pts, SeriesKind::Measured, side);
        }
    }

    /// The model's estimate per foot, and the adapted motion's.
    fn estimated_grf(&mut self, a: &Analysis, adapted: Option<&Analysis>) {
        let choice = self.choice;
        for (side, f) in [
            (Foot::Left, &a.estimate.left_n),
            (Foot::Right, &a.estimate.right_n),
        ] {
            let pts = self.frame_curve(a, &|i| {
                choice.component(f[i], (a.up, a.progression, a.right[i]))
            });
            self.push(
                format!("estimated {}", side.name()),
                timeline::foot_colour(side),
                pts,
                SeriesKind::Estimated,
                Some(side),
            );
        }
        let Some(r) = adapted else { return };
        for (side, f) in [
            (Foot::Left, &r.estimate.left_n),
            (Foot::Right, &r.estimate.right_n),
        ] {
            let pts = self.frame_curve(a, &|i| {
                f.get(i).map_or(f64::NAN, |v| {
                    choice.component(
                        *v,
                        (
                            r.up,
                            r.progression,
                            r.right.get(i).copied().unwrap_or(a.right[i]),
                        ),
                    )
                })
            });
            self.push(
                format!("adapted {}", side.name()),
                adapted_colour(side),
                pts,
                SeriesKind::Adapted,
                Some(side),
            );
        }
    }

    /// The chosen joint angle per foot (degrees, as the model gives them), and the adapted
    /// motion's.
    fn angles(&mut self, a: &Analysis, adapted: Option<&Analysis>) {
        let choice = self.choice;
        let field = choice.angle_field().unwrap_or("knee_flexion_deg");
        let pick = |g: &crate::model::angles::Angles, side: Foot| -> Vec<f64> {
            let s = match side {
                Foot::Left => &g.left,
                Foot::Right => &g.right,
            };
            s.by_name(field).map(<[f64]>::to_vec).unwrap_or_default()
        };
        let what = match choice {
            PlotChoice::HipAngle => "hip flexion",
            PlotChoice::AnkleAngle => "ankle dorsiflexion",
            PlotChoice::KneeAngle => "knee flexion",
            c => c.name(),
        };
        for side in [Foot::Left, Foot::Right] {
            let v = pick(&a.model.angles, side);
            let pts = self.frame_curve(a, &|i| v.get(i).copied().unwrap_or(f64::NAN));
            self.push(
                format!("{what}, {}", side.name()),
                timeline::foot_colour(side),
                pts,
                SeriesKind::Measured,
                Some(side),
            );
        }
        let Some(r) = adapted else { return };
        for side in [Foot::Left, Foot::Right] {
            let v = pick(&r.model.angles, side);
            let pts = self.frame_curve(a, &|i| v.get(i).copied().unwrap_or(f64::NAN));
            self.push(
                format!("{what}, adapted, {}", side.name()),
                adapted_colour(side),
                pts,
                SeriesKind::Adapted,
                Some(side),
            );
        }
    }

    /// The sagittal moment of the chosen joint per foot: from the measured GRF, the estimated
    /// one, and the adapted motion's.
    fn moments(&mut self, a: &Analysis, adapted: Option<&Analysis>) {
        let choice = self.choice;
        let joint = |m: &crate::dynamics::Sagittal| -> Vec<f64> {
            match choice {
                PlotChoice::Hip => m.hip.clone(),
                PlotChoice::Ankle => m.ankle.clone(),
                _ => m.knee.clone(),
            }
        };
        let j = choice.name().split(' ').next().unwrap_or("");
        if let Some((ml, mr)) = &a.moments_measured {
            for (side, m) in [(Foot::Left, ml), (Foot::Right, mr)] {
                let v = joint(m);
                let pts = self.frame_curve(a, &|i| v.get(i).copied().unwrap_or(f64::NAN));
                self.push(
                    format!("{j}, measured GRF, {}", side.name()),
                    timeline::foot_colour(side),
                    pts,
                    SeriesKind::Measured,
                    Some(side),
                );
            }
        }
        let (el, er) = &a.moments_estimated;
        for (side, m) in [(Foot::Left, el), (Foot::Right, er)] {
            let v = joint(m);
            let pts = self.frame_curve(a, &|i| v.get(i).copied().unwrap_or(f64::NAN));
            self.push(
                format!("{j}, estimated GRF, {}", side.name()),
                timeline::foot_colour(side),
                pts,
                SeriesKind::Estimated,
                Some(side),
            );
        }
        let Some(r) = adapted else { return };
        let (al, ar) = &r.moments_estimated;
        for (side, m) in [(Foot::Left, al), (Foot::Right, ar)] {
            let v = joint(m);
            let pts = self.frame_curve(a, &|i| v.get(i).copied().unwrap_or(f64::NAN));
            self.push(
                format!("{j}, adapted, {}", side.name()),
                adapted_colour(side),
                pts,
                SeriesKind::Adapted,
                Some(side),
            );
        }
    }
}

/// Where the model's curves are drawn, or why there are none.
/// A one-sided set's analysis: the forces and moments estimated from the motion are not drawn
/// (the whole-body estimate shares the body's force between two feet, and one is not observed:
/// the verdict cannot judge what needs both legs either); the plates' stay.
fn one_sided(series: &mut Vec<Series>, analysed: Option<&Analysis>, notes: &mut Vec<String>) {
    let Some(a) = analysed else { return };
    let observed = crate::dynamics::analysis::legs_observed(&a.model);
    if observed == [true, true] {
        return;
    }
    let before = series.len();
    series.retain(|c| c.kind == SeriesKind::Measured);
    if series.len() < before {
        let missing = match observed {
            [false, false] => "neither leg is",
            [true, false] => "the right leg is not",
            _ => "the left leg is not",
        };
        notes.push(format!(
            "estimated curves not drawn: {missing} observed, and the estimate from the motion needs both"
        ));
    }
}

/// Why an angle out of the sagittal plane is not drawn for a foot (the model's
/// [`crate::model::angles::SideAngles::missing`]).
fn missing_angle_notes(notes: &mut Vec<String>, a: &Analysis, choice: PlotChoice) {
    let Some(field) = choice.angle_field() else {
        return;
    };
    for (side, s) in [
        (Foot::Left, &a.model.angles.left),
        (Foot::Right, &a.model.angles.right),
    ] {
        if let Some(why) = s.missing.get(field) {
            notes.push(format!(
                "{} {}: not drawn ({why})",
                choice.name(),
                side.name()
            ));
        }
    }
}

fn model_note(
    notes: &mut Vec<String>,
    l: &Loaded,
    choice: PlotChoice,
    span: Option<(usize, usize)>,
) {
    match (l.analysed(), &l.analysis) {
        (Some(a), _) => {
            if let Some((a0, a1)) = span {
                notes.push(format!(
                    "curves from the model: {:.2}–{:.2} s (where it has every centre, less 0.2 s at each end, as in the analysis's figures)",
                    a.time_s[a0], a.time_s[a1]
                ));
            }
        }
        (None, Some(Err(e))) => {
            let what = if choice.is_grf() {
                "no estimate"
            } else if choice.is_angle() {
                "no angles"
            } else {
                "no moments"
            };
            let why = match &l.refusal {
                Some(r) => format!("the trial lacks {}", r.missing.join("; ")),
                None => e.clone(),
            };
            notes.push(format!("{what}: no model ({why})"));
        }
        _ => {}
    }
}

/// Values that are not physical: an estimated vertical force below zero (below −2 % of the
/// body weight: a numerical wobble around zero is not said).
fn pull_warnings(data: &mut PlotData, mass_kg: Option<f64>, scale: f64, normalised: bool) {
    let bound = -0.02 * mass_kg.map_or(700.0, |m| m * crate::dynamics::GRAVITY_M_S2) * scale;
    for s in data
        .series
        .iter()
        .filter(|s| s.kind != SeriesKind::Measured)
    {
        let below: Vec<f64> = s
            .points
            .iter()
            .map(|p| p[1])
            .filter(|v| *v < bound)
            .collect();
        if !below.is_empty() {
            let min = below.iter().copied().fold(f64::INFINITY, f64::min);
            let unit = if normalised { "% BW" } else { "N" };
            data.warnings.push(format!(
                "{} below zero at {} frames (min {min:.0} {unit}): the ground cannot pull; drawn as computed",
                s.name,
                below.len()
            ));
            data.zero_line = true;
        }
    }
}

/// The curves over each foot's gait cycles (0–100 %): each cycle a thin line, their mean a
/// line in the curve's style with ± 1 SD filled, and the normative band of `choice` when there
/// is one (its values × `band_scale`: the curve's unit); with where the cycles come from. The
/// moments from the plates keep only the cycles whose stance the plates measure completely.
fn on_gait_cycle(data: &mut PlotData, l: &Loaded, choice: PlotChoice, band_scale: Option<f64>) {
    use crate::events::cycles::{self, CycleStats};
    let strikes = [Foot::Left, Foot::Right].map(|f| cycle_strikes(l, f));
    let mut said = Vec::new();
    let mut cycled = Vec::new();
    let x: Vec<f64> = (0..cycles::CYCLE_POINTS).map(|p| p as f64).collect();
    for s in std::mem::take(&mut data.series) {
        let Some(side) = s.side else {
            said.push(format!("{}: no foot, not on the cycle", s.name));
            continue;
        };
        let (hs, _) = &strikes[usize::from(side == Foot::Right)];
        let mut s = s;
        if s.kind == SeriesKind::Measured && !choice.is_grf() && !choice.is_angle() {
            said.extend(measured_cycles_only(&mut s, l, side, hs));
        }
        let (t, v): (Vec<f64>, Vec<f64>) = s.points.iter().map(|p| (p[0], p[1])).unzip();
        let cut = cycles::cut(&t, &v, hs);
        let complete: Vec<&cycles::Cycle> = cut.iter().filter(|c| c.complete()).collect();
        let mut thin = s.clone();
        thin.thin = true;
        thin.points = over_cycles(&s.points, hs);
        cycled.push(thin);
        let rows: Vec<&[f64]> = complete.iter().map(|c| c.values.as_slice()).collect();
        if let Some(st) = CycleStats::of_values(&rows) {
            data.areas.push(Area {
                name: format!("{} ± 1 SD", s.name),
                colour: s.colour.gamma_multiply(0.22),
                x: x.clone(),
                lo: st.mean.iter().zip(&st.sd).map(|(m, d)| m - d).collect(),
                hi: st.mean.iter().zip(&st.sd).map(|(m, d)| m + d).collect(),
            });
            let mut mean = s.clone();
            mean.name = format!(
                "{}, mean of {}",
                s.name,
                super::count(st.cycles, "cycle", None)
            );
            mean.points = x.iter().zip(&st.mean).map(|(x, m)| [*x, *m]).collect();
            cycled.push(mean);
        }
    }
    data.series = cycled;
    for (side, (hs, from)) in [Foot::Left, Foot::Right].iter().zip(&strikes) {
        data.notes.push(format!(
            "{}: {} from {from}",
            side.name(),
            super::count(hs.len().saturating_sub(1), "cycle", None)
        ));
    }
    data.notes.extend(said);
    normative_band(data, choice, band_scale);
    data.x_label = "gait cycle (%), heel strike to heel strike".into();
    data.x_range = (0.0, 100.0);
}

/// A moment from the plates over the gait cycle: its cycles whose stance of `side` the plates
/// do not measure completely blanked (a stance off the plates has no measured force, and its
/// moment would be the swing's); what is kept, said.
fn measured_cycles_only(s: &mut Series, l: &Loaded, side: Foot, hs: &[f64]) -> Option<String> {
    let a = l.analysed()?;
    let m = a.measured.as_ref()?;
    let trial_side = match side {
        Foot::Left => crate::trial::Side::Left,
        Foot::Right => crate::trial::Side::Right,
    };
    let mut hs = hs.to_vec();
    hs.sort_by(f64::total_cmp);
    let cycles: Vec<[f64; 2]> = hs.windows(2).map(|w| [w[0], w[1]]).collect();
    let off: Vec<&[f64; 2]> = cycles
        .iter()
        .filter(|c| !m.cycle_stance_measured(trial_side, &a.time_s, c[0], c[1]))
        .collect();
    for p in &mut s.points {
        if off.iter().any(|c| p[0] >= c[0] && p[0] <= c[1]) {
            p[1] = f64::NAN;
        }
    }
    Some(format!(
        "{}: {} of {} whose stance the plates measure completely",
        s.name,
        super::count(cycles.len() - off.len(), "cycle", None),
        cycles.len()
    ))
}

/// The stored normative band of `choice` (mean ± 1 SD, its values × `scale`: the curve's
/// unit), said in the notes with its cycles; or why none.
fn normative_band(data: &mut PlotData, choice: PlotChoice, scale: Option<f64>) {
    let norms = crate::events::cycles::Norms::stored();
    let band = choice
        .norm_quantity()
        .and_then(|q| Some((norms.as_ref().ok()?.band(q)?, *norms.as_ref().ok()?)));
    match (band, &norms, scale) {
        (Some((b, n)), _, Some(k)) => {
            let st = &b.stats;
            // The legend says the cycles (the notes line may be cut): a thin band said thin.
            let few = if st.cycles < crate::report::norms::FEW_CYCLES {
                " (few)"
            } else {
                ""
            };
            data.areas.insert(
                0,
                Area {
                    name: format!(
                        "{} mean ± 1 SD, {}{few}",
                        n.name,
                        super::count(st.cycles, "cycle", None)
                    ),
                    colour: egui::Color32::from_gray(150).gamma_multiply(0.3),
                    x: (0..st.mean.len()).map(|p| p as f64).collect(),
                    lo: st.mean.iter().zip(&st.sd).map(|(m, d)| (m - d) * k).collect(),
                    hi: st.mean.iter().zip(&st.sd).map(|(m, d)| (m + d) * k).collect(),
                },
            );
            let unit = if choice.is_angle() || (k - 1.0).abs() < 1e-12 {
                String::new()
            } else {
                format!(", {} × this trial's {k:.1} kg", b.unit)
            };
            // Early in the notes, where the line is not cut.
            let at = data.notes.len().min(1);
            data.notes.insert(
                at,
                format!("grey band: {}, mean ± 1 SD{unit}: {}", n.name, b.from),
            );
        }
        (Some(_), _, None) => data.notes.push(
            "no normative band: it is per kilogram, and the trial has no body mass: set it in the subject panel".into(),
        ),
        (_, Err(e), _) => data.notes.push(format!("no normative band: {e}")),
        _ => data.notes.push(format!(
            "no normative band for the {}: the corpus' walks band the sagittal angles, the hip's adduction and the sagittal moments",
            choice.name()
        )),
    }
}

/// The curves over time: from the trial's first frame to its last, or a curve's last value.
fn on_time(data: &mut PlotData, l: &Loaded) {
    data.x_label = "time (s)".into();
    let t0 = l.trial.first_frame_time_s;
    let mut t1 = t0 + l.trial.frames().saturating_sub(1) as f64 / l.trial.point_rate_hz.max(1e-9);
    for s in &data.series {
        if let Some(p) = s.points.iter().rev().find(|p| p[1].is_finite()) {
            t1 = t1.max(p[0]);
        }
    }
    data.x_range = (t0, t1.max(t0 + 1e-3));
}

/// The chart of the plot's data for a file (SVG or PNG), with the hand labels as marks.
pub fn chart_of(data: &PlotData, l: &Loaded, title: &str) -> crate::plot::Chart {
    let rgb = |c: egui::Color32| [c.r(), c.g(), c.b()];
    // Light colours drawn on the window's dark background are darkened on the file's white.
    let on_white = |c: egui::Color32| rgb(c.lerp_to_gamma(egui::Color32::BLACK, 0.25));
    crate::plot::Chart {
        title: title.to_string(),
        x_label: data.x_label.clone(),
        y_label: data.y_label.clone(),
        curves: data
            .series
            .iter()
            .map(|s| crate::plot::Curve {
                name: s.name.clone(),
                points: s.points.iter().map(|p| (p[0], p[1])).collect(),
                rgb: on_white(s.colour),
                dashed: s.kind != SeriesKind::Measured,
                width: 2,
            })
            .collect(),
        marks: if data.x_label.starts_with("time") {
            l.labels
                .labels()
                .iter()
                .take(MAX_EVENT_LINES)
                .map(|x| crate::plot::Mark {
                    x: x.time_s,
                    rgb: on_white(timeline::foot_colour(x.side)),
                    dashed: x.event == GaitEvent::ToeOff,
                })
                .collect()
        } else {
            Vec::new()
        },
        markers: false,
    }
}

/// The plot's data as CSV: `series,x,value` (x in s or % cycle), NaN rows left out.
pub fn csv_of(data: &PlotData) -> String {
    let mut text = format!("series,{},value\n", csv_x(data));
    csv_rows(&mut text, "", data);
    text
}

/// The plots' data as CSV: one plot as [`csv_of`]; several as `plot,series,x,value`, the
/// plot's name first on every row.
pub fn stack_csv(stack: &[PlotChoice], datas: &[PlotData]) -> String {
    match datas {
        [one] => csv_of(one),
        _ => {
            let x = datas.first().map_or("time_s", csv_x);
            let mut text = format!("plot,series,{x},value\n");
            for (c, d) in stack.iter().zip(datas) {
                csv_rows(&mut text, &format!("\"{}\",", c.name()), d);
            }
            text
        }
    }
}

fn csv_x(data: &PlotData) -> &'static str {
    if data.x_label.starts_with("time") {
        "time_s"
    } else {
        "cycle_percent"
    }
}

fn csv_rows(text: &mut String, prefix: &str, data: &PlotData) {
    use std::fmt::Write as _;
    for c in &data.series {
        for p in c
            .points
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
        {
            let name = c.name.replace('"', "'");
            let _ = writeln!(text, "{prefix}\"{name}\",{},{}", p[0], p[1]);
        }
    }
}

/// More event lines than this are not drawn on the plot (they would hide the curves, and
/// hundreds of thousands overflow the renderer's buffers); the track still shows them.
pub const MAX_EVENT_LINES: usize = 400;

/// Grid marks at the smallest 1-2-5 step (…, 0.2, 0.5, 1, 2, 5, …) at least the plot's minimum
/// spacing apart, with thicker lines on the next power of ten, none beyond `limit`. Returns the
/// marks and the step.
fn nice_grid(input: egui_plot::GridInput, limit: (f64, f64)) -> (Vec<egui_plot::GridMark>, f64) {
    let Some(step) = crate::plot::nice_step(input.base_step_size) else {
        return (Vec::new(), 1.0);
    };
    let decade = 10f64.powf(step.log10().floor());
    // Thick lines on the next power of ten (every 10, 5 or 2 steps).
    let major = decade * 10.0;
    let lo = input.bounds.0.max(limit.0);
    let hi = input.bounds.1.min(limit.1);
    let ticks = crate::plot::Ticks::with_step(lo, hi, step);
    let marks = ticks
        .values
        .iter()
        .map(|&value| {
            let on_major = (value / major - (value / major).round()).abs() < 1e-9;
            egui_plot::GridMark {
                value,
                step_size: if on_major { major } else { step },
            }
        })
        .collect();
    (marks, step)
}

/// What a line of the legend shows: a sample of a line (colour, style, width) or, without a
/// style, a filled swatch.
type LegendEntry = (String, egui::Color32, Option<LineStyle>, f32);

/// The legend's entries of the plots shown: with one plot each curve by its name; with several,
/// each foot and kind of curve once ("left, estimated"), the thin cycles left out, the filled
/// bands by name (the ± 1 SD of each foot once).
fn legend_entries(datas: &[PlotData]) -> Vec<LegendEntry> {
    let mut seen: Vec<LegendEntry> = Vec::new();
    let mut add = |e: LegendEntry| {
        if !seen.iter().any(|s| s.0 == e.0) {
            seen.push(e);
        }
    };
    // Several plots, or cycles (a mean and a band per curve): the feet and kinds once each.
    let several = datas.len() > 1 || datas.iter().any(|d| !d.areas.is_empty());
    for d in datas {
        for a in &d.areas {
            let name = match (several, a.name.contains("corpus")) {
                (true, false) => "± 1 SD over the cycles".to_string(),
                _ => a.name.clone(),
            };
            add((name, a.colour.gamma_multiply(2.5), None, 0.0));
        }
        for c in d.series.iter().filter(|c| !c.thin) {
            let name = match (several, c.side) {
                (true, Some(side)) => {
                    let kind = match c.kind {
                        SeriesKind::Measured => "measured",
                        SeriesKind::Estimated => "estimated",
                        SeriesKind::Adapted => "adapted",
                    };
                    format!("{}, {kind}", side.name())
                }
                _ => c.name.clone(),
            };
            add((name, c.colour, Some(c.kind.style()), c.kind.width()));
        }
        if d.zero_line {
            add((
                "0: the ground cannot pull".into(),
                egui::Color32::from_rgb(230, 90, 90),
                Some(LineStyle::dashed_loose()),
                1.0,
            ));
        }
    }
    seen
}

/// The legend, in a row under the plots (the plot's own legend draws dots and covers the
/// curves' ends): each entry after a sample of its line, in its colour, width and style
/// ([`legend_entries`]).
fn legend_ui(ui: &mut egui::Ui, datas: &[PlotData]) {
    let seen = legend_entries(datas);
    if seen.is_empty() {
        return;
    }
    // One row (placed by the panel's bottom-up layout under the plot), cut at the panel's edge:
    // a row that wraps there is measured one line short in that layout, and the panel grew.
    ui.horizontal(|ui| {
        ui.spacing_mut().item_spacing.x = 4.0;
        for (name, colour, style, width) in seen {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(26.0, 10.0), egui::Sense::hover());
            let (a, b) = (rect.left_center(), rect.right_center());
            let stroke = egui::Stroke::new(width, colour);
            let painter = ui.painter();
            let Some(style) = style else {
                painter.rect_filled(rect.shrink2(egui::vec2(1.0, 1.5)), 1.0, colour);
                ui.label(egui::RichText::new(name).small().color(colour));
                ui.add_space(8.0);
                continue;
            };
            match style {
                LineStyle::Solid => {
                    painter.line_segment([a, b], stroke);
                }
                LineStyle::Dashed { length } => {
                    painter.extend(egui::Shape::dashed_line(
                        &[a, b],
                        stroke,
                        length,
                        length * 0.6,
                    ));
                }
                LineStyle::Dotted { spacing } => {
                    painter.extend(egui::Shape::dotted_line(
                        &[a, b],
                        colour,
                        spacing,
                        width * 0.6,
                    ));
                }
            }
            ui.label(egui::RichText::new(name).small().color(colour));
            ui.add_space(8.0);
        }
    });
}

/// The narrowest time span the plot zooms to, as a fraction of the whole.
const MIN_SPAN_FRACTION: f64 = 1.0 / 500.0;

/// `(a, b)` kept inside `full`: no wider than it, no narrower than [`MIN_SPAN_FRACTION`] of
/// it, shifted back inside when it strays past an end.
pub fn keep_within(span: (f64, f64), full: (f64, f64)) -> (f64, f64) {
    let whole = full.1 - full.0;
    if !(span.0.is_finite() && span.1.is_finite() && whole > 0.0) {
        return full;
    }
    let mid = 0.5 * (span.0 + span.1);
    let w = (span.1 - span.0).clamp(whole * MIN_SPAN_FRACTION, whole);
    // min then max, not clamp: at the whole width `full.1 - w` may fall a rounding below `full.0`.
    let a = (mid - 0.5 * w).min(full.1 - w).max(full.0);
    (a, a + w)
}

/// The y range of the curves' points inside the time span `(a, b)` (and 0 when the plot draws
/// its zero line), with 6 % of room above and below; `None` when no point is inside.
pub fn y_range_in(series: &[Series], span: (f64, f64), zero: bool) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in series.iter().flat_map(|c| &c.points) {
        if p[0] >= span.0 && p[0] <= span.1 && p[1].is_finite() {
            lo = lo.min(p[1]);
            hi = hi.max(p[1]);
        }
    }
    if !lo.is_finite() {
        return None;
    }
    if zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    let pad = if hi > lo {
        0.06 * (hi - lo)
    } else {
        1.0f64.max(0.06 * hi.abs())
    };
    Some((lo - pad, hi + pad))
}

/// Inside the plot, before its items: the time span shown (last frame's, moved by the plain
/// mouse wheel over the plot and kept inside the data) and the y axis fitted to the curves in
/// that span. Returns them: (x span, y range), `None` when no curve has a value in the span.
fn view_span(
    plot: &mut egui_plot::PlotUi,
    data: &PlotData,
    full: (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let b = plot.plot_bounds();
    let shown = (b.min()[0], b.max()[0]);
    let mut span = shown;
    let wheel = plot.ctx().input(|i| i.smooth_scroll_delta);
    if plot.response().hovered() && wheel != egui::Vec2::ZERO {
        let px = f64::from(plot.response().rect.width().max(1.0));
        // Either wheel direction moves time: down or right shows later instants.
        let dx = -f64::from(wheel.x + wheel.y) * (span.1 - span.0) / px;
        span = (span.0 + dx, span.1 + dx);
    }
    let span = keep_within(span, full);
    if (span.0 - shown.0).abs() > 1e-12 || (span.1 - shown.1).abs() > 1e-12 {
        plot.set_plot_bounds_x(span.0..=span.1);
    }
    let areas = data.areas.iter().flat_map(|a| {
        a.x.iter()
            .zip(a.lo.iter().zip(&a.hi))
            .filter(|(x, _)| **x >= span.0 && **x <= span.1)
            .flat_map(|(_, (lo, hi))| [*lo, *hi])
    });
    let (alo, ahi) = areas
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |r, v| {
            (r.0.min(v), r.1.max(v))
        });
    let fitted = y_range_in(&data.series, span, data.zero_line).map(|(lo, hi)| {
        if alo <= ahi {
            let pad = 0.06 * (ahi - alo);
            (lo.min(alo - pad), hi.max(ahi + pad))
        } else {
            (lo, hi)
        }
    });
    if let Some((lo, hi)) = fitted {
        let (y0, y1) = (b.min()[1], b.max()[1]);
        if ((lo - y0).abs() + (hi - y1).abs()) > 1e-3 * (hi - lo) {
            // A zoom this frame moves the span after this: fit again at the next frame.
            plot.ctx().request_repaint();
        }
        plot.set_plot_bounds_y(lo..=hi);
    }
    fitted.map(|y| (span, y))
}

/// The plot panel's own state: which curves, how they are shown, and where it was last drawn.
#[derive(Debug)]
pub struct PlotsPanel {
    /// The top plot's curves (the one exported).
    pub choice: PlotChoice,
    /// The plots stacked under it, top to bottom, sharing its time axis and cursor.
    pub more: Vec<PlotChoice>,
    /// Each plot's choice, data area on screen and x range, as last drawn, top to bottom.
    pub areas: Vec<(PlotChoice, egui::Rect, (f64, f64))>,
    /// How the plot shows its curves (units, time or gait cycle).
    pub view: PlotView,
    /// Reset the plot's zoom at the next frame.
    pub reset: bool,
    /// The plot's data area on screen and the x range it shows, as last drawn (a click there
    /// sets the time; tests read it).
    pub area: Option<(egui::Rect, (f64, f64))>,
    /// The plot panel's rectangle as last laid out (tests read it: its height must stay what
    /// the splitter set).
    pub panel: Option<egui::Rect>,
    /// The y range the plot showed at its last frame (fitted to the curves in the time span
    /// shown).
    pub y: Option<(f64, f64)>,
}

impl Default for PlotsPanel {
    fn default() -> Self {
        PlotsPanel {
            choice: PlotChoice::Vertical,
            more: Vec::new(),
            areas: Vec::new(),
            view: PlotView::default(),
            reset: false,
            area: None,
            panel: None,
            y: None,
        }
    }
}

impl PlotsPanel {
    /// The plot's data for the trial on screen and the current choice, with the adapted
    /// motion's curves when they are asked for.
    pub fn data(&self, s: &Shared, adapted: Option<&Analysis>) -> PlotData {
        self.data_of(s, self.choice, adapted)
    }

    /// The data of the plot of `choice`.
    pub fn data_of(&self, s: &Shared, choice: PlotChoice, adapted: Option<&Analysis>) -> PlotData {
        match &s.loaded {
            Some(l) => plot_data(l, choice, self.view, adapted),
            None => PlotData::default(),
        }
    }

    /// The plots shown, top to bottom: the top one's choice, then the others (each once).
    pub fn stack(&self) -> Vec<PlotChoice> {
        let mut out = vec![self.choice];
        for c in &self.more {
            if !out.contains(c) {
                out.push(*c);
            }
        }
        out
    }

    /// Sets the plots shown from their names (the settings' or the command line's), top to
    /// bottom; names no choice has are passed over, and nothing changes when none is known.
    pub fn set_stack<S: AsRef<str>>(&mut self, names: &[S]) {
        let known: Vec<PlotChoice> = names
            .iter()
            .filter_map(|n| PlotChoice::parse(n.as_ref()))
            .collect();
        if let Some((first, rest)) = known.split_first() {
            self.choice = *first;
            self.more = rest.to_vec();
        }
    }

    /// The names of the plots shown, as the settings keep them.
    pub fn stack_names(&self) -> Vec<String> {
        self.stack().iter().map(|c| c.name().to_string()).collect()
    }

    /// A proposed file name for an export of the plots: the trial's, then each plot's.
    fn file_name(&self, s: &Shared, ext: &str) -> String {
        let trial = s.loaded.as_ref().map_or("locoproof".to_string(), |l| {
            let n = l.name.rsplit('/').next().unwrap_or(&l.name);
            n.split(' ').next().unwrap_or(n).to_string()
        });
        let plots = self.stack_names().join("+").replace(' ', "-");
        format!("{trial}-{plots}.{ext}")
    }

    /// The bytes of an export of the plots shown (CSV, PNG or SVG): every plot of the stack, top
    /// to bottom, on one time axis.
    pub fn export(
        &self,
        s: &Shared,
        adapted: Option<&Analysis>,
        what: &Request,
    ) -> Result<Vec<u8>, String> {
        let Some(l) = &s.loaded else {
            return Err("no trial".into());
        };
        let stack = self.stack();
        let datas: Vec<PlotData> = stack.iter().map(|c| self.data_of(s, *c, adapted)).collect();
        let charts: Vec<crate::plot::Chart> = stack
            .iter()
            .zip(&datas)
            .map(|(c, d)| chart_of(d, l, &format!("{}: {}, {}", l.name, d.y_label, c.sign())))
            .collect();
        match what {
            Request::ExportPlotImage { png: true } => {
                crate::plot::stack_png(&charts).map_err(|e| e.to_string())
            }
            Request::ExportPlotImage { png: false } => crate::plot::stack_svg(&charts)
                .map(String::into_bytes)
                .map_err(|e| e.to_string()),
            _ => Ok(stack_csv(&stack, &datas).into_bytes()),
        }
    }

    /// The plot panel: the choice of curves and units, the export menu, the plots stacked
    /// (one time axis and cursor for all: a zoom or pan of one is every one's), the notes and
    /// legend under them; a click on a plot moves in time.
    pub fn ui(&mut self, ui: &mut egui::Ui, s: &mut Shared, adapted: Option<&Analysis>) {
        self.controls_ui(ui, s);
        let names = self.stack_names();
        if s.settings.plots != names {
            s.settings.plots = names;
        }
        let stack = self.stack();
        let datas: Vec<PlotData> = stack.iter().map(|c| self.data_of(s, *c, adapted)).collect();
        let Some(l) = &s.loaded else {
            // A panel takes its content's height: filled, it keeps what the splitter set.
            ui.allocate_space(ui.available_size_before_wrap());
            return;
        };
        // One time span for all (the data's widest), with a little room at each end so that the
        // first and last tick labels are not cut (the ticks themselves stop at the data's ends).
        let (x0, x1) = datas
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |r, d| {
                (r.0.min(d.x_range.0), r.1.max(d.x_range.1))
            });
        let full = (x0 - 0.015 * (x1 - x0), x1 + 0.015 * (x1 - x0));
        let cycle = self.view.gait_cycle;
        let now = s.time_s;
        let mut clicked = None;
        let reset = std::mem::take(&mut self.reset);
        self.areas.clear();
        ui.with_layout(egui::Layout::bottom_up(egui::Align::Min), |ui| {
            notes_ui(ui, &datas, l, cycle);
            legend_ui(ui, &datas);
            // What is left above the notes is the plots': the panel's content fills it exactly,
            // so that the panel keeps the height its splitter set (a panel shrinks to its
            // content, and a guessed notes height made it shrink at every frame).
            ui.with_layout(egui::Layout::top_down(egui::Align::Min), |ui| {
                let gap = ui.spacing().item_spacing.y;
                let n = datas.len() as f32;
                let each = ((ui.available_height() - gap * (n - 1.0)) / n).max(60.0);
                for (k, (choice, data)) in stack.iter().zip(&datas).enumerate() {
                    let last = k + 1 == datas.len();
                    let stacked = datas.len() > 1;
                    let (name, unit) = name_and_unit(&data.y_label);
                    let mut plot = self
                        .plot_of(*choice, data, l, full)
                        .height(each)
                        .show_axes([last, true]);
                    if stacked {
                        // A rotated name is taller than a stacked plot and overlapped its
                        // neighbours': the unit on the axis, the name in the plot's corner.
                        plot = plot.y_axis_label(unit);
                    }
                    if reset {
                        plot = plot.reset();
                    }
                    if let Some(t) = self.one_plot_ui(ui, plot, data, l, (now, full)) {
                        clicked = Some(t.clamp(x0, x1));
                    }
                    if let Some(a) = self.areas.last_mut() {
                        a.0 = *choice;
                        if stacked {
                            ui.painter().text(
                                a.1.left_top() + egui::vec2(6.0, 2.0),
                                egui::Align2::LEFT_TOP,
                                name,
                                egui::FontId::proportional(12.0),
                                ui.visuals().strong_text_color(),
                            );
                        }
                    }
                }
            });
        });
        if let Some(t) = clicked.filter(|_| !cycle) {
            s.seek(t);
        }
    }

    /// One plot of the stack shown; its area kept (the first's also in `area` and `y`). Returns
    /// the time clicked at. `at`: the current time and the whole x span.
    fn one_plot_ui(
        &mut self,
        ui: &mut egui::Ui,
        plot: Plot<'_>,
        data: &PlotData,
        l: &Loaded,
        at: (f64, (f64, f64)),
    ) -> Option<f64> {
        let (now, full) = at;
        let cycle = self.view.gait_cycle;
        let colours = (
            ui.visuals().strong_text_color(),
            ui.visuals().weak_text_color(),
        );
        let mut pointer = None;
        let response = plot.show(ui, |plot| {
            let shown = view_span(plot, data, full);
            let frame = *plot.transform().frame();
            let scale = shown.map(|(x, y)| Scale {
                x_shown: x,
                px_per_x: f64::from(frame.width()) / (x.1 - x.0),
                px_per_y: f64::from(frame.height()) / (y.1 - y.0),
            });
            draw_curves(plot, data, scale);
            if !cycle {
                draw_events(plot, l, now, colours);
            }
            pointer = plot.pointer_coordinate();
        });
        let t = &response.transform;
        let shown = (t.bounds().min()[0], t.bounds().max()[0]);
        if self.areas.is_empty() {
            self.area = Some((*t.frame(), shown));
            self.y = Some((t.bounds().min()[1], t.bounds().max()[1]));
        }
        self.areas.push((self.choice, *t.frame(), shown));
        if response.response.clicked() {
            return pointer.map(|p| p.x);
        }
        None
    }

    /// The row over the plot: the curves' choice, the units, the time or cycle axis, a reset
    /// of the zoom, and the export menu.
    fn controls_ui(&mut self, ui: &mut egui::Ui, s: &mut Shared) {
        ui.horizontal(|ui| {
            let label = ui.label("plot");
            // One column per group, side by side: fifteen rows in one column would scroll.
            egui::ComboBox::from_id_salt("plot_choice")
                .selected_text(self.choice.name())
                .show_ui(ui, |ui| {
                    ui.horizontal_top(|ui| {
                        for (heading, choices) in PlotChoice::GROUPS {
                            ui.vertical(|ui| {
                                ui.label(egui::RichText::new(heading).weak().small());
                                for &c in choices {
                                    ui.selectable_value(&mut self.choice, c, c.name());
                                }
                            });
                        }
                    });
                })
                .response
                .labelled_by(label.id);
            self.stack_menu_ui(ui);
            ui.separator();
            let stack = self.stack();
            // Angles have nothing to divide: a stack of angles only shows no such box.
            let unit = match (
                stack.iter().any(|c| c.is_grf()),
                stack.iter().any(|c| !c.is_grf() && !c.is_angle()),
            ) {
                (true, true) => Some("% BW, N·m/kg"),
                (false, true) => Some("N·m/kg"),
                (true, false) => Some("% BW"),
                (false, false) => None,
            };
            if let Some(unit) = unit {
                ui.checkbox(&mut self.view.normalised, unit)
                    .on_hover_text("divided by the body weight (GRF) or the body mass (moments)");
            }
            ui.checkbox(&mut self.view.gait_cycle, "% gait cycle")
                .on_hover_text(
                    "each cycle from a heel strike to the next of the same foot, 0–100 %",
                );
            if ui.button("Reset view").clicked() {
                self.reset = true;
            }
            ui.menu_button("Export", |ui| {
                for (text, r) in [
                    ("PNG image…", Request::ExportPlotImage { png: true }),
                    ("SVG image…", Request::ExportPlotImage { png: false }),
                    ("data as CSV…", Request::ExportPlotCsv),
                ] {
                    if ui.button(text).clicked() {
                        ui.close();
                        let ext = match r {
                            Request::ExportPlotImage { png: true } => "png",
                            Request::ExportPlotImage { png: false } => "svg",
                            _ => "csv",
                        };
                        let name = self.file_name(s, ext);
                        s.ask_file(r, &name);
                    }
                }
            });
        });
    }

    /// The menu of the plots stacked under the top one: a box per choice, in the menu's order.
    fn stack_menu_ui(&mut self, ui: &mut egui::Ui) {
        let n = self.stack().len();
        ui.menu_button(format!("stacked: {n}"), |ui| {
            ui.label("plots under the top one (one time axis):");
            for c in PlotChoice::GROUPS
                .iter()
                .flat_map(|(h, cs)| cs.iter().enumerate().map(move |(i, c)| (i, *h, *c)))
            {
                let (i, heading, c) = c;
                if i == 0 {
                    ui.label(egui::RichText::new(heading).weak().small());
                }
                if c == self.choice {
                    continue;
                }
                let mut on = self.more.contains(&c);
                if ui.checkbox(&mut on, c.name()).changed() {
                    if on {
                        self.more.push(c);
                        self.more
                            .sort_by_key(|m| PlotChoice::ALL.iter().position(|a| a == m));
                    } else {
                        self.more.retain(|m| *m != c);
                    }
                }
            }
        })
        .response
        .on_hover_text("several plots stacked, sharing the time axis and the cursor");
    }

    /// The plot itself: its grid, tick labels, hover text, axes, and what zooms and pans.
    fn plot_of(
        &self,
        choice: PlotChoice,
        data: &PlotData,
        l: &Loaded,
        full: (f64, f64),
    ) -> Plot<'static> {
        let (x0, x1) = data.x_range;
        let x_step = Rc::new(Cell::new(1.0f64));
        let y_step = Rc::new(Cell::new(1.0f64));
        let (xs, ys) = (Rc::clone(&x_step), Rc::clone(&y_step));
        let (xf, yf) = (Rc::clone(&x_step), Rc::clone(&y_step));
        let cycle = self.view.gait_cycle;
        let unit = data
            .y_label
            .rsplit('(')
            .next()
            .unwrap_or("")
            .trim_end_matches(')')
            .to_string();
        let link = egui::Id::unique(("plots linked", &l.name, cycle));
        Plot::new(("plot", &l.name, choice, cycle, self.view.normalised))
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .show_background(false)
            .grid_spacing(40.0..=300.0)
            .x_grid_spacer(move |i| {
                // Time lines 64 px apart at least (not 40): egui_plot labels the x axis only where
                // its marks are 60 px apart or more, so each line of the finest grid gets its time.
                let i = egui_plot::GridInput {
                    base_step_size: i.base_step_size * 1.6,
                    ..i
                };
                let (m, s) = nice_grid(i, (x0, x1));
                xs.set(s);
                m
            })
            .y_grid_spacer(move |i| {
                let (m, s) = nice_grid(i, (f64::NEG_INFINITY, f64::INFINITY));
                ys.set(s);
                m
            })
            .x_axis_formatter(move |m, _| crate::plot::tick_label(m.value, xf.get()))
            .y_axis_formatter(move |m, _| crate::plot::tick_label(m.value, yf.get()))
            .label_formatter(move |pos| Some(hover_text(pos, cycle, &unit)))
            .x_axis_label(data.x_label.clone())
            .y_axis_label(data.y_label.clone())
            .default_x_bounds(full.0, full.1)
            .auto_bounds([false, true])
            // Time alone zooms (Ctrl+wheel, a right-drag box) and pans (a drag; the wheel, below);
            // the y axis follows the curves in the span shown.
            .allow_zoom([true, false])
            .allow_scroll(false)
            .allow_drag([true, false])
            .allow_boxed_zoom(true)
    }
}

/// The hover text: the curve's name, and the time (or % of the cycle) and value.
fn hover_text(pos: &egui_plot::HoverPosition<'_>, cycle: bool, unit: &str) -> String {
    let (name, p) = match pos {
        egui_plot::HoverPosition::NearDataPoint {
            plot_name,
            position,
            ..
        } => (*plot_name, *position),
        egui_plot::HoverPosition::Elsewhere { position } => ("", *position),
    };
    let x = if cycle {
        format!("{:.0} %", p.x)
    } else {
        format!("{:.3} s", p.x)
    };
    if name.is_empty() {
        format!("{x}\n{:.1} {unit}", p.y)
    } else {
        format!("{name}\n{x}: {:.1} {unit}", p.y)
    }
}

/// The notes and warnings under the plot, one line each, cut to the width (the whole text on
/// hover).
fn notes_ui(ui: &mut egui::Ui, datas: &[PlotData], l: &Loaded, cycle: bool) {
    let too_many = l.labels.labels().len() > MAX_EVENT_LINES;
    let once = |lists: Vec<&Vec<String>>| {
        let mut out: Vec<String> = Vec::new();
        for n in lists.into_iter().flatten() {
            if !out.contains(n) {
                out.push(n.clone());
            }
        }
        out
    };
    let mut notes = once(datas.iter().map(|d| &d.notes).collect());
    let warnings = once(datas.iter().map(|d| &d.warnings).collect());
    if too_many && !cycle {
        notes.push(format!(
            "{} hand labels: too many to draw as lines here (see the track)",
            l.labels.labels().len()
        ));
    }
    if !notes.is_empty() {
        let text = super::plain(&notes.join(" · "));
        ui.add(egui::Label::new(egui::RichText::new(&text).small().weak()).truncate())
            .on_hover_text(text);
    }
    if !warnings.is_empty() {
        let text = super::plain(&warnings.join(" · "));
        ui.add(
            egui::Label::new(
                egui::RichText::new(&text)
                    .small()
                    .color(egui::Color32::from_rgb(255, 170, 90)),
            )
            .truncate(),
        )
        .on_hover_text(text);
    }
}

/// The curves, each finite run a line, and the zero line when the ground would pull.
fn draw_curves(plot: &mut egui_plot::PlotUi, data: &PlotData, scale: Option<Scale>) {
    for a in &data.areas {
        plot.add(
            egui_plot::FilledArea::new(a.name.clone(), &a.x, &a.lo, &a.hi).fill_color(a.colour),
        );
    }
    for c in &data.series {
        for run in finite_runs(&c.points) {
            // Only the points the line needs at this zoom (within a quarter pixel of them all).
            let run = match scale {
                Some(scale) => decimate::decimate(&run, scale, 0.25),
                None => run,
            };
            let line = Line::new(c.name.clone(), PlotPoints::from(run));
            plot.line(if c.thin {
                line.color(c.colour.gamma_multiply(0.5)).width(0.8)
            } else {
                line.color(c.colour)
                    .width(c.kind.width())
                    .style(c.kind.style())
            });
        }
    }
    if data.zero_line {
        plot.hline(
            HLine::new("0: the ground cannot pull", 0.0)
                .color(egui::Color32::from_rgb(230, 90, 90))
                .style(LineStyle::dashed_loose()),
        );
    }
}

/// The hand labels in the feet's colours (solid at heel strikes, dashed at toe offs), the
/// file's events thin and grey (unnamed: out of the legend), and the current time `now`;
/// `colours`: the text's strong and weak colours.
fn draw_events(
    plot: &mut egui_plot::PlotUi,
    l: &Loaded,
    now: f64,
    colours: (egui::Color32, egui::Color32),
) {
    let labels = l.labels.labels();
    if labels.len() <= MAX_EVENT_LINES {
        for label in labels {
            let style = match label.event {
                GaitEvent::HeelStrike => LineStyle::Solid,
                GaitEvent::ToeOff => LineStyle::dashed_loose(),
            };
            plot.vline(
                VLine::new("", label.time_s)
                    .color(timeline::foot_colour(label.side))
                    .style(style),
            );
        }
    }
    if l.trial.events.len() <= MAX_EVENT_LINES {
        for e in &l.trial.events {
            plot.vline(
                VLine::new("", e.time_s)
                    .color(colours.1)
                    .width(0.8)
                    .style(LineStyle::dotted_dense()),
            );
        }
    }
    plot.vline(VLine::new("", now).color(colours.0));
}

/// A plot's y label, `knee angle (deg)`, as its name and its unit: `("knee angle", "deg")`
/// (the whole label and no unit when it has none in parentheses).
fn name_and_unit(label: &str) -> (String, String) {
    match label.rsplit_once(" (") {
        Some((name, unit)) if unit.ends_with(')') => {
            (name.to_string(), unit.trim_end_matches(')').to_string())
        }
        _ => (label.to_string(), String::new()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The menus' groups hold every choice once, in `ALL`'s order: a choice added to one list
    /// and not the other would be missing from the menus.
    #[test]
    fn the_menu_groups_hold_every_choice_once() {
        let grouped: Vec<PlotChoice> = PlotChoice::GROUPS
            .iter()
            .flat_map(|(_, cs)| cs.iter().copied())
            .collect();
        assert_eq!(grouped, PlotChoice::ALL.to_vec());
    }

    /// 1-2-5 steps from the minimum spacing, thick lines on round values, none beyond the limit,
    /// nothing for a degenerate axis.
    #[test]
    fn nice_grid_steps() {
        let all = (f64::NEG_INFINITY, f64::INFINITY);
        let (marks, step) = nice_grid(
            egui_plot::GridInput {
                bounds: (-30.0, 830.0),
                base_step_size: 175.0,
            },
            all,
        );
        assert_eq!(step, 200.0);
        let values: Vec<f64> = marks.iter().map(|m| m.value).collect();
        assert_eq!(values, [0.0, 200.0, 400.0, 600.0, 800.0]);
        assert_eq!(marks[0].step_size, 1000.0);
        assert_eq!(marks[1].step_size, 200.0);
        let (marks, step) = nice_grid(
            egui_plot::GridInput {
                bounds: (0.0, 2.6),
                base_step_size: 0.3,
            },
            (0.0, 2.2),
        );
        assert_eq!(step, 0.5);
        let values: Vec<f64> = marks.iter().map(|m| m.value).collect();
        assert_eq!(
            values,
            [0.0, 0.5, 1.0, 1.5, 2.0],
            "none after the data's end"
        );
        assert!(nice_grid(
            egui_plot::GridInput {
                bounds: (0.0, 1.0),
                base_step_size: 0.0,
            },
            all
        )
        .0
        .is_empty());
    }

    /// A time span is kept inside the whole (no wider, no narrower than the minimum, shifted
    /// back past an end); the y range holds the points inside the span only, with its room.
    #[test]
    fn spans_stay_inside_and_y_fits_the_span() {
        let whole = (0.0, 10.0);
        assert_eq!(keep_within((-1.0, 0.5), whole), (0.0, 1.5));
        assert_eq!(keep_within((9.0, 12.0), whole), (7.0, 10.0));
        assert_eq!(keep_within((-5.0, 20.0), whole), whole);
        assert_eq!(keep_within((f64::NAN, 1.0), whole), whole);
        let (a, b) = keep_within((5.0, 5.0), whole);
        assert!((b - a - 10.0 * MIN_SPAN_FRACTION).abs() < 1e-12 && (a + b - 10.0).abs() < 1e-12);
        let s = [Series {
            name: "s".into(),
            colour: egui::Color32::WHITE,
            points: vec![[0.0, 100.0], [1.0, -5.0], [2.0, 7.0], [3.0, f64::NAN]],
            kind: SeriesKind::Measured,
            side: None,
            thin: false,
        }];
        let close = |got: Option<(f64, f64)>, want: (f64, f64)| {
            let g = got.unwrap();
            assert!(
                (g.0 - want.0).abs() < 1e-9 && (g.1 - want.1).abs() < 1e-9,
                "{g:?}"
            );
        };
        close(y_range_in(&s, (0.5, 2.5), false), (-5.72, 7.72));
        close(y_range_in(&s, (1.5, 3.5), false), (6.0, 8.0));
        close(y_range_in(&s, (1.5, 3.5), true), (-0.42, 7.42));
        assert_eq!(y_range_in(&s, (10.0, 11.0), false), None);
    }

    /// Gait cycles: each from one heel strike to the next, 101 points, NaN between cycles;
    /// NaN runs split a curve.
    #[test]
    fn cycles_and_runs() {
        let pts: Vec<[f64; 2]> = (0..=300).map(|i| [i as f64 / 100.0, i as f64]).collect();
        let c = over_cycles(&pts, &[0.5, 1.5, 2.5]);
        assert_eq!(c.len(), 2 * 102);
        assert_eq!(c[0], [0.0, 50.0]);
        assert_eq!(c[100], [100.0, 150.0]);
        assert!(c[101][0].is_nan());
        assert!((c[102 + 50][1] - 200.0).abs() < 1e-9);
        let runs = finite_runs(&[[0.0, 1.0], [1.0, f64::NAN], [2.0, 2.0], [3.0, 3.0]]);
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[1].len(), 2);
        assert!(value_at(&pts, 5.0).is_nan());
    }
}
