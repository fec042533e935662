//! Is the motion physically valid? Checks of the estimated ground reactions and of the motion
//! against physics, the literature and the plates, and the verdict they give (Pronost & Dumont
//! §6.1).
//!
//! Every check carries the value it measured, its bound, the bound's source and the frames it
//! looked at. A check that cannot be computed (no complete stance, a value that is not a number)
//! says "cannot judge" and why; it never passes by default. The verdict is `not valid` when a
//! check fails, `cannot judge` when no check failed but one that the gait needs could not be
//! made, and `valid` otherwise.
//!
//! Which checks: physics for every motion (the ground only pushes; a stance foot stays on the
//! floor and does not slide; a flight, no foot on the ground by any sign, is a free fall); the
//! walking literature for a walk (the paper's double hump, vertical three times fore-aft,
//! braking then propulsion, lateral force small and mostly medial, stance about 60 % of the
//! cycle, vertical peaks and cadence of walking); the running literature for a run (one main
//! vertical peak of 2–3 body weights, stance 25–45 % of the cycle, flight); the plates when
//! there are any (RMS over the frames they measure, the body weight they weigh).

mod id;
mod literature;
mod physics;
mod planted;
mod plates;
mod standing;
pub mod support;

use literature::{running_checks, walking_checks};
use physics::physics_checks;
use planted::{flight_check, foot_contact, mean_rise_m_s, planted_checks};
use plates::plate_checks;

use glam::DVec3;
use serde::Serialize;

use super::contacts::FeetGrf;
use super::gait::{Gait, GaitKind};
use super::{Contacts, Estimate};
use crate::events::Events;
use crate::trial::Side;

pub use id::{CheckId, Family};
pub use literature::{
    fore_aft_ratio, Interval, WalkingBounds, ESTIMATE_TOLERANCE_BW, ESTIMATE_TOLERANCE_RATIO,
    FORE_AFT_TOLERANCE_RATIO,
};
pub use physics::{BONE_JUMP_LEG, FLOOR_DRIFT_LEG, STANCE_RISE_M_S, UNEVEN};
pub use planted::{
    FootContact, FRICTION_MU, JUMP_ACCEL_M_S2, JUMP_M, LIFT_M_S, MIN_SWING_S, PLANT_DETECT_M_S,
    SKATE_M_S,
};
pub use plates::{mass_from_plates, rmse, PlatesMass, Weighing, TOTAL_RMS_BW};

/// A check's outcome.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Pass,
    Fail,
    CannotJudge,
}

/// The verdict on a motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Valid,
    NotValid,
    CannotJudge,
}

impl Verdict {
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Valid => "valid",
            Verdict::NotValid => "not valid",
            Verdict::CannotJudge => "cannot judge",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl PartialEq<&str> for Verdict {
    fn eq(&self, other: &&str) -> bool {
        self.name() == *other
    }
}

/// What a check's failure means for the verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The motion breaks physics or the literature: a failure makes it not valid.
    Decides,
    /// The analysis checks itself against the plates: a failure means it cannot be trusted on
    /// this trial, so the verdict cannot be given.
    Trust,
    /// Reported, never changes the verdict (the estimate is known to err there).
    Informs,
}

/// One check.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// Which check (serialised as its identifier, `vertical_double_hump` …).
    pub id: CheckId,
    pub role: Role,
    /// Whether it reads the estimated ground reactions (so it cannot be trusted when the
    /// estimate disagrees with the plates), or the motion and the plates alone.
    pub on_estimate: bool,
    /// The rule, in words.
    pub name: String,
    pub status: Status,
    /// The measured value that decides (the worst over the stances), when there is one.
    pub value: Option<f64>,
    /// The bound, in words with its unit (`≤ 1.6 BW`).
    pub bound: String,
    /// Where the bound comes from.
    pub source: &'static str,
    /// The frames looked at, `[first, last]` runs, and how many.
    pub frames: Vec<[usize; 2]>,
    pub frame_count: usize,
    /// The runs where it fails.
    pub failing: Vec<[usize; 2]>,
    /// The runs where it passes within a fifth of its bound (the timeline shows them amber).
    pub borderline: Vec<[usize; 2]>,
    pub detail: String,
}

impl Check {
    pub fn passed(&self) -> bool {
        self.status == Status::Pass
    }
    pub fn family(&self) -> Family {
        self.id.family()
    }
}

