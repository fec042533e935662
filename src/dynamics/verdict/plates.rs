//! The force plates: each contact under its foot, the whole-body force against them, the
//! weight they weigh, and the RMS errors of an estimate against them.

use glam::DVec3;

use super::{Builder, Check, CheckId, Input, Rmse, Role};
use crate::dynamics::contacts::FeetGrf;
use crate::dynamics::{Contacts, Estimate, GRAVITY_M_S2};
use crate::trial::Side;

/// The bound on the whole-body ground reaction's RMS error against the plates, BW.
pub const TOTAL_RMS_BW: f64 = 0.10;

/// How far in time a plate's force may lie from the motion's before the plate is out of step
/// with it, s (or [`LAG_BOUND_FRAMES`] frames, whichever is longer). Set a priori: a capture
/// system's cameras and plates share a clock to within a frame, and the analysis' low-pass and
/// differences are centred (they shift nothing); a sixth of the 6 Hz cut-off's period (28 ms)
/// and a frame or two of the estimate's own shape errors stay inside it.
pub const LAG_BOUND_S: f64 = 0.05;

/// The lag bound in frames, for slow cameras (three frames: 50 ms at 60 Hz).
pub const LAG_BOUND_FRAMES: f64 = 3.0;

/// The lags tried, s either way: beyond the bound by three times.
const LAG_SEARCH_S: f64 = 0.15;

/// A plate is out of step only if a lag beyond the bound leaves less than this share of the
/// motion's error against it unshifted: a timing offset, not a shape the estimate misses.
const LAG_GAIN: f64 = 0.5;

/// The plates: each contact within a stance of its foot, the RMS over the frames they measure,
/// and the body weight they weigh.
/// With them, the plates out of step with the motion ([`lag_check`]), by series name.
pub(super) fn plate_checks(inp: &Input) -> (Vec<Check>, Vec<String>) {
    let (mut out, mut out_of_step) = (Vec::new(), Vec::new());
    if let Some(m) = inp.measured {
        out.extend(contacts_checks(inp, m));
        out.push(total_check(inp, m));
        let (lag, names) = lag_check(inp, m);
        out.push(lag);
        out_of_step = names;
    }
    if let Some(kg) = inp.plates_mass_kg {
        out.push(weight_check(inp, kg));
    }
    (out, out_of_step)
}

