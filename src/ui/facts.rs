//! What can be said about a trial before (and without) any model: which points are markers and
//! which are a model's outputs stored as points, how many markers are there at each frame and
//! the first frame where all of them are, the walking direction, and the force plates'
//! contacts. Computed once when a trial opens; the scene, the timeline, the plots and the
//! panels read it, so that a trial whose model cannot be built still shows all of this.
//!
//! Model outputs stored as points (Vicon Plug-in Gait and others): the labels a C3D file lists in
//! `POINT:ANGLES`, `POINT:FORCES`, `POINT:MOMENTS`, `POINT:POWERS` and `POINT:REACTIONS`, names
//! ending in Angle(s), Force(s), Moment(s), Power(s), the Plug-in Gait segment axes (`PELO`,
//! `LFEA`, `RTIP`, …), the centre of mass (`CentreOfMass`, `COM`…) and computed joint centres
//! (`LHJC`, `RKJC`…, names ending in `JC`): none of these is a marker on the skin, so none is
//! drawn as one.

use glam::DVec3;

use crate::session::{Foot, PlateAssignment, PlateChoice};
use crate::trial::{Side, Trial};

/// Why a point is not drawn as a marker.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NotAMarker {
    /// Listed by the file as a model output (`POINT:ANGLES` …), or named like one.
    ModelOutput,
    /// A computed joint centre or centre of mass.
    ComputedCentre,
    /// A segment axis point of Plug-in Gait (origin, anterior, lateral, proximal).
    SegmentAxis,
}

impl NotAMarker {
    pub fn describe(self) -> &'static str {
        match self {
            NotAMarker::ModelOutput => "model output (angle, force, moment or power)",
            NotAMarker::ComputedCentre => "computed joint centre or centre of mass",
            NotAMarker::SegmentAxis => "segment axis point of a model",
        }
    }
}

/// A contact on one force plate: vertical force above the threshold for at least 50 ms.
#[derive(Clone, Debug, PartialEq)]
pub struct PlateContact {
    pub plate: String,
    /// The plate's place among the trial's ground-reaction series (its colour).
    pub series: usize,
    pub on_s: f64,
    /// `None` when the contact lasts to the end of the recording.
    pub off_s: Option<f64>,
    /// The foot: the user's choice, else the one found (the analysis's, or the reaction's
    /// own in a per-foot GRF file); `None` when unknown or declared invalid.
    pub side: Option<Foot>,
    /// The contact's last sample above the threshold, s (what a choice is matched with).
    pub last_s: f64,
    /// The foot found without the user (the analysis's, or the record's).
    pub auto_side: Option<Foot>,
    /// The user's choice (the session's `plates`).
    pub choice: Option<PlateChoice>,
}

impl PlateContact {
    /// Takes the user's choice for this contact from `choices` (none: the foot found).
    pub fn choose(&mut self, choices: &[PlateAssignment]) {
        self.choice = crate::session::plate_choice(choices, &self.plate, self.on_s, self.last_s);
        self.side = match self.choice {
            Some(c) => c.side().and_then(foot_of),
            None => self.auto_side,
        };
    }
}

/// The foot of a side (`None` for a general context).
pub fn foot_of(s: Side) -> Option<Foot> {
    match s {
        Side::Left => Some(Foot::Left),
        Side::Right => Some(Foot::Right),
        Side::General => None,
    }
}

/// The walking direction and the body's axes in the lab.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkAxes {
    pub up: DVec3,
    pub forward: DVec3,
    pub right: DVec3,
    /// Where `forward` comes from ("the markers' displacement", "lab X").
    pub source: &'static str,
}

/// What a trial holds, said without a model.
#[derive(Clone, Debug)]
pub struct TrialFacts {
    /// Per point of `trial.markers`: `None` for a marker, else why it is not drawn as one.
    pub not_marker: Vec<Option<NotAMarker>>,
    /// Markers (points that are not model outputs) present at each frame.
    pub present: Vec<u32>,
    /// How many points are markers holding data somewhere in the trial.
    pub markers: usize,
    /// The first frame where every marker is present; `None` when no frame has them all.
    pub first_full_frame: Option<usize>,
    /// The frame with the most markers present (the first of them).
    pub fullest_frame: Option<usize>,
    pub axes: WalkAxes,
    pub plate_contacts: Vec<PlateContact>,
    /// Where the landmarks the model needs are missing ([`gap_runs`], from the analysis).
    pub gaps: Vec<GapRun>,
    /// The same, as the timeline draws it: one span per stretch of frames alike ([`gap_spans`]).
    pub gap_spans: Vec<GapSpan>,
}