/// RMS errors of one estimate against the measurement, per foot and component, over the frames
/// the plates measure completely ([`FeetGrf::left_covered`]).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Rmse {
    /// [vertical, fore-aft, lateral], N.
    pub left_n: [f64; 3],
    pub right_n: [f64; 3],
    /// The same in body weights.
    pub left_bw: [f64; 3],
    pub right_bw: [f64; 3],
    /// Over double-support frames only, both feet, N.
    pub double_support_n: [f64; 3],
    /// The frames counted per foot (stance frames measured completely; swing never counts).
    pub left_frames: usize,
    pub right_frames: usize,
    /// The larger of the two.
    pub frames: usize,
}

/// The outcome of the checks.
#[derive(Clone, Debug, Serialize)]
pub struct Validation {
    pub gait: Gait,
    pub rmse: Option<Rmse>,
    pub checks: Vec<Check>,
    pub verdict: Verdict,
    /// One line per failing or undecidable check.
    pub reasons: Vec<String>,
    /// What the verdict rests on when it is not the whole set of checks (a motion that is no
    /// gait the literature knows, uneven ground), one line each.
    pub notes: Vec<String>,
    /// The bounds a walk's literature shapes were judged by (None unless walking): what an
    /// adaptation of this motion is judged by ([`Input::original_walking_bounds`]).
    #[serde(skip)]
    pub walking_bounds: Option<WalkingBounds>,
    /// The plates whose force leads or trails the motion's (`plates_keep_time_with_the_motion`
    /// fails on them), by series name: no reference for the motion's events either.
    pub plates_out_of_step: Vec<String>,
}