/// The plates' contacts against the events' stances: under the wrong foot, or under neither.
fn contacts_checks(inp: &Input, m: &FeetGrf) -> [Check; 2] {
    // Each plate contact (of at least 0.1 s, within the frames whose feet's state the events
    // tell) against the stances: under the other foot's stance instead of its own, the plate
    // is under the wrong foot (the motion and the plates contradict each other); under
    // neither, the events and the plates disagree (the analysis cannot be trusted).
    let mut wrong = Builder::new(
        CheckId::PlatesUnderTheirFoot,
        "each plate contact falls within a stance of the foot it is under, not the other's",
        "≥ 50 % of the contact in its foot's stance, unless it fits the other foot's",
        "physics: a foot in the air carries nothing",
        false,
    );
    let mut timing = Builder::new(
    CheckId::PlatesMatchTheEvents,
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
    [
        wrong.done("no plate contact of 0.1 s or more where the events tell the feet's state"),
        timing.done("no plate contact of 0.1 s or more where the events tell the feet's state"),
    ]
}

/// The whole-body ground reaction the motion needs against the plates.
fn total_check(inp: &Input, m: &FeetGrf) -> Check {
    // The whole body's ground reaction, which the kinematics fix without any choice (how it
    // is shared between the feet in double support is the method's guess, so the per-foot
    // figures inform but do not decide), over frames where a foot is down and every foot
    // down is measured.
    let mut b = Builder::new(
    CheckId::TotalGrfVsPlates,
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
    c
}

/// Each plate's force against the motion's in time: over the frames where the motion has one
/// foot alone down during the plate's contact under that foot, the vertical force the motion
/// needs against that foot's force from the plates shifted by each lag within
/// ±[`LAG_SEARCH_S`]. A plate that agrees at some lag beyond the bound more than twice as well
/// as unshifted (the error it leaves under [`LAG_GAIN`] of the unshifted) leads or trails the
/// motion: its analog channels are out of step with the cameras (an offset the capture's export
/// carried, a plate on its own clock), and the analysis cannot be trusted against it. A foot
/// partly off its plate errs at every lag alike, and passes.
fn lag_check(inp: &Input, m: &FeetGrf) -> (Check, Vec<String>) {
    let bound_s = LAG_BOUND_S.max(LAG_BOUND_FRAMES / inp.rate_hz);
    let mut b = Builder::new(
        CheckId::PlatesKeepTimeWithTheMotion,
        "each plate's force keeps time with the force the motion needs (its single supports, the best of the lags within ±0.15 s)",
        &format!(
            "no lag beyond {:.0} ms leaves less than half the unshifted error (the share it leaves > {LAG_GAIN})",
            bound_s * 1000.0
        ),
        "physics: the plate and the cameras see one motion at one time (a shared clock within a frame; the analysis' filters are centred)",
        false,
    )
    .role(Role::Trust);
    let n = inp
        .times
        .len()
        .min(inp.total_force_n.len())
        .min(m.left.len());
    let known = inp.span(true);
    let up = inp.up;
    // Each foot's force from the plates, per frame (zero off them): where the motion has that
    // foot alone down, the whole body's. Not only over the stances the plates measure
    // completely: a plate far out of step leaves no stance measured.
    let foot = |side: Side| -> Vec<f64> {
        let f = if side == Side::Left {
            &m.left
        } else {
            &m.right
        };
        f.iter().take(n).map(|v| v.dot(up)).collect()
    };
    let feet = [foot(Side::Left), foot(Side::Right)];
    let mut names: Vec<&str> = m.contacts.iter().map(|c| c.series.as_str()).collect();
    names.sort_unstable();
    names.dedup();
    let reach = (LAG_SEARCH_S * inp.rate_hz).round() as i64;
    let mut out_of_step = Vec::new();
    // The first lag beyond the bound, frames.
    let reach_min = (bound_s * inp.rate_hz + 1e-9).floor() as i64 + 1;
    for name in names {
        // Per frame, the foot this plate's contact is under (0 left, 1 right), then the frames
        // where the motion has that foot alone down.
        let mut under: Vec<Option<usize>> = vec![None; n];
        for c in m.contacts.iter().filter(|c| c.series == name) {
            let Some(side) = c.side else { continue };
            let a = inp.times.partition_point(|&t| t < c.start_s);
            let b = inp.times.partition_point(|&t| t <= c.end_s).min(n);
            under[a.min(b)..b].fill(Some(usize::from(side == Side::Right)));
        }
        let frames: Vec<(usize, usize)> = (known.start..known.end.min(n))
            .filter_map(|i| {
                let s = under[i]?;
                let down = [&inp.contacts.left, &inp.contacts.right].map(|d| d[i].is_some());
                (down[s] && !down[1 - s] && inp.total_force_n[i].is_finite()).then_some((i, s))
            })
            .collect();
        if (frames.len() as f64) < 0.2 * inp.rate_hz {
            continue;
        }
        // RMS of the motion's force at frame i against the plates' at i − k, over the frames
        // that have a partner (at least 80 % of them).
        let rms_at = |k: i64| {
            let (mut sq, mut count) = (0.0, 0usize);
            for &(i, s) in &frames {
                let j = i as i64 - k;
                let Some(&p) = usize::try_from(j).ok().and_then(|j| feet[s].get(j)) else {
                    continue;
                };
                if p.is_finite() {
                    sq += (inp.total_force_n[i].dot(up) - p).powi(2);
                    count += 1;
                }
            }
            (count * 10 >= frames.len() * 8).then(|| (sq / count as f64).sqrt())
        };
        let Some(at_zero) = rms_at(0) else { continue };
        // The best lag beyond the bound, and the share of the unshifted error it leaves.
        let beyond = (reach_min..=reach)
            .flat_map(|k| [k, -k])
            .filter_map(|k| rms_at(k).map(|r| (k, r)))
            .min_by(|x, y| x.1.total_cmp(&y.1));
        let Some((best_k, best)) = beyond else {
            continue;
        };
        let left = if at_zero > 0.0 { best / at_zero } else { 1.0 };
        if left <= LAG_GAIN {
            out_of_step.push(name.to_string());
        }
        let lag_s = best_k as f64 / inp.rate_hz;
        let span = [frames[0].0, frames[frames.len() - 1].0];
        b.item(span, left, left > LAG_GAIN, || {
            format!(
                "{name}'s force {} the motion's by {:.0} ms over {} frames of single support: {:.1} % BW at that lag, {:.1} unshifted (check the plates' synchronisation with the cameras)",
                if lag_s > 0.0 { "leads" } else { "trails" },
                lag_s.abs() * 1000.0,
                frames.len(),
                best / inp.body_weight_n * 100.0,
                at_zero / inp.body_weight_n * 100.0
            )
        });
    }
    (
        b.done("no plate holds 0.2 s of a single support"),
        out_of_step,
    )
}

/// The model's mass against the plates' weighing.
fn weight_check(inp: &Input, kg: f64) -> Check {
    let mut b = Builder::new(
    CheckId::BodyWeightVsPlates,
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
    b.done("")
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
}
