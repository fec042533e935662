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
//! Which checks: physics for every motion (the ground only pushes; no support without a foot
//! down; a stance foot stays on the floor and does not slide; a flight is a free fall); the
//! walking literature for a walk (the paper's double hump, vertical three times fore-aft,
//! braking then propulsion, lateral force small and mostly medial, stance about 60 % of the
//! cycle, vertical peaks and cadence of walking); the running literature for a run (one main
//! vertical peak of 2–3 body weights, stance 25–45 % of the cycle, flight); the plates when
//! there are any (RMS over the frames they measure, the body weight they weigh).

use glam::DVec3;
use serde::Serialize;

use super::contacts::FeetGrf;
use super::gait::{Gait, GaitKind};
use super::{Contacts, Estimate, GRAVITY_M_S2};
use crate::events::Events;
use crate::trial::Side;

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
    /// Short identifier (`vertical_double_hump` …).
    pub id: &'static str,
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
    pub detail: String,
}

impl Check {
    pub fn passed(&self) -> bool {
        self.status == Status::Pass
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
    pub gait: &'a Gait,
    pub measured: Option<&'a FeetGrf>,
    pub rmse: Option<&'a Rmse>,
    /// The mass the plates weigh ([`mass_from_plates`]), kg, and the model's.
    pub plates_mass_kg: Option<f64>,
    pub model_mass_kg: f64,
    /// Each foot's lowest height (heel or toe), and the point that bears (the lower of heel and
    /// toe), per frame: for floor and sliding.
    pub foot_low_m: [&'a [f64]; 2],
    pub foot_centre_m: [&'a [DVec3]; 2],
    pub floor_m: f64,
    /// A treadmill's belt velocity (zero overground).
    pub belt_m_s: DVec3,
    /// The leg's length (hip to ankle), m: the floor and sliding bounds scale with it.
    pub leg_m: f64,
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

    /// The frames away from the trial's ends where each of `feet` has its state detected
    /// (from its first to its last event).
    fn span_of(&self, feet: &[&crate::events::FootEvents]) -> std::ops::Range<usize> {
        let n = self.times.len();
        let trim = (super::analysis::TRIM_S * self.rate_hz).round() as usize;
        let (mut a, mut b) = (trim.min(n), n.saturating_sub(trim));
        let frame = |t: f64| self.times.partition_point(|&x| x < t);
        for f in feet {
            let all = || f.heel_strike.iter().chain(&f.toe_off).copied();
            match (min(all()), max(all())) {
                (lo, hi) if lo.is_finite() && hi.is_finite() => {
                    a = a.max(frame(lo));
                    b = b.min(frame(hi) + 1);
                }
                _ => b = a,
            }
        }
        a..b.max(a)
    }
}

/// One complete stance of one foot: frames `[a, b)`, and the next heel strike's time.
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
            let inside = inp.span(false);
            if b <= a + 4 || a < inside.start || b > inside.end {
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
    /// Items described in the detail, and those left out (an hour has thousands of stances).
    shown: usize,
    more: usize,
}

/// The most items one check's detail describes; the rest are counted.
const DETAIL_ITEMS: usize = 5;

impl Builder {
    fn new(
        id: &'static str,
        name: &str,
        bound: &str,
        source: &'static str,
        higher_is_worse: bool,
    ) -> Builder {
        Builder {
            check: Check {
                id,
                role: Role::Decides,
                on_estimate: !matches!(
                    id,
                    "stance_foot_on_floor"
                        | "stance_foot_still"
                        | "bones_keep_their_length"
                        | "floor_is_level"
                        | "stance_share_walking"
                        | "stance_share_running"
                        | "cadence"
                        | "plates_under_their_foot"
                        | "plates_match_the_events"
                        | "body_weight_vs_plates"
                ),
                name: name.to_string(),
                status: Status::Pass,
                value: None,
                bound: bound.to_string(),
                source,
                frames: Vec::new(),
                frame_count: 0,
                failing: Vec::new(),
                detail: String::new(),
            },
            worst: None,
            higher_is_worse,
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
            Some(w) => (value > w) == self.higher_is_worse,
        };
        if worse {
            self.worst = Some(value);
        }
        if !ok {
            self.check.failing.push(frames);
            self.describe(what);
        }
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

const PAPER: &str = "Pronost & Dumont §6.1 (after Vaughan et al. 1999, Dynamics of Human Gait)";
const NILSSON: &str =
    "Nilsson & Thorstensson 1989, Acta Physiol Scand 136:217–227 (walking 1.0–1.5 BW, running 2.0–2.9 BW)";
const PERRY: &str = "Perry & Burnfield 2010, Gait Analysis (stance 60–62 % of the cycle)";
const NOVACHECK: &str = "Novacheck 1998, Gait & Posture 7:77–95 (running stance about 40 % of the cycle, less with speed)";
const PHYSICS: &str = "physics: the ground only pushes, and a body in flight falls freely";

/// What the walking checks measure on one stance of one ground-reaction series.
#[derive(Clone, Copy, Debug)]
struct StanceShape {
    /// The two halves' vertical peaks and the middle half's valley, BW.
    peaks_bw: [f64; 2],
    valley_bw: f64,
    /// Fore-aft range over vertical range.
    fore_ratio: f64,
    /// Mean fore-aft force of the first and second halves, BW.
    fore_means_bw: [f64; 2],
    /// Lateral range over vertical range, and the share of stance pushing medially.
    lateral_ratio: f64,
    medial_share: f64,
}

fn stance_shape(inp: &Input, g: &[DVec3], s: &StanceSpan) -> StanceShape {
    let bw = inp.body_weight_n;
    let v: Vec<f64> = (s.a..s.b).map(|i| g[i].dot(inp.up)).collect();
    let half = v.len() / 2;
    let ap: Vec<f64> = (s.a..s.b).map(|i| g[i].dot(inp.progression)).collect();
    let vr = max(v.iter().copied()) - min(v.iter().copied());
    let sign = if s.side == Side::Left { 1.0 } else { -1.0 };
    let ml: Vec<f64> = (s.a..s.b).map(|i| g[i].dot(inp.right[i]) * sign).collect();
    StanceShape {
        peaks_bw: [
            max(v[..half].iter().copied()) / bw,
            max(v[half..].iter().copied()) / bw,
        ],
        valley_bw: min(v[v.len() / 4..3 * v.len() / 4].iter().copied()) / bw,
        fore_ratio: (max(ap.iter().copied()) - min(ap.iter().copied())) / vr,
        fore_means_bw: [
            ap[..half].iter().sum::<f64>() / half.max(1) as f64 / bw,
            ap[half..].iter().sum::<f64>() / (ap.len() - half).max(1) as f64 / bw,
        ],
        lateral_ratio: (max(ml.iter().copied()) - min(ml.iter().copied())) / vr,
        medial_share: ml.iter().filter(|&&x| x > 0.0).count() as f64 / ml.len().max(1) as f64,
    }
}

/// How far the estimate may stray from a bound before a literature check fails: the estimate's
/// own error against the plates (vertical, in BW; ratios, absolute). Read off the corpus trials
/// of other labs (see `locoproof survey` and the README): out of sample for subject01, walking2
/// and Hamner's run.
pub const ESTIMATE_TOLERANCE_BW: f64 = 0.1;
pub const ESTIMATE_TOLERANCE_RATIO: f64 = 0.1;
/// The bound on the whole-body ground reaction's RMS error against the plates, BW.
pub const TOTAL_RMS_BW: f64 = 0.10;
/// The largest change of a segment's length from one frame to the next, as a share of the leg.
pub const BONE_JUMP_LEG: f64 = 0.02;
/// How far the feet's lowest point may move over the trial, as a share of the leg.
pub const FLOOR_DRIFT_LEG: f64 = 0.04;

/// A literature bound widened by the estimate's tolerance and, when the plates measure stances
/// of this trial, by what they show (the captured motion is the reference: a subject whose own
/// plates fall outside a norm is not faulted for it).
#[derive(Clone, Copy, Debug)]
struct Range {
    lo: f64,
    hi: f64,
}

impl Range {
    fn widened(mut self, tol: f64, measured: impl Iterator<Item = f64>) -> Range {
        self.lo -= tol;
        self.hi += tol;
        for m in measured.filter(|m| m.is_finite()) {
            self.lo = self.lo.min(m - tol);
            self.hi = self.hi.max(m + tol);
        }
        self
    }
    fn holds(&self, v: f64) -> bool {
        (self.lo..=self.hi).contains(&v)
    }
    fn text(&self, unit: &str) -> String {
        let f = |x: f64| {
            if x.is_infinite() {
                if x > 0.0 {
                    "∞".to_string()
                } else {
                    "−∞".to_string()
                }
            } else {
                format!("{x:.2}")
            }
        };
        format!("{}–{}{unit}", f(self.lo), f(self.hi))
    }
}

/// The checks of a walk's estimated ground reactions, per complete stance.
fn walking_checks(inp: &Input, st: &[StanceSpan]) -> Vec<Check> {
    let grf = |s: Side| {
        if s == Side::Left {
            &inp.estimate.left_n
        } else {
            &inp.estimate.right_n
        }
    };
    let est: Vec<StanceShape> = st
        .iter()
        .map(|s| stance_shape(inp, grf(s.side), s))
        .collect();
    // The same shapes on the plates, for the stances they measure completely.
    let measured: Vec<StanceShape> = match inp.measured {
        Some(m) => st
            .iter()
            .filter(|s| (s.a..s.b).all(|i| m.covered(s.side)[i]))
            .map(|s| {
                let g = if s.side == Side::Left {
                    &m.left
                } else {
                    &m.right
                };
                stance_shape(inp, g, s)
            })
            .collect(),
        None => Vec::new(),
    };
    let (tb, tr) = (ESTIMATE_TOLERANCE_BW, ESTIMATE_TOLERANCE_RATIO);
    let plates = if measured.is_empty() {
        String::new()
    } else {
        format!(
            " (widened to what the plates show on {} measured stance(s))",
            measured.len()
        )
    };
    let lower = Range {
        lo: 1.0,
        hi: f64::INFINITY,
    }
    .widened(
        tb,
        measured.iter().map(|m| m.peaks_bw[0].min(m.peaks_bw[1])),
    );
    let top = Range {
        lo: f64::NEG_INFINITY,
        hi: 1.6,
    }
    .widened(
        tb,
        measured.iter().map(|m| m.peaks_bw[0].max(m.peaks_bw[1])),
    );
    let fore = Range { lo: 0.15, hi: 0.5 }.widened(tr, measured.iter().map(|m| m.fore_ratio));
    let lat = Range {
        lo: f64::NEG_INFINITY,
        hi: 0.1,
    }
    .widened(tr, measured.iter().map(|m| m.lateral_ratio));
    // Braking then propulsion, unless the plates show otherwise for this subject.
    let plates_brake = measured
        .iter()
        .all(|m| m.fore_means_bw[0] < 0.0 && m.fore_means_bw[1] > 0.0);
    let mut hump = Builder::new(
        "vertical_double_hump",
        "vertical force: two peaks above body weight with a valley between",
        &format!(
            "lower peak {} (1.0 BW less the estimate's tolerance{plates})",
            lower.text(" BW")
        ),
        PAPER,
        false,
    );
    let mut peak = Builder::new(
        "vertical_peak_walking",
        "vertical force within walking's range",
        &format!(
            "peak {} (1.6 BW plus the estimate's tolerance{plates})",
            top.text(" BW")
        ),
        NILSSON,
        true,
    );
    let mut fore_c = Builder::new(
        "fore_aft_range",
        "fore-aft range about a third of the vertical range",
        &format!(
            "{} of the vertical range (0.15–0.5 widened by {tr}{plates})",
            fore.text("")
        ),
        PAPER,
        true,
    );
    let mut brake = Builder::new(
        "braking_then_propulsion",
        "braking in the first half of stance, propulsion in the second",
        if plates_brake {
            "the mean fore-aft force rises from the first half of stance to the second"
        } else {
            "not required: the plates show another pattern for this subject"
        },
        PAPER,
        true,
    );
    // Reported only: on real captures of other labs the estimate's lateral range reaches 0.3 of
    // the vertical where their plates show less (the corpus; see the README).
    let mut lat_c = Builder::new(
        "lateral_small",
        "lateral force less than a tenth of the vertical, as the paper says (reported, not judged: the estimate's lateral force errs)",
        &format!("lateral range {} of the vertical range (0.1 widened by {tr}{plates})", lat.text("")),
        PAPER,
        true,
    )
    .role(Role::Informs);
    let mut stance = Builder::new(
        "stance_share_walking",
        "stance about 60 % of the gait cycle",
        "45–75 % (Perry's 60 % with the events' timing error)",
        PERRY,
        true,
    );
    for (s, e) in st.iter().zip(&est) {
        let fr = [s.a, s.b - 1];
        let lo = e.peaks_bw[0].min(e.peaks_bw[1]);
        let dip = e.valley_bw < lo;
        hump.item(fr, lo, lower.holds(lo) && dip, || {
            format!(
                "{:?} stance at frame {}: peaks {:.2} and {:.2} BW, valley {:.2} BW",
                s.side, s.a, e.peaks_bw[0], e.peaks_bw[1], e.valley_bw
            )
        });
        let hi = e.peaks_bw[0].max(e.peaks_bw[1]);
        peak.item(fr, hi, top.holds(hi), || {
            format!("{:?} stance at frame {}: peak {hi:.2} BW", s.side, s.a)
        });
        fore_c.item(fr, e.fore_ratio, fore.holds(e.fore_ratio), || {
            format!(
                "{:?} stance at frame {}: ratio {:.2}",
                s.side, s.a, e.fore_ratio
            )
        });
        let [m1, m2] = e.fore_means_bw;
        brake.item(fr, m2 - m1, !plates_brake || m2 > m1, || {
            format!(
                "{:?} stance at frame {}: mean fore-aft {m1:.2} BW then {m2:.2} BW",
                s.side, s.a
            )
        });
        lat_c.item(fr, e.lateral_ratio, lat.holds(e.lateral_ratio), || {
            format!(
                "{:?} stance at frame {}: lateral range {:.2} of the vertical ({:.0} % medial)",
                s.side,
                s.a,
                e.lateral_ratio,
                e.medial_share * 100.0
            )
        });
        if let Some(next) = s.next_hs_s {
            let share = (s.to_s - s.hs_s) / (next - s.hs_s);
            stance.item(fr, share * 100.0, (0.45..=0.75).contains(&share), || {
                format!(
                    "{:?} stance at frame {}: {:.0} % of the cycle",
                    s.side,
                    s.a,
                    share * 100.0
                )
            });
        }
    }
    let none = "no complete stance (heel strike then toe off) inside the trial's trimmed ends";
    vec![
        hump.done(none),
        peak.done(none),
        fore_c.done(none),
        brake.done(none),
        lat_c.done(none),
        stance.done("no complete gait cycle"),
        cadence_check(st, 60.0, 140.0, "walking", inp.leg_m),
    ]
}

/// Steps per minute from the heel strikes of both feet.
fn cadence_check(st: &[StanceSpan], lo: f64, hi: f64, gait: &str, leg_m: f64) -> Check {
    // Dynamically similar gaits (Froude, Alexander 1984): cadence ∝ √(g / leg); the bounds are
    // for a 0.9 m leg (a child's are higher).
    let k = (0.9 / leg_m).sqrt();
    let (lo, hi) = (lo * k, hi * k);
    let mut b = Builder::new(
        "cadence",
        &format!("cadence of {gait}"),
        &format!("{lo:.0}–{hi:.0} steps/min (scaled to the leg's length by √(0.9 m / leg))"),
        "Perry & Burnfield 2010 (adult free walking about 110 steps/min; the walk–run transition near 140)",
        true,
    );
    let mut hs: Vec<f64> = st.iter().map(|s| s.hs_s).collect();
    hs.sort_by(f64::total_cmp);
    if hs.len() >= 2 && hs[hs.len() - 1] > hs[0] {
        let span = hs[hs.len() - 1] - hs[0];
        let cadence = 60.0 * (hs.len() - 1) as f64 / span;
        let fr = [
            st.iter().map(|s| s.a).min().unwrap_or(0),
            st.iter().map(|s| s.b).max().unwrap_or(1) - 1,
        ];
        b.item(fr, cadence, (lo..=hi).contains(&cadence), || {
            format!("{cadence:.0} steps/min")
        });
    }
    if gait == "running" {
        b.check.source =
            "Cavanagh & Kram 1989, Med Sci Sports Exerc 21:467 (running about 150–200 steps/min)";
    }
    b.done("fewer than two heel strikes")
}

/// The checks of a run's estimated ground reactions.
fn running_checks(inp: &Input, st: &[StanceSpan]) -> Vec<Check> {
    let bw = inp.body_weight_n;
    let mut peak = Builder::new(
        "vertical_peak_running",
        "one main vertical peak of running",
        "1.8–3.2 BW",
        NILSSON,
        true,
    );
    let mut stance = Builder::new(
        "stance_share_running",
        "stance share of the running cycle",
        "25–45 %",
        NOVACHECK,
        true,
    );
    for s in st {
        let g = if s.side == Side::Left {
            &inp.estimate.left_n
        } else {
            &inp.estimate.right_n
        };
        let fr = [s.a, s.b - 1];
        let top = max((s.a..s.b).map(|i| g[i].dot(inp.up))) / bw;
        peak.item(fr, top, (1.8..=3.2).contains(&top), || {
            format!("{:?} stance at frame {}: peak {top:.2} BW", s.side, s.a)
        });
        if let Some(next) = s.next_hs_s {
            let share = (s.to_s - s.hs_s) / (next - s.hs_s);
            stance.item(fr, share * 100.0, (0.25..=0.45).contains(&share), || {
                format!(
                    "{:?} stance at frame {}: {:.0} % of the cycle",
                    s.side,
                    s.a,
                    share * 100.0
                )
            });
        }
    }
    let none = "no complete stance was detected";
    vec![
        peak.done(none),
        stance.done("no complete gait cycle"),
        cadence_check(st, 140.0, 220.0, "running", inp.leg_m),
    ]
}

/// Physics: the ground only pushes, no support without a foot down, flights fall freely, stance
/// feet stay on the floor and do not slide.
fn physics_checks(inp: &Input) -> Vec<Check> {
    let bw = inp.body_weight_n;
    let n = inp.times.len();
    let mut pull = Builder::new(
        "ground_only_pushes",
        "the ground only pushes: the vertical force the motion needs is never negative while a foot is down",
        "≥ −0.1 BW",
        PHYSICS,
        false,
    );
    let mut support = Builder::new(
        "support_needs_a_foot",
        "no support without a foot on the ground",
        "≤ 0.2 BW with no foot down",
        PHYSICS,
        true,
    );
    // Runs of frames within a span, to report them compactly.
    let runs = |span: std::ops::Range<usize>, mask: &dyn Fn(usize) -> bool| -> Vec<[usize; 2]> {
        let mut out = Vec::new();
        let mut i = span.start;
        while i < span.end.min(n) {
            if mask(i) {
                let a = i;
                while i < span.end.min(n) && mask(i) {
                    i += 1;
                }
                out.push([a, i - 1]);
            } else {
                i += 1;
            }
        }
        out
    };
    let vert = |i: usize| inp.total_force_n[i].dot(inp.up);
    let finite = |i: usize| vert(i).is_finite();
    let (whole, known) = (inp.span(false), inp.span(true));
    // At frames with a foot down (a flight's force is the free-fall check's).
    // Away from each stance's first and last tenth (the events' timing error, where a run's
    // flight begins or ends).
    let inner = |c: &Option<f64>| c.is_some_and(|s| (0.1..=0.9).contains(&s));
    let supported = |i: usize| {
        finite(i)
            && (known.is_empty() || inner(&inp.contacts.left[i]) || inner(&inp.contacts.right[i]))
    };
    for r in runs(whole, &supported) {
        let m = min((r[0]..=r[1]).map(vert)) / bw;
        pull.item(r, m, m >= -0.1, || {
            format!("frames {}–{}: down to {m:.2} BW", r[0], r[1])
        });
    }
    let airborne =
        |i: usize| inp.contacts.left[i].is_none() && inp.contacts.right[i].is_none() && finite(i);
    let flights = runs(known.clone(), &airborne);
    for r in &flights {
        let m = max((r[0]..=r[1]).map(|i| inp.total_force_n[i].length())) / bw;
        support.item(*r, m, m <= 0.2, || {
            format!(
                "frames {}–{}: {m:.2} BW needed with no foot down",
                r[0], r[1]
            )
        });
    }
    let mut checks = vec![
        pull.done(&format!(
            "the trial ({:.2} s) is no longer than its two trimmed ends ({:.1} s each)",
            n as f64 / inp.rate_hz,
            super::analysis::TRIM_S
        )),
        support.done("a foot has no detected event: the feet's state is unknown"),
    ];
    // With events but no flight at all (walking), the support check passes.
    if flights.is_empty() && !known.is_empty() {
        let c = checks.last_mut().unwrap_or_else(|| unreachable!());
        c.status = Status::Pass;
        c.detail = "a foot is on the ground at every frame".into();
    }
    // Stance feet on the floor and still (relative to the belt).
    // Both bounds scale with the leg: 40 mm for a 0.9 m leg, and 0.2 m/s, in proportion to the
    // square root of the leg (speeds of dynamically similar gaits, Froude), or a tenth of the
    // gait's speed when that is more (a 4 m/s run slips as much as 0.2 m/s on its treadmill:
    // raised after Hamner's run, in-sample for it).
    let size = inp.leg_m / 0.9;
    let (float_m, slide_m_s) = (
        0.04 * size,
        (0.2 * size.sqrt()).max(0.1 * inp.gait.speed_m_s),
    );
    let mut float = Builder::new(
        "stance_foot_on_floor",
        "a foot in stance is on the floor",
        &format!(
            "lowest point ≤ {:.0} mm above the floor at mid-stance (4.4 % of the leg)",
            float_m * 1000.0
        ),
        "the motion's own floor (the feet's lowest points); the margin covers markers on the shoe",
        true,
    );
    let mut slide = Builder::new(
        "stance_foot_still",
        "a foot in stance does not slide",
        &format!("≤ {slide_m_s:.2} m/s at mid-stance, relative to the floor or belt (0.2 m/s for a 0.9 m leg, or a tenth of the gait's speed)"),
        "footskate, Kovar, Schreiner & Gleicher 2002 (SCA)",
        true,
    );
    let dt = 1.0 / inp.rate_hz;
    // The stance feet's mean vertical speed at mid-stance: a body floating up lifts them, stairs
    // and slopes do not (each stance stands on its step).
    let (mut rise_sum, mut rise_n) = (0.0, 0usize);
    for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
        let c = if k == 0 {
            &inp.contacts.left
        } else {
            &inp.contacts.right
        };
        // Each foot's own stances, where that foot's state is detected (the other foot's
        // events do not bound them: a foot whose stances the detectors miss leaves the other
        // foot's still judged).
        let own = inp.span_of(&[if k == 0 {
            &inp.events.left
        } else {
            &inp.events.right
        }]);
        for r in runs(own, &|i| c[i].is_some_and(|s| (0.3..=0.6).contains(&s))) {
            if r[1] < r[0] + 2 {
                continue;
            }
            let h = min((r[0]..=r[1]).map(|i| inp.foot_low_m[k][i])) - inp.floor_m;
            float.item(r, h * 1000.0, h <= float_m, || {
                format!(
                    "{side:?} stance at frames {}–{}: {:.0} mm above the floor",
                    r[0],
                    r[1],
                    h * 1000.0
                )
            });
            let p = inp.foot_centre_m[k];
            for i in r[0]..r[1] {
                let v = (p[i + 1] - p[i]).dot(inp.up) / dt;
                if v.is_finite() {
                    rise_sum += v;
                    rise_n += 1;
                }
            }
            let speed = max((r[0]..r[1]).map(|i| {
                let v = (p[i + 1] - p[i]) / dt - inp.belt_m_s;
                (v - inp.up * v.dot(inp.up)).length()
            }));
            slide.item(r, speed, speed <= slide_m_s, || {
                format!(
                    "{side:?} stance at frames {}–{}: the foot slides at {speed:.2} m/s",
                    r[0], r[1]
                )
            });
        }
    }
    let mut float = float.done("no mid-stance frames");
    checks.push(slide.done("no mid-stance frames"));
    checks.push(bone_check(inp));
    let mut floor = floor_check(inp);
    let rise_m_s = (rise_n > 0).then(|| rise_sum / rise_n as f64);
    if floor.status == Status::Fail && rise_m_s.is_some_and(|v| v.abs() <= STANCE_RISE_M_S) {
        // The lowest point moves but each stance stands still: the ground is not level.
        floor.status = Status::CannotJudge;
        floor.detail = format!(
            "{}, while the stance feet stay at their level (mean vertical speed at mid-stance \
             {:.3} m/s, ≤ {STANCE_RISE_M_S}): {UNEVEN}",
            floor.detail,
            rise_m_s.unwrap_or(f64::NAN)
        );
        float.status = Status::CannotJudge;
        float.detail = format!("{UNEVEN} (the floor is the lowest of the trial)");
    }
    checks.insert(checks.len() - 2, float);
    checks.push(floor);
    checks
}

/// What is said when the ground is not level.
pub const UNEVEN: &str =
    "the ground is not level (stairs or a slope): the checks are made for level ground";
/// The stance feet's mean vertical speed at mid-stance that still means standing on the
/// ground (a body floating up at a tenth of a metre per second lifts them by that).
pub const STANCE_RISE_M_S: f64 = 0.03;

/// The ground does not move: the feet's lowest point over each second of the trial stays at one
/// level. A body floating up or sinking moves it; so would a slope or stairs, which the checks
/// are not made for.
fn floor_check(inp: &Input) -> Check {
    let bound = FLOOR_DRIFT_LEG * inp.leg_m;
    let mut b = Builder::new(
        "floor_is_level",
        "the ground does not move: the feet's lowest point stays at one level",
        &format!(
            "the lowest point of each second within {:.0} mm of the others ({:.0} % of the leg)",
            bound * 1000.0,
            FLOOR_DRIFT_LEG * 100.0
        ),
        "physics: a level floor (a body floating up lifts its lowest point with it)",
        true,
    );
    let span = inp.span(false);
    let window = (inp.rate_hz.round() as usize).max(1);
    let mut lows: Vec<(usize, f64)> = Vec::new();
    let mut a = span.start;
    while a + window <= span.end {
        // Only a second that holds both feet at (nearly) every frame: at the edges of the
        // markers' visibility a second may hold just a swing.
        let tracked = (a..a + window)
            .filter(|&i| inp.foot_low_m[0][i].is_finite() && inp.foot_low_m[1][i].is_finite())
            .count();
        if tracked * 10 >= window * 9 {
            let m = min((a..a + window).flat_map(|i| [inp.foot_low_m[0][i], inp.foot_low_m[1][i]]));
            if m.is_finite() {
                lows.push((a, m));
            }
        }
        a += window;
    }
    if lows.len() >= 2 {
        let lo = min(lows.iter().map(|x| x.1));
        let hi = max(lows.iter().map(|x| x.1));
        let range = hi - lo;
        let at = |v: f64| lows.iter().find(|x| x.1 == v).map_or(0, |x| x.0);
        b.item(
            [span.start, span.end - 1],
            range * 1000.0,
            range <= bound,
            || {
                format!(
                    "the feet's lowest point moves by {:.0} mm (frame {} to frame {})",
                    range * 1000.0,
                    at(lo),
                    at(hi)
                )
            },
        );
    }
    b.done("fewer than two seconds with both feet tracked between the trimmed ends")
}

/// Bones keep their length: a segment between two centres changes length only by what the skin
/// and the markers on it move (soft-tissue artefact: centimetres over a gait cycle, millimetres
/// from one frame to the next), never suddenly. A landmark that jumps (a teleported pelvis, a
/// swapped label) changes it by centimetres in one frame.
fn bone_check(inp: &Input) -> Check {
    let bound = BONE_JUMP_LEG * inp.leg_m;
    let mut b = Builder::new(
        "bones_keep_their_length",
        "bones keep their length: no segment stretches or shrinks suddenly",
        &format!("≤ {:.0} mm from one frame to the next ({:.1} % of the leg)", bound * 1000.0, BONE_JUMP_LEG * 100.0),
        "rigid bones; soft-tissue artefact moves markers by centimetres over a cycle (Leardini et al. 2005, Gait & Posture 21:212)",
        true,
    );
    let n = inp.times.len();
    for (name, jump, at) in inp.length_jumps {
        b.item([*at, *at], jump * 1000.0, *jump <= bound, || {
            format!("{name}: {:.0} mm at frame {at}", jump * 1000.0)
        });
    }
    let _ = n;
    b.done("no rigid segment")
}

/// The plates: each contact within a stance of its foot, the RMS over the frames they measure,
/// and the body weight they weigh.
fn plate_checks(inp: &Input) -> Vec<Check> {
    let mut out = Vec::new();
    if let Some(m) = inp.measured {
        // Each plate contact (of at least 0.1 s, within the frames whose feet's state the events
        // tell) against the stances: under the other foot's stance instead of its own, the plate
        // is under the wrong foot (the motion and the plates contradict each other); under
        // neither, the events and the plates disagree (the analysis cannot be trusted).
        let mut wrong = Builder::new(
            "plates_under_their_foot",
            "each plate contact falls within a stance of the foot it is under, not the other's",
            "≥ 50 % of the contact in its foot's stance, unless it fits the other foot's",
            "physics: a foot in the air carries nothing",
            false,
        );
        let mut timing = Builder::new(
            "plates_match_the_events",
            "the plates' contacts agree with the events' stances",
            "≥ 50 % of each contact in its foot's stance",
            "the events are detected from the kinematics; a plate contact outside every stance means they missed it",
            false,
        )
        .role(Role::Trust);
        let known = inp.span(true);
        let frame = |t: f64| {
            inp.times
                .partition_point(|&x| x < t)
                .min(inp.times.len().saturating_sub(1))
        };
        for c in &m.contacts {
            let Some(side) = c.side else { continue };
            let (own, other) = if side == Side::Left {
                (&inp.contacts.left, &inp.contacts.right)
            } else {
                (&inp.contacts.right, &inp.contacts.left)
            };
            let (a, z) = (
                frame(c.start_s).max(known.start),
                frame(c.end_s).min(known.end.saturating_sub(1)),
            );
            if c.end_s - c.start_s < 0.1 || z < a + 2 {
                continue;
            }
            let share = |d: &Vec<Option<f64>>| {
                (a..=z).filter(|&k| d[k].is_some()).count() as f64 / (z + 1 - a) as f64
            };
            let (mine, theirs) = (share(own), share(other));
            let what = |mine: f64, theirs: f64| {
                format!(
                    "{} {:.2}–{:.2} s under the {side:?} foot: {:.0} % of it in that foot's stance, {:.0} % in the other's",
                    c.series,
                    c.start_s,
                    c.end_s,
                    mine * 100.0,
                    theirs * 100.0
                )
            };
            let swapped = mine < 0.5 && theirs >= 0.8;
            wrong.item([a, z], mine * 100.0, !swapped, || what(mine, theirs));
            timing.item([a, z], mine * 100.0, mine >= 0.5 || swapped, || {
                what(mine, theirs)
            });
        }
        out.push(
            wrong.done("no plate contact of 0.1 s or more where the events tell the feet's state"),
        );
        out.push(
            timing.done("no plate contact of 0.1 s or more where the events tell the feet's state"),
        );
    }
    if let Some(m) = inp.measured {
        // The whole body's ground reaction, which the kinematics fix without any choice (how it
        // is shared between the feet in double support is the method's guess, so the per-foot
        // figures inform but do not decide), over frames where a foot is down and every foot
        // down is measured.
        let mut b = Builder::new(
            "total_grf_vs_plates",
            "the ground reaction the motion needs, against the plates, where they measure every contact",
            &format!("RMS ≤ {:.0} % BW per component", TOTAL_RMS_BW * 100.0),
            "physics (Newton: Σ m (a − g) is the ground reaction); the bound is the estimate's error on real captures (the corpus), out of sample for subject01, walking2 and Hamner",
            true,
        )
        .role(Role::Trust);
        let frames: Vec<usize> = (0..inp.times.len().min(inp.right.len()))
            .filter(|&i| {
                (m.left_covered[i] || m.right_covered[i])
                    && m.all_measured(inp.contacts, i)
                    && inp.right[i].is_finite()
            })
            .collect();
        let mut acc = [0.0; 3];
        let mut count = 0;
        for &i in &frames {
            let d = inp.total_force_n[i] - (m.left[i] + m.right[i]);
            if !d.is_finite() {
                continue;
            }
            for (a, c) in
                acc.iter_mut()
                    .zip([d.dot(inp.up), d.dot(inp.progression), d.dot(inp.right[i])])
            {
                *a += c * c;
            }
            count += 1;
        }
        if count > 0 {
            let rms = acc.map(|a| (a / count as f64).sqrt() / inp.body_weight_n);
            let worst = rms.iter().copied().fold(f64::NAN, f64::max);
            b.item(
                [frames[0], frames[frames.len() - 1]],
                worst * 100.0,
                worst <= TOTAL_RMS_BW,
                || {
                    format!(
                    "{:.1} / {:.1} / {:.1} % BW (vertical, fore-aft, lateral) over {count} frames",
                    rms[0] * 100.0,
                    rms[1] * 100.0,
                    rms[2] * 100.0
                )
                },
            );
        }
        let mut c = b.done("the plates measure no frame at which every foot down is on a plate");
        c.frames.clear();
        c.frame_count = count;
        out.push(c);
    }
    if let Some(kg) = inp.plates_mass_kg {
        let mut b = Builder::new(
            "body_weight_vs_plates",
            "the body's mass against the weight the plates measure (single support on a plate, else every contact on a plate)",
            "within ±10 %",
            "physics: the vertical impulse is the body's weight over the time plus its change of momentum",
            true,
        );
        let rel = (inp.model_mass_kg - kg) / kg * 100.0;
        b.item(
            [0, inp.times.len().saturating_sub(1)],
            rel.abs(),
            rel.abs() <= 10.0,
            || {
                format!(
                    "the model's {:.1} kg is {rel:+.0} % of the plates' {kg:.1} kg",
                    inp.model_mass_kg
                )
            },
        );
        out.push(b.done(""));
    }
    out
}

/// The free fall of a run's flights: with no foot down, the whole-body force stays near zero.
fn flight_check(inp: &Input) -> Check {
    let mut b = Builder::new(
        "flight_is_free_fall",
        "in flight the body falls freely",
        "mean whole-body force ≤ 0.25 BW inside each flight (both feet off the ground)",
        PHYSICS,
        true,
    );
    let known = inp.span(true);
    let n = known.end;
    let mut i = known.start;
    while i < n {
        let off = |i: usize| inp.contacts.left[i].is_none() && inp.contacts.right[i].is_none();
        if off(i) {
            let a = i;
            while i < n && off(i) {
                i += 1;
            }
            let r = [a, i - 1];
            // Its interior (a frame of the events' timing error off each end).
            if r[1] >= r[0] + 2 {
                let inner = r[0] + 1..r[1];
                let m = inner
                    .clone()
                    .map(|k| inp.total_force_n[k].length())
                    .sum::<f64>()
                    / inner.len() as f64
                    / inp.body_weight_n;
                b.item(r, m, m <= 0.25, || {
                    format!("flight at frames {}–{}: {m:.2} BW on average", r[0], r[1])
                });
            }
        } else {
            i += 1;
        }
    }
    b.done("no flight phase was detected")
}

/// All the checks for the gait, and the verdict.
pub fn validate(inp: &Input) -> Validation {
    let st = stances(inp);
    let mut checks = physics_checks(inp);
    if matches!(inp.gait.kind, GaitKind::Standing | GaitKind::Other) {
        // The events come from gait detectors: for what is not a gait, the feet's state they
        // give is not known, so the checks built on it are not made.
        checks.retain(|c| {
            matches!(
                c.id,
                "ground_only_pushes" | "bones_keep_their_length" | "floor_is_level"
            )
        });
    }
    let mut needed: Vec<&'static str> = vec!["ground_only_pushes"];
    match inp.gait.kind {
        GaitKind::Walking => {
            let w = walking_checks(inp, &st);
            needed.extend(["vertical_double_hump", "stance_share_walking"]);
            checks.extend(w);
        }
        GaitKind::Running => {
            checks.extend(running_checks(inp, &st));
            // A run's flights are free falls; the generic support check says the same.
            checks.retain(|c| c.id != "support_needs_a_foot");
            checks.push(flight_check(inp));
            needed.extend(["vertical_peak_running", "flight_is_free_fall"]);
        }
        GaitKind::Standing | GaitKind::Other => {}
    }
    checks.extend(plate_checks(inp));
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
    } else if checks.iter().any(|c| {
        c.id == "floor_is_level" && c.status == Status::CannotJudge && c.detail.ends_with(UNEVEN)
    }) {
        reasons.push(UNEVEN.to_string());
        Verdict::CannotJudge
    } else if !distrust.is_empty() {
        reasons = distrust
            .into_iter()
            .map(|r| format!("the analysis disagrees with the plates, so it cannot be trusted on this trial: {r}"))
            .collect();
        Verdict::CannotJudge
    } else if matches!(inp.gait.kind, GaitKind::Standing | GaitKind::Other) {
        reasons.push(match inp.gait.kind {
            GaitKind::Standing => format!(
                "a standing trial ({}): the gait checks are for walking and running",
                inp.gait.why
            ),
            _ => format!(
                "not a gait the checks know ({}): they are for walking and running",
                inp.gait.why
            ),
        });
        Verdict::CannotJudge
    } else {
        let missing: Vec<String> = checks
            .iter()
            .filter(|c| c.status == Status::CannotJudge && needed.contains(&c.id))
            .map(|c| format!("{}: {}", c.name, c.detail))
            .collect();
        if missing.is_empty() {
            Verdict::Valid
        } else {
            reasons.extend(missing);
            Verdict::CannotJudge
        }
    };
    Validation {
        gait: inp.gait.clone(),
        rmse: inp.rmse.cloned(),
        checks,
        verdict,
        reasons,
    }
}

/// RMS of estimate − measurement over the frames each foot's measurement covers completely.
pub fn rmse(
    est: &Estimate,
    meas: &FeetGrf,
    up: DVec3,
    prog: DVec3,
    right: &[DVec3],
    bw: f64,
) -> Rmse {
    let mut r = Rmse::default();
    let mut acc = [[0.0; 3]; 2];
    let mut dacc = [0.0; 3];
    let (mut counts, mut nd) = ([0usize; 2], 0usize);
    for (i, &z) in right.iter().enumerate().take(est.left_n.len()) {
        if !z.is_finite() {
            continue;
        }
        let pairs = [
            (est.left_n[i], meas.left[i], meas.left_covered[i]),
            (est.right_n[i], meas.right[i], meas.right_covered[i]),
        ];
        for (k, (a, b, covered)) in pairs.iter().enumerate() {
            if !(*covered && a.is_finite() && b.is_finite()) {
                continue;
            }
            let d = *a - *b;
            let d = [d.dot(up), d.dot(prog), d.dot(z)];
            for c in 0..3 {
                acc[k][c] += d[c] * d[c];
                if est.double_support[i] && meas.left_covered[i] && meas.right_covered[i] {
                    dacc[c] += d[c] * d[c];
                }
            }
            counts[k] += 1;
            if est.double_support[i] && meas.left_covered[i] && meas.right_covered[i] {
                nd += 1;
            }
        }
    }
    let f = |s: f64, n: usize| {
        if n > 0 {
            (s / n as f64).sqrt()
        } else {
            f64::NAN
        }
    };
    for c in 0..3 {
        r.left_n[c] = f(acc[0][c], counts[0]);
        r.right_n[c] = f(acc[1][c], counts[1]);
        r.left_bw[c] = r.left_n[c] / bw;
        r.right_bw[c] = r.right_n[c] / bw;
        r.double_support_n[c] = f(dacc[c], nd);
    }
    r.left_frames = counts[0];
    r.right_frames = counts[1];
    r.frames = counts[0].max(counts[1]);
    r
}

/// How the plates weighed the subject: which frames [`mass_from_plates`] summed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Weighing {
    /// Single support on a plate: one foot down, its contact measured completely.
    SingleSupport,
    /// Every foot on the ground measured completely (double support included): used when the
    /// trial has no single support long enough on a plate (standing on two plates).
    AllOnPlates,
}

impl Weighing {
    /// The frames summed, as the notes say it.
    pub fn frames(self) -> &'static str {
        match self {
            Weighing::SingleSupport => "single support on a plate",
            Weighing::AllOnPlates => "frames whose every contact is on a plate",
        }
    }
}

/// What the plates weigh ([`mass_from_plates`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PlatesMass {
    pub mass_kg: f64,
    /// The runs of frames summed, start and end, s.
    pub windows_s: Vec<[f64; 2]>,
    pub weighing: Weighing,
}