/// Everything the checks read.
pub struct Input<'a> {
    /// Each rigid segment's largest frame-to-frame length change (segment, m, frame), before
    /// any low-pass ([`crate::model::pipeline::Model::length_jumps`]).
    pub length_jumps: &'a [(String, f64, usize)],
    pub estimate: &'a Estimate,
    pub events: &'a Events,
    pub contacts: &'a Contacts,
    pub times: &'a [f64],
    pub rate_hz: f64,
    pub up: DVec3,
    pub progression: DVec3,
    pub right: &'a [DVec3],
    pub body_weight_n: f64,
    /// Whole-body force needed by the motion, Σ m (a − g), per frame.
    pub total_force_n: &'a [DVec3],
    /// Its moment about the lab's origin, Σ (c × m (a − g) + dH/dt), per frame.
    pub total_moment_nm: &'a [DVec3],
    /// The whole body's centre of mass, per frame, m.
    pub com_m: &'a [DVec3],
    pub gait: &'a Gait,
    pub measured: Option<&'a FeetGrf>,
    pub rmse: Option<&'a Rmse>,
    /// The mass the plates weigh ([`mass_from_plates`]), kg, and the model's.
    pub plates_mass_kg: Option<f64>,
    pub model_mass_kg: f64,
    /// Each foot's lowest height (the lower of heel and toe), per frame: for the floor checks.
    pub foot_low_m: [&'a [f64]; 2],
    /// Each foot's contact points, [heel, toe] (or the skeleton's foot joints), per frame.
    pub foot_points_m: [[&'a [DVec3]; 2]; 2],
    /// Per frame, the median over the centres before the low-pass of |x(i+1) − 2 x(i) + x(i−1)|, m (NaN where
    /// no marker is tracked over the three frames).
    pub marker_jump_m: &'a [f64],
    /// The frames at which every marker the model reads is tracked (markers missing at the
    /// trial's ends are not; the centres built on them switch to other landmarks there).
    pub observed: std::ops::Range<usize>,
    /// Per frame: inside a gap of a marker the model reads that was too long to fill, or within
    /// [`OBSERVED_MARGIN_S`] of one (the centres built on it switch landmarks there). The laws
    /// of physics are not checked there, and a stance through one is not judged.
    pub in_gap: &'a [bool],
    /// What the body does, when ([`crate::dynamics::bouts`]): the literature's shapes judge only
    /// the stances inside bouts of the trial's gait.
    pub bouts: &'a [crate::dynamics::bouts::Bout],
    /// The motion is a skeleton's (BVH, glTF): its feet are joints, not markers.
    pub skeleton: bool,
    pub floor_m: f64,
    /// A treadmill's belt velocity (zero overground).
    pub belt_m_s: DVec3,
    /// The leg's length (hip to ankle), m: the floor and sliding bounds scale with it.
    pub leg_m: f64,
    /// For a motion adapted from a captured walk: the original's walking bounds (its plates'
    /// widening carried over), so that both meet the same bounds. `None`: this trial's own.
    pub original_walking_bounds: Option<&'a WalkingBounds>,
    /// Which legs the markers observe, [left, right]: a one-sided set observes one
    /// ([`CheckId::needs_both_legs`]: those checks cannot judge it).
    pub legs_observed: [bool; 2],
}

impl Input<'_> {
    /// The frames the checks look at: away from the trial's ends (the low-pass's and the
    /// derivatives' edges), and, for what depends on the feet's state, between the first and
    /// last event of each foot (before and after them the state is inferred, not detected).
    fn span(&self, by_events: bool) -> std::ops::Range<usize> {
        let feet: &[&crate::events::FootEvents] = if by_events {
            &[&self.events.left, &self.events.right]
        } else {
            &[]
        };
        self.span_of(feet)
    }

    /// The frames the laws of physics are checked on: away from the trial's ends and inside the
    /// fully observed frames, [`OBSERVED_MARGIN_S`] away from where a marker appears or
    /// disappears (the low-pass spreads the step of a centre that changes landmarks).
    fn physics_span(&self) -> std::ops::Range<usize> {
        let s = self.span(false);
        let margin = (OBSERVED_MARGIN_S * self.rate_hz).round() as usize;
        let a = if self.observed.start > 0 {
            self.observed.start + margin
        } else {
            0
        };
        let b = if self.observed.end < self.times.len() {
            self.observed.end.saturating_sub(margin)
        } else {
            self.times.len()
        };
        let (a, b) = (s.start.max(a), s.end.min(b));
        a..b.max(a)
    }

    /// The frames away from the trial's ends where each of `feet` has its state detected
    /// (from its first to its last event).
    fn span_of(&self, feet: &[&crate::events::FootEvents]) -> std::ops::Range<usize> {
        let n = self.times.len();
        let trim = (super::TRIM_S * self.rate_hz).round() as usize;
        let (mut a, mut b) = (trim.min(n), n.saturating_sub(trim));
        for f in feet {
            match f.detected_frames(self.times) {
                Some(r) => {
                    a = a.max(r.start);
                    b = b.min(r.end);
                }
                None => b = a,
            }
        }
        a..b.max(a)
    }
}

/// How far inside the fully observed frames the laws of physics are checked, s.
pub const OBSERVED_MARGIN_S: f64 = 0.1;

/// One complete stance of one foot: frames `[a, b)`, and the next heel strike's time.
#[derive(Clone)]
struct StanceSpan {
    side: Side,
    a: usize,
    b: usize,
    hs_s: f64,
    to_s: f64,
    next_hs_s: Option<f64>,
}

fn stances(inp: &Input) -> Vec<StanceSpan> {
    let frame = |t: f64| inp.times.partition_point(|&x| x < t);
    let mut out = Vec::new();
    for side in [Side::Left, Side::Right] {
        let f = inp.events.foot(side);
        for &hs in &f.heel_strike {
            let Some(&to) = f.toe_off.iter().find(|&&t| t > hs) else {
                continue;
            };
            let (a, b) = (frame(hs), frame(to).min(inp.times.len()));
            let inside = inp.physics_span();
            if b <= a + 4 || a < inside.start || b > inside.end {
                continue;
            }
            if inp.in_gap.get(a..b).is_some_and(|g| g.iter().any(|&x| x)) {
                continue;
            }
            out.push(StanceSpan {
                side,
                a,
                b,
                hs_s: hs,
                to_s: to,
                next_hs_s: f.heel_strike.iter().copied().find(|&t| t > hs + 0.2),
            });
        }
    }
    out
}

/// A check being built: the worst value over the items it looks at.
struct Builder {
    check: Check,
    worst: Option<f64>,
    higher_is_worse: bool,
    /// A bound on both sides: the worst item is the one farthest outside it (or nearest its
    /// edge), whichever side that is.
    interval: Option<(f64, f64)>,
    /// Items described in the detail, and those left out (an hour has thousands of stances).
    shown: usize,
    more: usize,
}

/// The most items one check's detail describes; the rest are counted.
const DETAIL_ITEMS: usize = 5;

impl Builder {
    fn new(
        id: CheckId,
        name: &str,
        bound: &str,
        source: &'static str,
        higher_is_worse: bool,
    ) -> Builder {
        Builder {
            check: Check {
                id,
                role: Role::Decides,
                on_estimate: id.on_estimate(),
                name: name.to_string(),
                status: Status::Pass,
                value: None,
                bound: bound.to_string(),
                source,
                frames: Vec::new(),
                frame_count: 0,
                failing: Vec::new(),
                borderline: Vec::new(),
                detail: String::new(),
            },
            worst: None,
            higher_is_worse,
            interval: None,
            shown: 0,
            more: 0,
        }
    }
    fn describe(&mut self, what: impl FnOnce() -> String) {
        if self.shown < DETAIL_ITEMS {
            self.check.detail += &format!("{}; ", what());
            self.shown += 1;
        } else {
            self.more += 1;
        }
    }
    /// One item looked at: its frames, its value and whether it is within the bound.
    fn item(&mut self, frames: [usize; 2], value: f64, ok: bool, what: impl FnOnce() -> String) {
        self.check.frames.push(frames);
        self.check.frame_count += frames[1] + 1 - frames[0].min(frames[1] + 1);
        if !value.is_finite() {
            self.describe(|| format!("frames {}–{}: no value", frames[0], frames[1]));
            return;
        }
        let worse = match self.worst {
            None => true,
            Some(w) => self.badness(value) > self.badness(w),
        };
        if worse {
            self.worst = Some(value);
        }
        if !ok {
            self.check.failing.push(frames);
            self.describe(what);
        }
    }
    /// How bad a value is, for the worst item: its distance beyond the nearer edge of an
    /// interval bound (negative inside), else the value itself (or its negative).
    fn badness(&self, value: f64) -> f64 {
        match self.interval {
            Some((lo, hi)) => (lo - value).max(value - hi),
            None if self.higher_is_worse => value,
            None => -value,
        }
    }
    /// The bound is an interval, `lo..=hi` (an infinite end leaves one side).
    fn within(mut self, lo: f64, hi: f64) -> Builder {
        self.interval = Some((lo, hi));
        self
    }
    /// [`Builder::item`] for a check whose bound is its interval ([`Builder::within`]): the
    /// item is within the bound when its value is inside it.
    fn item_within(&mut self, frames: [usize; 2], value: f64, what: impl FnOnce() -> String) {
        let ok = self
            .interval
            .is_some_and(|(lo, hi)| (lo..=hi).contains(&value));
        self.item(frames, value, ok, what);
    }
    /// Narrows the failing run the last [`Builder::item`] added to the frames where the value
    /// is out of bounds (a planted run whose one window glides, a trial whose one frame jumps).
    fn narrow_failing(&mut self, runs: Vec<[usize; 2]>) {
        if runs.is_empty() {
            return;
        }
        self.check.failing.pop();
        self.check.failing.extend(runs);
    }
    /// Frames of the last item near the bound but within it (the timeline's amber).
    fn borderline(&mut self, frames: [usize; 2]) {
        self.check.borderline.push(frames);
    }
    fn role(mut self, role: Role) -> Builder {
        self.check.role = role;
        self
    }
    fn done(mut self, none_why: &str) -> Check {
        self.check.value = self.worst;
        self.check.status = if !self.check.failing.is_empty() {
            Status::Fail
        } else if self.worst.is_none() {
            Status::CannotJudge
        } else {
            Status::Pass
        };
        if self.check.status == Status::CannotJudge && self.check.detail.is_empty() {
            self.check.detail = none_why.to_string();
        }
        if self.check.status == Status::Pass {
            self.check.detail = format!("{} item(s) checked", self.check.frames.len());
        }
        self.check.detail = self.check.detail.trim_end_matches("; ").to_string();
        if self.more > 0 && self.check.status != Status::Pass {
            self.check.detail += &format!("; and {} more", self.more);
        }
        self.check
    }
}

fn max(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(f64::NAN, |a, b| if a.is_nan() || b > a { b } else { a })
}
fn min(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(f64::NAN, |a, b| if a.is_nan() || b < a { b } else { a })
}

/// All the checks for the gait, and the verdict.
/// The stances the literature's shapes judge, and the others: those shapes are of a straight,
/// steady gait, so its stances in standing, turning or unobserved bouts (or in bouts of another
/// gait) are not judged by them.
fn stances_in_gait(inp: &Input) -> (Vec<StanceSpan>, Vec<StanceSpan>) {
    let bout_kind = match inp.gait.kind {
        GaitKind::Running => crate::dynamics::bouts::BoutKind::Running,
        _ => crate::dynamics::bouts::BoutKind::Walking,
    };
    let in_gait = |s: &StanceSpan| {
        inp.bouts.is_empty()
            || inp
                .bouts
                .iter()
                .filter(|b| b.frames[0] < s.b && b.frames[1] >= s.a)
                .all(|b| b.kind == bout_kind)
    };
    stances(inp).into_iter().partition(|s| in_gait(s))
}

/// The stances the literature's shapes judge, and those they leave: a stance that holds a swing
/// of its foot is two stances the detectors merged, so its shapes are not asked of it, nor of
/// the other foot's stances over it (the estimate shares the body's force between the feet the
/// events put down).
fn unmerged(
    inp: &Input,
    feet: &[FootContact; 2],
    st: Vec<StanceSpan>,
) -> (Vec<StanceSpan>, Vec<StanceSpan>) {
    let merged_at: Vec<[usize; 2]> = st
        .iter()
        .filter(|s| planted::swing_inside(inp, foot_of(feet, s), s.a, s.b).is_some())
        .map(|s| [s.a, s.b])
        .collect();
    st.into_iter()
        .partition(|s| !merged_at.iter().any(|m| m[0] < s.b && s.a < m[1]))
}

fn foot_of<'a>(feet: &'a [FootContact; 2], s: &StanceSpan) -> &'a FootContact {
    &feet[usize::from(s.side == Side::Right)]
}