/// A stretch of frames where some needed landmark is missing: `filled` when every landmark
/// missing there is filled by the spline, else some stay missing; the landmarks missing in it.
#[derive(Clone, Debug, PartialEq)]
pub struct GapSpan {
    pub frames: [usize; 2],
    pub filled: bool,
    pub labels: Vec<String>,
}

/// The runs of [`gap_runs`] over a trial of `frames` frames as spans of frames alike (none,
/// filled, missing): a row drawn with one bar per span (a bar per landmark's run drew dozens
/// of overlapping bars where a trial's markers all leave the volume together).
pub fn gap_spans(runs: &[GapRun], frames: usize) -> Vec<GapSpan> {
    // 0: no gap; 1: filled only; 2: some landmark stays missing.
    let mut state = vec![0u8; frames];
    for r in runs {
        let level = if r.filled { 1 } else { 2 };
        for s in state.iter_mut().take(r.frames[1] + 1).skip(r.frames[0]) {
            *s = (*s).max(level);
        }
    }
    let mut out = Vec::new();
    let mut f = 0;
    while f < frames {
        let level = state[f];
        let start = f;
        while f < frames && state[f] == level {
            f += 1;
        }
        if level == 0 {
            continue;
        }
        let frames = [start, f - 1];
        let mut labels: Vec<String> = runs
            .iter()
            .filter(|r| r.frames[0] <= frames[1] && frames[0] <= r.frames[1])
            .map(|r| r.label.clone())
            .collect();
        labels.dedup();
        out.push(GapSpan {
            frames,
            filled: level == 1,
            labels,
        });
    }
    out
}

/// A run of frames where a landmark the model needs has no sample in the file: filled by the
/// pipeline's spline (an interior gap no longer than it fills), or left missing (at the trial's
/// ends, or too long: the centres built on it, and the dynamics, have no value there).
#[derive(Clone, Debug, PartialEq)]
pub struct GapRun {
    pub label: String,
    /// First and last frames of the run.
    pub frames: [usize; 2],
    pub filled: bool,
}

/// The runs of missing samples of each landmark of the model's gap reports, in the trial's
/// markers; a run is filled unless the report lists it among the ends' or the unfilled ones.
pub fn gap_runs(trial: &Trial, reports: &[crate::model::pipeline::GapReport]) -> Vec<GapRun> {
    let mut out = Vec::new();
    for r in reports {
        let Some(m) = trial.markers.find(&r.label) else {
            continue;
        };
        let left_missing = |a: usize, b: usize| {
            r.missing_at_ends
                .iter()
                .chain(&r.unfilled)
                .any(|[x, y]| *x <= b && a <= *y)
        };
        let mut start = None;
        for f in 0..=trial.frames() {
            let missing = f < trial.frames() && !trial.markers.at(f, m).is_finite();
            match (missing, start) {
                (true, None) => start = Some(f),
                (false, Some(a)) => {
                    let b = f - 1;
                    out.push(GapRun {
                        label: r.label.clone(),
                        frames: [a, b],
                        filled: !left_missing(a, b),
                    });
                    start = None;
                }
                _ => {}
            }
        }
    }
    out
}

/// The label without a subject prefix (`Subject:LASI` → `LASI`).
pub fn bare_label(label: &str) -> &str {
    label.rsplit(':').next().unwrap_or(label).trim()
}

/// Whether (and why) a point of this name is not a marker, by its name alone: the landmark
/// table's model outputs ([`crate::model::landmarks::classify`]), its computed joint-centre
/// roles (HJC, KJC, AJC), and the centre of mass.
pub fn classify_by_name(label: &str) -> Option<NotAMarker> {
    use crate::model::landmarks::{classify, normalise, LabelClass};
    match classify(label) {
        LabelClass::Output => {
            let n = normalise(bare_label(label));
            let axis = n.len() <= 5 && !n.ends_with("angles") && !n.ends_with("moment");
            Some(
                if n.starts_with("centreofmass") || n.starts_with("centerofmass") || n == "com" {
                    NotAMarker::ComputedCentre
                } else if axis {
                    NotAMarker::SegmentAxis
                } else {
                    NotAMarker::ModelOutput
                },
            )
        }
        LabelClass::Landmark { role, .. } if matches!(role.as_str(), "hjc" | "kjc" | "ajc") => {
            Some(NotAMarker::ComputedCentre)
        }
        _ => {
            let n = normalise(bare_label(label));
            (n.starts_with("centreofmass") || n.starts_with("centerofmass"))
                .then_some(NotAMarker::ComputedCentre)
        }
    }
}