/// Body mass from the plates, over runs of frames (each at least 0.2 s long) of single support
/// on a plate, where one plate carries the whole body; when the trial has none (standing on
/// two plates), over the runs at which every foot on the ground is measured completely. The
/// impulse of the total vertical force over a run is m·(g·T + Δv), with Δv the change of the
/// centre of mass's vertical velocity over the run (`com_vz`, from the kinematics: it needs only
/// the mass fractions, not the mass), so m = ΣF·dt / Σ(g·T + Δv); Δv corrects the phase of the
/// gait a run covers. Double support comes second because a foot partly off its plate there (a
/// heel in the gap between two plates) lowers the total without the coverage test seeing it.
pub fn mass_from_plates(
    meas: &FeetGrf,
    contacts: &Contacts,
    times: &[f64],
    rate_hz: f64,
    up: DVec3,
    com_vz: &[f64],
) -> Option<PlatesMass> {
    let all_on_plates = |k: usize| {
        (contacts.left[k].is_some() || contacts.right[k].is_some())
            && meas.all_measured(contacts, k)
            && (meas.left_covered[k] || meas.right_covered[k])
            && com_vz[k].is_finite()
    };
    let single =
        |k: usize| all_on_plates(k) && (contacts.left[k].is_some() != contacts.right[k].is_some());
    let weigh = |how: Weighing, ok: &dyn Fn(usize) -> bool| {
        let (mass_kg, windows_s) = weigh_over_runs(meas, times, rate_hz, up, com_vz, ok)?;
        Some(PlatesMass {
            mass_kg,
            windows_s,
            weighing: how,
        })
    };
    weigh(Weighing::SingleSupport, &single).or_else(|| weigh(Weighing::AllOnPlates, &all_on_plates))
}