/// What [`unmerged`] left out, said.
fn merged_note(inp: &Input, feet: &[FootContact; 2], merged: &[StanceSpan]) -> String {
    let holding = merged
        .iter()
        .find_map(|s| Some((s, planted::swing_inside(inp, foot_of(feet, s), s.a, s.b)?)));
    let first = holding
        .map(|(s, w)| {
            format!(
                "; the first, the {:?} stance at frame {}, swings at frames {}–{}",
                s.side, s.a, w[0], w[1]
            )
        })
        .unwrap_or_default();
    format!(
        "{} stance(s) by the events hold a swing of their foot, or overlap one that does (up and moving for {:.2} s or more: a toe off and a heel strike the detectors missed{first}): the literature's shapes of one stance are not asked of them",
        merged.len(),
        planted::MIN_SWING_S,
    )
}

/// On a skeleton the checks whose bounds were measured on lab markers report, not judge.
fn on_a_skeleton(checks: &mut [Check], needed: &mut Vec<CheckId>, notes: &mut Vec<String>) {
    // The planted feet's bounds were measured on markers of lab captures; a skeleton's foot
    // joints (an ankle, a toe tip, a heel placed below the ankle) glide on real clips by
    // more (CMU and 100STYLE: up to 0.4 m/s): reported, not judged, until bounds are
    // measured on skeletons.
    // The same for the stance foot's height above the floor: a skeleton's lowest foot joint
    // is not its sole (CMU walks: 37–98 mm at mid-stance over one floor level).
    let on_markers = |id: CheckId| {
        matches!(
            id,
            CheckId::StanceFootStill
                | CheckId::PlantedFootLevel
                | CheckId::StanceFootOnFloor
                | CheckId::StandingFootStill
        )
    };
    for c in checks.iter_mut().filter(|c| on_markers(c.id)) {
        c.role = Role::Informs;
    }
    needed.retain(|&id| !on_markers(id));
    notes.push(
        "a skeleton's feet are joints, not markers: the planted feet's glide, the stance foot's height and the standing foot's glide are reported, not judged (their bounds are measured on lab markers)".to_string(),
    );
}