/// The labels a C3D file lists as model outputs (`POINT:ANGLES`, …), bare and upper-case; empty
/// for other files or when the file cannot be read.
pub fn c3d_model_outputs(path: Option<&std::path::Path>) -> Vec<String> {
    let Some(path) = path else {
        return Vec::new();
    };
    let is_c3d = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
    if !is_c3d {
        return Vec::new();
    }
    let Ok(bytes) = std::fs::read(path) else {
        return Vec::new();
    };
    let Ok(file) = crate::io::c3d::parse_structure(&bytes) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for name in [
        "ANGLES",
        "FORCES",
        "MOMENTS",
        "POWERS",
        "REACTIONS",
        "SCALARS",
    ] {
        if let Some(p) = file.parameters.get("POINT", name) {
            out.extend(
                p.strings()
                    .iter()
                    .map(|s| bare_label(s).to_ascii_uppercase())
                    .filter(|s| !s.is_empty()),
            );
        }
    }
    out
}

/// The centroid of the markers (not model outputs) present at a frame.
pub fn marker_centroid(
    trial: &Trial,
    not_marker: &[Option<NotAMarker>],
    frame: usize,
) -> Option<DVec3> {
    let (mut sum, mut n) = (DVec3::ZERO, 0);
    for m in 0..trial.markers.count() {
        if not_marker.get(m).copied().flatten().is_some() {
            continue;
        }
        let p = trial.markers.at(frame, m);
        if p.is_finite() {
            sum += p;
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// The trial, when it has ground reactions (its own or its force file's).
pub fn force_source(trial: &Trial) -> Option<&Trial> {
    (!trial.ground_reactions.is_empty()).then_some(trial)
}

/// Contacts on each plate where there is no analysis to decide them: runs where the vertical
/// force is above `threshold_n`, runs less than 50 ms apart joined (a bouncing unload is one
/// lift-off), runs shorter than 50 ms dropped.
pub fn plate_contacts(trial: &Trial, threshold_n: f64) -> Vec<PlateContact> {
    let Some(src) = force_source(trial) else {
        return Vec::new();
    };
    let up = src.vertical_axis.unit();
    let mut out = Vec::new();
    for (series, g) in src.ground_reactions.iter().enumerate() {
        let side = g.side.and_then(foot_of);
        let hold = ((0.05 * g.rate_hz).round() as usize).max(1);
        let mut runs: Vec<(usize, usize)> = Vec::new();
        let mut start = None;
        for i in 0..=g.len() {
            let on = i < g.len() && g.force_n[i].dot(up) > threshold_n;
            match (on, start) {
                (true, None) => start = Some(i),
                (false, Some(a)) => {
                    match runs.last_mut() {
                        Some(last) if a - last.1 < hold => last.1 = i,
                        _ => runs.push((a, i)),
                    }
                    start = None;
                }
                _ => {}
            }
        }
        for (a, b) in runs.into_iter().filter(|(a, b)| b - a >= hold) {
            out.push(PlateContact {
                plate: g.name.clone(),
                series,
                on_s: g.time_s(a),
                off_s: (b < g.len()).then(|| g.time_s(b)),
                side,
                last_s: g.time_s(b - 1),
                auto_side: side,
                choice: None,
            });
        }
    }
    out.sort_by(|a, b| a.on_s.total_cmp(&b.on_s));
    out
}

/// The analysis's plate contacts (see [`crate::dynamics::contacts`]) in the window's form;
/// `series` names the trial's ground-reaction series in order (for the plates' colours).
pub fn from_analysis(
    contacts: &[crate::dynamics::contacts::PlateContact],
    series: &[String],
) -> Vec<PlateContact> {
    let mut out: Vec<PlateContact> = contacts
        .iter()
        .map(|c| PlateContact {
            plate: c.series.clone(),
            series: series.iter().position(|s| *s == c.series).unwrap_or(0),
            on_s: c.start_s,
            off_s: Some(c.end_s),
            side: c.side.and_then(foot_of),
            last_s: c.end_s,
            auto_side: c.auto_side.and_then(foot_of),
            choice: c.choice,
        })
        .collect();
    out.sort_by(|a, b| a.on_s.total_cmp(&b.on_s));
    out
}

impl TrialFacts {
    pub fn of(trial: &Trial, path: Option<&std::path::Path>) -> TrialFacts {
        let listed = c3d_model_outputs(path);
        let not_marker: Vec<Option<NotAMarker>> = trial
            .markers
            .labels
            .iter()
            .map(|l| {
                if listed
                    .iter()
                    .any(|x| *x == bare_label(l).to_ascii_uppercase())
                {
                    Some(NotAMarker::ModelOutput)
                } else {
                    classify_by_name(l)
                }
            })
            .collect();
        // A BVH skeleton's joints are all there is: none is a model output.
        let not_marker = if trial.skeleton.is_some() {
            vec![None; not_marker.len()]
        } else {
            not_marker
        };
        // A marker counts where it holds data somewhere: a label with no sample at all is
        // absent from the trial, not missing at a frame.
        let counted: Vec<bool> = (0..trial.markers.count())
            .map(|m| not_marker[m].is_none() && trial.markers.has_data(m))
            .collect();
        let markers = counted.iter().filter(|c| **c).count();
        let frames = trial.frames();
        let present: Vec<u32> = (0..frames)
            .map(|f| {
                (0..trial.markers.count())
                    .filter(|&m| counted[m] && trial.markers.at(f, m).is_finite())
                    .count() as u32
            })
            .collect();
        let first_full_frame = present
            .iter()
            .position(|&n| n as usize == markers && markers > 0);
        let most = present.iter().copied().max().unwrap_or(0);
        let fullest_frame = (most > 0)
            .then(|| present.iter().position(|&n| n == most))
            .flatten();
        let up = trial.vertical_axis.unit();
        let horizontal = |v: DVec3| v - up * v.dot(up);
        let first = present.iter().position(|&n| n > 0);
        let last = present.iter().rposition(|&n| n > 0);
        let moved = match (first, last) {
            (Some(a), Some(b)) => marker_centroid(trial, &not_marker, a)
                .zip(marker_centroid(trial, &not_marker, b))
                .map(|(p, q)| horizontal(q - p)),
            _ => None,
        };
        let axes = match moved.filter(|d| d.length() > 0.3) {
            Some(d) => {
                let forward = d.normalize();
                WalkAxes {
                    up,
                    forward,
                    right: forward.cross(up),
                    source: "the markers' displacement",
                }
            }
            None => {
                let forward = if up.x.abs() > 0.5 { DVec3::Y } else { DVec3::X };
                WalkAxes {
                    up,
                    forward,
                    right: forward.cross(up),
                    source: if forward == DVec3::X {
                        "lab X"
                    } else {
                        "lab Y"
                    },
                }
            }
        };
        TrialFacts {
            not_marker,
            present,
            markers,
            first_full_frame,
            fullest_frame,
            axes,
            plate_contacts: plate_contacts(trial, crate::events::Thresholds::default().force_n),
            gaps: Vec::new(),
            gap_spans: Vec::new(),
        }
    }

    /// The labels not drawn as markers, with why.
    pub fn hidden(&self, trial: &Trial) -> Vec<(String, NotAMarker)> {
        trial
            .markers
            .labels
            .iter()
            .zip(&self.not_marker)
            .filter_map(|(l, w)| w.map(|w| (l.clone(), w)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Plug-in Gait outputs, segment axes, joint centres and the centre of mass are not
    /// markers; skin markers (also with a subject prefix) are.
    #[test]
    fn model_outputs_are_told_from_markers() {
        for l in [
            "LHipAngles",
            "Subject:RKneeMoment",
            "LAnklePower",
            "RGroundReactionForce",
            "LHJC",
            "RKJC",
            "CentreOfMass",
            "CentreOfMassFloor",
            "PELO",
            "LFEA",
            "RTIP",
            "HEDO",
            "TRXL",
        ] {
            assert!(classify_by_name(l).is_some(), "{l}");
        }
        for l in [
            "LASI",
            "RPSI",
            "LKNE",
            "RANK",
            "LHEE",
            "RTOE",
            "LTHI",
            "RTIB",
            "C7",
            "T10",
            "STRN",
            "CLAV",
            "R.ASIS",
            "L.Heel",
            "LFHD",
            "RBHD",
            "LMT1",
            "RCAL",
            "LLFC",
            "RMMAL",
            "LFIN",
            "Subject:LASI",
            "RTH1",
            "LTB2",
            "LFOA1",
        ] {
            assert_eq!(classify_by_name(l), None, "{l}");
        }
    }

    /// walking2: its joint centres are not markers; all its markers are there from 1.692 s;
    /// the walk goes along +X; its two plates have one contact each.
    #[test]
    fn walking2_facts() {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/walking2.c3d");
        let t = crate::io::open_capture(&p, None, &Default::default()).unwrap();
        let facts = TrialFacts::of(&t, Some(&p));
        let hidden = facts.hidden(&t);
        assert_eq!(hidden.len(), 6, "{hidden:?}");
        assert_eq!(facts.markers, t.markers.count() - 6);
        let first = facts.first_full_frame.unwrap();
        assert!(
            (t.frame_time_s(first) - 1.692).abs() < 0.005,
            "{}",
            t.frame_time_s(first)
        );
        assert_eq!(facts.present[0], 0);
        assert!(facts.axes.forward.x > 0.99, "{:?}", facts.axes);
        assert!(facts.axes.right.y < -0.99);
        assert_eq!(facts.plate_contacts.len(), 2, "{:?}", facts.plate_contacts);
        let c = &facts.plate_contacts[0];
        assert!(
            (c.on_s - 2.25).abs() < 0.02 && (c.off_s.unwrap() - 2.75).abs() < 0.02,
            "{c:?}"
        );
    }

    /// A landmark's runs of missing samples: a short interior gap is filled, the runs at the
    /// trial's ends (as the model's report lists them) stay missing; a landmark with no report
    /// has no run; a marker the report names that the trial lacks is skipped.
    #[test]
    fn gap_runs_follow_the_models_reports() {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/walking2.c3d");
        let mut t = crate::io::open_capture(&p, None, &Default::default()).unwrap();
        let m = t.markers.find("RLFC").unwrap();
        let n = t.frames();
        // Seen at every frame (walking2's markers leave the volume at its ends), then cut.
        for f in 0..n {
            t.markers.set(f, m, glam::DVec3::ONE);
        }
        for f in (0..5).chain(600..610).chain(n - 3..n) {
            t.markers.set(f, m, glam::DVec3::NAN);
        }
        let report = crate::model::pipeline::GapReport {
            label: "RLFC".into(),
            filled_samples: 10,
            missing_at_ends: vec![[0, 4], [n - 3, n - 1]],
            unfilled: Vec::new(),
        };
        let ghost = crate::model::pipeline::GapReport {
            label: "NOSUCH".into(),
            ..report.clone()
        };
        let runs = gap_runs(&t, &[report, ghost]);
        let run = |frames: [usize; 2], filled: bool| GapRun {
            label: "RLFC".into(),
            frames,
            filled,
        };
        assert_eq!(
            runs,
            vec![
                run([0, 4], false),
                run([600, 609], true),
                run([n - 3, n - 1], false)
            ]
        );
    }

    /// Spans of frames alike: two landmarks' overlapping runs make one span, a filled run
    /// inside a missing one does not split it, and a lone filled run is its own span.
    #[test]
    fn gap_spans_merge_the_runs() {
        let run = |label: &str, frames: [usize; 2], filled: bool| GapRun {
            label: label.into(),
            frames,
            filled,
        };
        let runs = [
            run("A", [0, 9], false),
            run("B", [0, 4], false),
            run("C", [3, 5], true),
            run("A", [20, 22], true),
        ];
        let spans = gap_spans(&runs, 30);
        let span = |frames: [usize; 2], filled: bool, labels: &[&str]| GapSpan {
            frames,
            filled,
            labels: labels.iter().map(|l| l.to_string()).collect(),
        };
        assert_eq!(
            spans,
            vec![
                span([0, 9], false, &["A", "B", "C"]),
                span([20, 22], true, &["A"])
            ]
        );
        assert!(gap_spans(&[], 30).is_empty());
    }
}