/// The mass the plates' impulse gives over the runs of frames where `ok` holds (see
/// [`mass_from_plates`]), with the runs' times; `None` without a run of 0.2 s.
fn weigh_over_runs(
    meas: &FeetGrf,
    times: &[f64],
    rate_hz: f64,
    up: DVec3,
    com_vz: &[f64],
    ok: &dyn Fn(usize) -> bool,
) -> Option<(f64, Vec<[f64; 2]>)> {
    let n = times.len().min(com_vz.len());
    let min_len = (0.2 * rate_hz).round() as usize;
    let (mut impulse, mut denominator) = (0.0, 0.0);
    let mut windows = Vec::new();
    let dt = 1.0 / rate_hz;
    let mut i = 0;
    while i < n {
        if !ok(i) {
            i += 1;
            continue;
        }
        let a = i;
        while i < n && ok(i) {
            i += 1;
        }
        let b = i - 1;
        if b - a < min_len {
            continue;
        }
        impulse += (a..b)
            .map(|k| (meas.left[k] + meas.right[k]).dot(up))
            .sum::<f64>()
            * dt;
        denominator += GRAVITY_M_S2 * (b - a) as f64 * dt + (com_vz[b] - com_vz[a]);
        windows.push([times[a], times[b]]);
    }
    let kg = impulse / denominator;
    (!windows.is_empty() && kg.is_finite() && kg > 5.0).then_some((kg, windows))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plates' weighing on synthetic frames at 100 Hz (COM velocity constant, so the impulse
    /// is the weight): a walk whose double supports read 30 % short (a heel in the gap between
    /// two plates) is weighed in single support, at the true 70 kg; standing on two plates (no
    /// single support) is weighed over every frame.
    #[test]
    fn the_plates_weigh_in_single_support_else_over_every_contact() {
        let (rate, kg) = (100.0, 70.0);
        let n = 300;
        let times: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
        let up = DVec3::Z;
        let com_vz = vec![0.0; n];
        let weight = kg * GRAVITY_M_S2;
        // Walk: 0.4 s single support on the left, 0.1 s double, 0.4 s right, 0.1 s double, …
        let phase = |i: usize| (i % 100) as f64 / 100.0;
        let mut contacts = Contacts {
            left: vec![None; n],
            right: vec![None; n],
        };
        let mut meas = FeetGrf {
            left: vec![DVec3::ZERO; n],
            right: vec![DVec3::ZERO; n],
            left_covered: vec![true; n],
            right_covered: vec![true; n],
            ..Default::default()
        };
        for i in 0..n {
            let p = phase(i);
            let (l, r) = match p {
                p if p < 0.4 => (1.0, 0.0),
                p if p < 0.5 => (0.35, 0.35),
                p if p < 0.9 => (0.0, 1.0),
                _ => (0.35, 0.35),
            };
            if l > 0.0 {
                contacts.left[i] = Some(0.5);
            }
            if r > 0.0 {
                contacts.right[i] = Some(0.5);
            }
            meas.left[i] = up * l * weight;
            meas.right[i] = up * r * weight;
        }
        let pm = mass_from_plates(&meas, &contacts, &times, rate, up, &com_vz).unwrap();
        assert_eq!(pm.weighing, Weighing::SingleSupport);
        assert!((pm.mass_kg - kg).abs() < 1e-9, "{}", pm.mass_kg);
        assert_eq!(pm.windows_s.len(), 6);
        // Over every frame, the double supports' deficit would have shown.
        let all = weigh_over_runs(&meas, &times, rate, up, &com_vz, &|k| {
            contacts.left[k].is_some() || contacts.right[k].is_some()
        })
        .unwrap();
        assert!(all.0 < 0.95 * kg, "{}", all.0);

        // Standing on two plates: no single support, weighed over every frame.
        let standing = Contacts {
            left: vec![Some(0.5); n],
            right: vec![Some(0.5); n],
        };
        for i in 0..n {
            meas.left[i] = up * 0.5 * weight;
            meas.right[i] = up * 0.5 * weight;
        }
        let pm = mass_from_plates(&meas, &standing, &times, rate, up, &com_vz).unwrap();
        assert_eq!(pm.weighing, Weighing::AllOnPlates);
        assert!((pm.mass_kg - kg).abs() < 1e-9, "{}", pm.mass_kg);
        assert_eq!(pm.windows_s, vec![[0.0, times[n - 1]]]);
    }

    /// A check that fails on thousands of stances (an hour of capture) describes the first few
    /// and counts the rest, so that its reason stays one readable line.
    #[test]
    fn a_long_list_of_failures_is_cut_and_counted() {
        let mut b = Builder::new("cadence", "cadence", "≤ 1", PAPER, true);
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
}