/// A one-sided set (one leg not observed): the checks that need both legs cannot judge; the
/// whole-body estimate they read misses a leg.
fn one_sided(checks: &mut [Check], legs_observed: [bool; 2], notes: &mut Vec<String>) {
    let unobserved = if legs_observed[0] { "right" } else { "left" };
    let why = format!(
        "a one-sided set: the {unobserved} leg is not observed, and this check needs both legs (the whole-body estimate, both feet)"
    );
    for c in checks.iter_mut().filter(|c| c.id.needs_both_legs()) {
        c.status = Status::CannotJudge;
        c.value = None;
        c.failing.clear();
        c.borderline.clear();
        c.frames.clear();
        c.frame_count = 0;
        c.detail = why.clone();
    }
    notes.push(format!(
        "a one-sided set (the {unobserved} leg is not observed): the observed leg's kinematics, its bones and its planted foot are judged; the whole-body estimate and every check that needs both legs cannot be"
    ));
}

/// The verdict from the checks' statuses and roles, and its reasons.
fn decide(checks: &[Check], needed: &[CheckId]) -> (Verdict, Vec<String>) {
    let failing = |role: Role| -> Vec<String> {
        checks
            .iter()
            .filter(|c| c.status == Status::Fail && c.role == role)
            .map(|c| format!("{}: {}", c.name, c.detail))
            .collect()
    };
    let distrust = failing(Role::Trust);
    // When the analysis disagrees with the plates, what it says from its estimate is void: only
    // the motion's and the plates' own failures still decide.
    let mut reasons: Vec<String> = checks
        .iter()
        .filter(|c| {
            c.status == Status::Fail
                && c.role == Role::Decides
                && (distrust.is_empty() || !c.on_estimate)
        })
        .map(|c| format!("{}: {}", c.name, c.detail))
        .collect();
    let verdict = if !reasons.is_empty() {
        Verdict::NotValid
    } else if !distrust.is_empty() {
        reasons = distrust
            .into_iter()
            .map(|r| format!("the analysis disagrees with the plates, so it cannot be trusted on this trial: {r}"))
            .collect();
        Verdict::CannotJudge
    } else {
        let missing: Vec<String> = checks
            .iter()
            .filter(|c| {
                c.status == Status::CannotJudge && c.role != Role::Informs && needed.contains(&c.id)
            })
            .map(|c| format!("{}: {}", c.name, c.detail))
            .collect();
        if missing.is_empty() {
            Verdict::Valid
        } else {
            reasons.extend(missing);
            Verdict::CannotJudge
        }
    };
    (verdict, reasons)
}

pub fn validate(inp: &Input) -> Validation {
    let (st, off_bouts) = stances_in_gait(inp);
    let feet = [foot_contact(inp, 0), foot_contact(inp, 1)];
    // The cadence counts every heel strike the events give.
    let all = st.clone();
    let (st, merged) = unmerged(inp, &feet, st);
    let physics = physics_checks(inp, &feet, mean_rise_m_s(inp, &feet));
    let mut checks = physics.checks;
    let gait = inp.gait.kind;
    let a_gait = matches!(gait, GaitKind::Walking | GaitKind::Running);
    if !a_gait {
        // The events come from gait detectors: for what is not a gait, the feet's state they
        // give is not known, so only the checks that need no events are made.
        checks.retain(|c| c.id.any_gait());
    }
    checks.extend(planted_checks(inp, &feet));
    // Every motion, whatever its gait, is judged by the laws of physics.
    let mut needed: Vec<CheckId> = vec![
        CheckId::GroundOnlyPushes,
        CheckId::StanceFootStill,
        CheckId::PlantedFootLevel,
    ];
    let mut walking_bounds = None;
    match gait {
        GaitKind::Walking => {
            let (walk, bounds) = walking_checks(inp, &st, &all);
            checks.extend(walk);
            walking_bounds = Some(bounds);
            needed.extend([CheckId::VerticalDoubleHump, CheckId::StanceShareWalking]);
        }
        GaitKind::Running => {
            checks.extend(running_checks(inp, &st, &all));
            needed.extend([CheckId::VerticalPeakRunning, CheckId::FlightIsFreeFall]);
        }
        GaitKind::Standing | GaitKind::Other => {}
    }
    // One list of flights for both flight checks.
    let flights = planted::judged_flights(inp, &feet);
    let running = gait == GaitKind::Running;
    checks.push(flight_check(inp, &flights, running));
    checks.push(planted::flight_spin_check(inp, &flights, running));
    checks.push(support::support_check(inp, &feet));
    // A standing stretch is judged by what a standing body obeys.
    checks.push(standing::standing_check(inp));
    let mut notes = Vec::new();
    if a_gait && !off_bouts.is_empty() {
        notes.push(format!(
            "{} stance(s) in bouts of standing, turning or another gait ({}) are not judged by the literature's shapes of straight, steady {}",
            off_bouts.len(),
            crate::dynamics::bouts::describe(inp.bouts),
            gait.name()
        ));
    }
    if a_gait && !merged.is_empty() {
        notes.push(merged_note(inp, &feet, &merged));
    }
    if inp.skeleton {
        on_a_skeleton(&mut checks, &mut needed, &mut notes);
    }
    if physics.uneven_ground {
        // The literature's shapes are for level ground: on a step or a slope they inform.
        for c in checks
            .iter_mut()
            .filter(|c| c.family() == Family::Literature)
        {
            c.role = Role::Informs;
        }
        notes.push(format!(
            "{UNEVEN}; the literature's shapes are reported, the laws of physics judge"
        ));
    }
    match gait {
        GaitKind::Standing => notes.push(format!(
            "a standing trial ({}): judged by the laws of physics; the literature's gait checks are for walking and running",
            inp.gait.why
        )),
        GaitKind::Other => notes.push(format!(
            "not a gait the literature's checks know ({}): judged by the laws of physics alone",
            inp.gait.why
        )),
        _ => {}
    }
    let (plates, mut plates_out_of_step) = plate_checks(inp);
    checks.extend(plates);
    if inp.legs_observed != [true, true] {
        one_sided(&mut checks, inp.legs_observed, &mut notes);
    }
    if !checks
        .iter()
        .any(|c| c.id == CheckId::PlatesKeepTimeWithTheMotion && c.status == Status::Fail)
    {
        plates_out_of_step.clear();
    }
    let (verdict, reasons) = decide(&checks, &needed);
    Validation {
        gait: inp.gait.clone(),
        rmse: inp.rmse.cloned(),
        checks,
        verdict,
        reasons,
        notes,
        walking_bounds,
        plates_out_of_step,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A check that fails on thousands of stances (an hour of capture) describes the first few
    /// and counts the rest, so that its reason stays one readable line.
    #[test]
    fn a_long_list_of_failures_is_cut_and_counted() {
        let mut b = Builder::new(CheckId::Cadence, "cadence", "≤ 1", "test", true);
        for k in 0..2_400 {
            b.item([k * 10, k * 10 + 5], 2.0, false, || format!("stance {k}"));
        }
        let c = b.done("none");
        assert_eq!(c.status, Status::Fail);
        assert_eq!(c.failing.len(), 2_400);
        assert_eq!(
            c.detail,
            "stance 0; stance 1; stance 2; stance 3; stance 4; and 2395 more"
        );
    }

    /// A check bounded on both sides reports the item farthest outside (or nearest the edge of)
    /// its interval, low or high; before, it reported the highest even where a low one failed.
    #[test]
    fn an_interval_check_reports_the_item_farthest_outside() {
        let share = |values: &[f64]| {
            let mut b = Builder::new(
                CheckId::StanceShareWalking,
                "stance",
                "45–75 %",
                "test",
                true,
            )
            .within(45.0, 75.0);
            for (k, &v) in values.iter().enumerate() {
                b.item([k * 10, k * 10 + 5], v, (45.0..=75.0).contains(&v), || {
                    format!("{v} %")
                });
            }
            b.done("none")
        };
        // Low fails, high within: the low one.
        let c = share(&[70.0, 40.0, 74.0]);
        assert_eq!((c.status, c.value), (Status::Fail, Some(40.0)));
        // Both fail: the farther out (5 below against 3 above).
        assert_eq!(share(&[78.0, 40.0, 60.0]).value, Some(40.0));
        assert_eq!(share(&[82.0, 40.0, 60.0]).value, Some(82.0));
        // All within: the nearest an edge (47 is 2 from 45; 72 is 3 from 75).
        let c = share(&[60.0, 47.0, 72.0]);
        assert_eq!((c.status, c.value), (Status::Pass, Some(47.0)));
        // One-sided builders are unchanged: the highest, or the lowest.
        let mut hi = Builder::new(CheckId::Cadence, "c", "≤ 1", "test", true);
        let mut lo = Builder::new(CheckId::Cadence, "c", "≥ 1", "test", false);
        for v in [2.0, 0.5, 1.5] {
            hi.item([0, 1], v, true, String::new);
            lo.item([0, 1], v, true, String::new);
        }
        assert_eq!(
            (hi.done("").value, lo.done("").value),
            (Some(2.0), Some(0.5))
        );
    }
}
