//! Force platforms (C3D types 1–4) to lab-frame ground reactions.
//!
//! The plate frame follows the C3D convention (as ezc3d, BTK and OpenSim read it): corners are
//! numbered by the plate quadrants +x+y, −x+y, −x−y, +x−y, so the plate x axis is
//! corner1 − corner2, y is corner1 − corner4 (orthogonalised), z = x × y points into the plate.
//! Rotated into the lab, the channels give the ground reaction on the subject (vertical positive
//! under load), as ezc3d, BTK and OpenSim read them. FORCE_PLATFORM:ORIGIN is the transducer origin's
//! offset from the surface centre in the plate frame; its z must be negative (below the surface
//! in a z-down plate frame) and is negated when a file stores it positive, as other readers do.
//!
//! Per sample, with the moment first carried to the surface centre (M_c = M_o + F × origin):
//! COP = (−M_c,y / F_z, M_c,x / F_z, 0) in the plate frame, free moment T_z = M_c,z + F_x·COP_y −
//! F_y·COP_x. Type 3 (Kistler, 8 channels) builds F and M_o from the sensor offsets a, b, az0
//! stored in ORIGIN; type 4 multiplies the 6 channels by FORCE_PLATFORM:CAL_MATRIX first.

use glam::{DMat3, DVec3};

use crate::trial::{Analog, ForcePlate, GroundReaction, Trial};

/// Vertical force at or below which a plate carries no foot: its COP is undefined (NaN) and a
/// contact neither starts nor lasts, N. The one threshold of the program (readers, contacts,
/// coverage), changeable with `--cop-threshold-n` on `forces`.
pub const COP_THRESHOLD_N: f64 = 20.0;

/// How plate channels become ground reactions.
#[derive(Clone, Copy, Debug)]
pub struct PlateOptions {
    /// Vertical force below which the COP is undefined (NaN), newtons.
    pub cop_threshold_n: f64,
    /// Subtract each plate channel's mean over FORCE_PLATFORM:ZERO (off by default so that
    /// values match other readers).
    pub baseline_correction: bool,
    /// Check each plate before use (unzeroed plates, moment units, the COP on the plate; see
    /// [`checked_reactions`]). Off: the file's values as other readers give them.
    pub check: bool,
}

impl Default for PlateOptions {
    fn default() -> Self {
        PlateOptions {
            cop_threshold_n: COP_THRESHOLD_N,
            baseline_correction: false,
            check: true,
        }
    }
}

type ReadOptions = PlateOptions;

impl ForcePlate {
    /// Lab-from-plate rotation (columns are the plate axes in the lab).
    pub fn lab_from_plate(&self) -> DMat3 {
        let c = &self.corners_m;
        let x = c[0] - c[1];
        let y0 = c[0] - c[3];
        let z = x.cross(y0);
        let y = z.cross(x);
        DMat3::from_cols(
            x.normalize_or_zero(),
            y.normalize_or_zero(),
            z.normalize_or_zero(),
        )
    }
    pub fn centre_m(&self) -> DVec3 {
        (self.corners_m[0] + self.corners_m[1] + self.corners_m[2] + self.corners_m[3]) / 4.0
    }
    /// Whether point `p`, seen from above (`up`), lies over the plate's top (its corners, with
    /// `margin_m` around them).
    pub fn covers(&self, p: DVec3, up: DVec3, margin_m: f64) -> bool {
        let horizontal = |v: DVec3| v - up * v.dot(up);
        let c = &self.corners_m;
        let x = horizontal(c[0] - c[1]);
        let y = horizontal(c[0] - c[3]);
        let (hx, hy) = (x.length() / 2.0, y.length() / 2.0);
        let (Some(ux), Some(uy)) = (x.try_normalize(), y.try_normalize()) else {
            return false;
        };
        let d = horizontal(p - self.centre_m());
        d.dot(ux).abs() <= hx + margin_m && d.dot(uy).abs() <= hy + margin_m
    }
}

/// Every plate's lab-frame reaction, checked before use ([`check_plate`]), with what the checks
/// corrected or refused, one line per plate.
pub fn checked_reactions(trial: &Trial, opts: &ReadOptions) -> (Vec<GroundReaction>, Vec<String>) {
    let Some(analog) = trial.analog.as_ref() else {
        return (Vec::new(), Vec::new());
    };
    let up = trial.vertical_axis.unit();
    let spf = (analog.rate_hz / trial.point_rate_hz).round().max(1.0) as usize;
    let mut notes = Vec::new();
    let out = trial
        .force_plates
        .iter()
        .enumerate()
        .map(|(k, plate)| {
            let name = format!("fp{}", k + 1);
            let (mut gr, note) = if opts.check {
                check_plate(plate, analog, spf, up, trial.first_frame_time_s, opts)
            } else {
                (plate_reaction(plate, analog, spf, up, opts), None)
            };
            if let Some(n) = note {
                notes.push(format!("{name}: {n}"));
            }
            gr.name = name;
            gr.first_time_s = trial.first_frame_time_s;
            gr
        })
        .collect();
    (out, notes)
}

/// The plate's vertical force per sample, N, and the force over which it is loaded: 50 N or a
/// tenth of its peak, whichever is more.
fn vertical_and_loaded_threshold(gr: &GroundReaction, up: DVec3) -> (Vec<f64>, f64) {
    let v: Vec<f64> = gr.force_n.iter().map(|f| f.dot(up)).collect();
    let peak = v
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max);
    let thr = (0.1 * peak).max(50.0);
    (v, thr)
}

/// The share of loaded samples (vertical force over 50 N and a tenth of the peak) whose COP lies
/// over the plate (its corners, with 5 cm of margin); `None` when the plate is never loaded.
pub fn cop_on_plate_share(plate: &ForcePlate, gr: &GroundReaction, up: DVec3) -> Option<f64> {
    let (v, thr) = vertical_and_loaded_threshold(gr, up);
    let c = &plate.corners_m;
    let centre = plate.centre_m();
    let flat = |x: DVec3| x - up * x.dot(up);
    let (ax, ay) = (flat(c[0] - c[1]), flat(c[0] - c[3]));
    let (ux, uy) = (ax.try_normalize()?, ay.try_normalize()?);
    let (hx, hy) = (ax.length() / 2.0 + 0.05, ay.length() / 2.0 + 0.05);
    let (mut on, mut n) = (0usize, 0usize);
    for (f, p) in v.iter().zip(&gr.cop_m) {
        if *f > thr && p.is_finite() {
            n += 1;
            let d = flat(*p - centre);
            if d.dot(ux).abs() <= hx && d.dot(uy).abs() <= hy {
                on += 1;
            }
        }
    }
    (n > 0).then(|| on as f64 / n as f64)
}

/// One plate checked before use:
/// - an unzeroed plate (its unloaded level away from zero) gets the mean of its channels over its
///   unloaded samples subtracted, when the file gives no baseline (`FORCE_PLATFORM:ZERO` with
///   `--baseline`);
/// - a plate whose vertical force steps by more than half its peak within one sample and stays
///   there ([`signal_faults`]: no foot loads a plate that fast) is refused;
/// - a centre of pressure off the plate while it is loaded (a moment unit inconsistent with the
///   scales and the corners: N·mm labelled N·m, or the reverse) is corrected when one factor of
///   1000 puts the COP on the plate;
/// - otherwise a plate whose COP stays off it is refused: its values are not numbers, and the
///   note says why.
fn check_plate(
    plate: &ForcePlate,
    analog: &Analog,
    spf: usize,
    up: DVec3,
    first_time_s: f64,
    opts: &ReadOptions,
) -> (GroundReaction, Option<String>) {
    let mut base = baseline(plate, analog, spf, opts);
    let mut gr = reaction_with(plate, analog, &base, up, opts);
    let mut notes = Vec::new();
    if !(opts.baseline_correction && plate.zero_frames.is_some()) {
        if let Some((unloaded, level)) = unloaded_samples(&gr, up) {
            if level.abs() > 5.0 {
                for (j, b) in base.iter_mut().enumerate() {
                    let ch = &analog.samples[plate.channels[j]];
                    *b = unloaded.iter().map(|&i| ch[i]).sum::<f64>() / unloaded.len() as f64;
                }
                gr = reaction_with(plate, analog, &base, up, opts);
                notes.push(format!(
                    "unloaded level of {level:.0} N subtracted (its channels' mean over the {:.0} % of the trial where it carries nothing)",
                    100.0 * unloaded.len() as f64 / gr.len().max(1) as f64
                ));
            }
        }
    }
    if let Some(sat) = saturation(plate, analog, &gr, up) {
        gr.refuse();
        notes.push(format!(
            "refused: its channel {} ({}) sits at {:.4} {} over {:.1} ms from {:.3} s while the plate is loaded, {}: a saturated channel measures no foot",
            plate.channels[sat.channel] + 1,
            analog.labels.get(plate.channels[sat.channel]).map_or("", String::as_str),
            sat.value,
            analog.units.get(plate.channels[sat.channel]).map_or("", String::as_str),
            sat.samples as f64 * 1e3 / gr.rate_hz,
            first_time_s + sat.first as f64 / gr.rate_hz,
            if sat.from_bits {
                "the converter's rail (ANALOG:BITS, OFFSET, SCALE)"
            } else {
                "a flat top at the channel's extreme"
            }
        ));
        return (gr, Some(notes.join("; ")));
    }
    let faults = signal_faults(&gr, up);
    if let Some(first) = faults.first() {
        gr.refuse();
        notes.push(format!(
            "refused: its vertical force steps by {:.0} N ({:.0} % of its largest) from one sample to the next ({:.2} ms) at {:.3} s and stays there ({} such step(s)): no foot loads or unloads a plate that fast, a fault of the signal (an amplifier reset, a saturation, lost samples)",
            first.step_n.abs(),
            first.share_of_peak * 100.0,
            1e3 / gr.rate_hz,
            first_time_s + first.sample as f64 / gr.rate_hz,
            faults.len()
        ));
        return (gr, Some(notes.join("; ")));
    }
    match cop_on_plate_share(plate, &gr, up) {
        Some(share) if share < 0.8 && plate.plate_type != 3 => {
            let fixed = [1e-3, 1e3].into_iter().find_map(|k| {
                let mut p = plate.clone();
                if plate.plate_type == 1 {
                    p.length_to_m *= k;
                } else {
                    p.moment_to_nm *= k;
                }
                let g = reaction_with(&p, analog, &base, up, opts);
                cop_on_plate_share(&p, &g, up)
                    .filter(|s| *s >= 0.9)
                    .map(|s| (g, k, s))
            });
            match fixed {
                Some((g, k, s)) => {
                    gr = g;
                    let what = if plate.plate_type == 1 {
                        "COP channels"
                    } else {
                        "moments"
                    };
                    notes.push(format!(
                        "its {what} read {} the unit they are labelled: scaled by {k} (the COP was on the plate at {:.0} % of the loaded samples, now {:.0} %)",
                        if k < 1.0 { "1000 times" } else { "a thousandth of" },
                        share * 100.0,
                        s * 100.0
                    ));
                }
                None => {
                    gr.refuse();
                    notes.push(format!(
                        "refused: its centre of pressure is off the plate at {:.0} % of the loaded samples, whatever the moment unit",
                        (1.0 - share) * 100.0
                    ));
                }
            }
        }
        _ => {}
    }
    (gr, (!notes.is_empty()).then(|| notes.join("; ")))
}

/// A channel held at its converter's limit for [`SATURATED_RAIL_SAMPLES`] samples, or held at
/// its extreme over the trial for [`SATURATED_FLAT_S`] where the file does not give its rails,
/// while the plate is loaded ([`saturation`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Saturation {
    /// The plate's channel (index into `ForcePlate::channels`).
    pub channel: usize,
    /// The first sample of the longest run at the limit, and how many.
    pub first: usize,
    pub samples: usize,
    /// The value held, in the channel's unit.
    pub value: f64,
    /// The limit is the converter's rail (ANALOG:BITS), not the flat top of the channel.
    pub from_bits: bool,
}

/// Samples in a row at the converter's rail that make a channel saturated: two (one could be a
/// spike; two at the very count the converter cannot pass are a clipped signal).
pub const SATURATED_RAIL_SAMPLES: usize = 2;
/// Without the file's rails, how long a channel must stay at its largest or smallest value of
/// the trial while the plate is loaded, s. A foot's force curve is flat at its peak within one
/// count of a 12-bit converter for about 11 ms (an 800 N hump of 0.1 s half-width, 2.4 N a
/// count); a clipped one stays at the limit as long as the load exceeds it. Set from that
/// reckoning, before any saturated trial was seen.
pub const SATURATED_FLAT_S: f64 = 0.025;

/// The longest run where any of the plate's channels is at its limit while the plate is loaded
/// (vertical force over 50 N and a tenth of its peak), when it makes the channel saturated:
/// at its rail ([`crate::trial::Analog::rails`]) for [`SATURATED_RAIL_SAMPLES`], or, where the
/// file gives no rails or the channel passes them (the rails are then not its converter's),
/// flat at its trial extreme for [`SATURATED_FLAT_S`]. `None` when no channel saturates.
pub fn saturation(
    plate: &ForcePlate,
    analog: &Analog,
    gr: &GroundReaction,
    up: DVec3,
) -> Option<Saturation> {
    let (v, thr) = vertical_and_loaded_threshold(gr, up);
    let loaded = |i: usize| v.get(i).is_some_and(|x| *x > thr);
    let mut best: Option<Saturation> = None;
    for (j, &c) in plate.channels.iter().enumerate() {
        let ch = &analog.samples[c];
        let (lo, hi) = ch
            .iter()
            .filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
        if !hi.is_finite() || hi <= lo {
            continue;
        }
        let tol = (hi - lo) * 1e-9;
        let rails = analog
            .rails
            .get(c)
            .copied()
            .flatten()
            .filter(|[a, b]| lo >= a - tol && hi <= b + tol);
        let (limits, need, from_bits) = match rails {
            Some(r) => (r, SATURATED_RAIL_SAMPLES, true),
            None => (
                [lo, hi],
                ((SATURATED_FLAT_S * gr.rate_hz).ceil() as usize).max(3),
                false,
            ),
        };
        for value in limits {
            let mut i = 0;
            while i < ch.len() {
                if (ch[i] - value).abs() <= tol && loaded(i) {
                    let first = i;
                    while i < ch.len() && (ch[i] - value).abs() <= tol {
                        i += 1;
                    }
                    let samples = i - first;
                    if samples >= need && best.is_none_or(|b| samples > b.samples) {
                        best = Some(Saturation {
                            channel: j,
                            first,
                            samples,
                            value,
                            from_bits,
                        });
                    }
                } else {
                    i += 1;
                }
            }
        }
    }
    best
}

/// The shortest analog sample over which [`signal_faults`] can tell a fault from a foot, s: at
/// 400 Hz and above.
pub const FAULT_SAMPLE_MAX_S: f64 = 0.0025;

/// One step of a plate's vertical force no foot can make ([`signal_faults`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SignalFault {
    /// The sample before the step.
    pub sample: usize,
    /// The step, N (positive: loading).
    pub step_n: f64,
    /// |step| over the plate's peak vertical force.
    pub share_of_peak: f64,
}

/// The steps of a plate's vertical force that no foot makes: from one sample to the next, more
/// than half the plate's peak (and at least 50 N), with the old level held over the 2.5 ms
/// before and the new one over the 2.5 ms after (within a quarter of the peak: a one-sample
/// spike that comes back is noise, not a step). Only at analog rates of 400 Hz and more (a
/// sample of 2.5 ms or less); below, a sample is long enough for a heel strike and nothing is
/// found.
///
/// Why half the peak: a foot loads a plate over tens of milliseconds. A runner's heel strike,
/// the fastest loading of gait, rises at about 100 body weights per second by the literature
/// (not measured here: the repository's run has its ground reactions at 60 Hz), 4 % of a
/// 2.5 BW peak per millisecond (10 % over a 2.5 ms sample); on the walks' loaded plates this
/// check keeps (10 trials of the gait corpus and walking2, 960–2000 Hz), the largest step from
/// one sample to the next is 10 % of the plate's peak
/// (`tests/c3d_cases.rs::kept_plates_step_at_most_a_tenth_of_their_peak_per_sample`). A plate whose force falls from its peak
/// to nothing within a sample and stays there (an amplifier reset, a saturated converter, lost
/// samples) measures no foot: its levels between the steps are unknowable. The rule was written
/// after seeing c3d.org's sample14, whose three plates do so mid-contact.
pub fn signal_faults(gr: &GroundReaction, up: DVec3) -> Vec<SignalFault> {
    if !(gr.rate_hz.is_finite() && gr.rate_hz * FAULT_SAMPLE_MAX_S >= 1.0 - 1e-9) {
        return Vec::new();
    }
    let v: Vec<f64> = gr.force_n.iter().map(|f| f.dot(up)).collect();
    let peak = v
        .iter()
        .filter(|x| x.is_finite())
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    let min_step = (0.5 * peak).max(50.0);
    // Samples in 2.5 ms (at least one); a rate so high that they outnumber the trial's finds
    // nothing (and cannot overflow the indices).
    let hold = (FAULT_SAMPLE_MAX_S * gr.rate_hz).floor().max(1.0);
    if hold >= v.len() as f64 {
        return Vec::new();
    }
    let hold = hold as usize;
    let mut out = Vec::new();
    let held = |level: f64, around: &[f64]| around.iter().all(|x| (x - level).abs() < 0.25 * peak);
    let mut i = hold;
    while i + 1 + hold < v.len() {
        let step = v[i + 1] - v[i];
        if step.abs() > min_step
            && held(v[i], &v[i - hold..i])
            && held(v[i + 1], &v[i + 2..=i + 1 + hold])
        {
            out.push(SignalFault {
                sample: i,
                step_n: step,
                share_of_peak: step.abs() / peak,
            });
            i += hold;
        }
        i += 1;
    }
    out
}

/// The samples where a plate carries nothing, and their vertical level: those within 5 N (or 3
/// noise deviations) of the plate's low level (its 5th percentile), when they are at least a
/// fifth of the trial and that level is under 100 N (no one weighs so little: a plate loaded at
/// a constant 600 N is a person standing still, as in a static trial). `None` when the plate's
/// unloaded level cannot be told.
fn unloaded_samples(gr: &GroundReaction, up: DVec3) -> Option<(Vec<usize>, f64)> {
    let v: Vec<f64> = gr.force_n.iter().map(|f| f.dot(up)).collect();
    let mut sorted: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if sorted.len() < 10 {
        return None;
    }
    sorted.sort_by(f64::total_cmp);
    let q = |p: f64| sorted[((sorted.len() - 1) as f64 * p).round() as usize];
    let low = q(0.05);
    if low.abs() >= 100.0 {
        return None;
    }
    let near: Vec<f64> = sorted
        .iter()
        .copied()
        .filter(|x| (x - low).abs() < 5.0)
        .collect();
    let mean = near.iter().sum::<f64>() / near.len().max(1) as f64;
    let sd =
        (near.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / near.len().max(1) as f64).sqrt();
    let band = (3.0 * sd).max(5.0);
    let unloaded: Vec<usize> = (0..v.len())
        .filter(|&i| (v[i] - low).abs() < band)
        .collect();
    (unloaded.len() * 5 >= v.len()).then(|| {
        let level = unloaded.iter().map(|&i| v[i]).sum::<f64>() / unloaded.len() as f64;
        (unloaded, level)
    })
}

/// Lab-frame ground reactions of every plate of a trial, at the analog rate, as the file gives
/// them (no checks: see [`checked_reactions`]).
pub fn reactions(trial: &Trial, opts: &ReadOptions) -> Vec<GroundReaction> {
    let Some(analog) = trial.analog.as_ref() else {
        return Vec::new();
    };
    let up = trial.vertical_axis.unit();
    trial
        .force_plates
        .iter()
        .enumerate()
        .map(|(k, plate)| {
            let spf = (analog.rate_hz / trial.point_rate_hz).round().max(1.0) as usize;
            let mut gr = plate_reaction(plate, analog, spf, up, opts);
            gr.name = format!("fp{}", k + 1);
            gr.first_time_s = trial.first_frame_time_s;
            gr
        })
        .collect()
}

fn baseline(plate: &ForcePlate, analog: &Analog, spf: usize, opts: &ReadOptions) -> Vec<f64> {
    let n = plate.channels.len();
    let mut out = vec![0.0; n];
    if !opts.baseline_correction {
        return out;
    }
    // ZERO is a range of point frames (1-based, inclusive); without it, the first 10 % of the
    // trial is taken as unloaded.
    let len = analog.len();
    let (a, b) = match plate.zero_frames {
        // Saturating: ZERO is not checked against the trial's length (floats can be huge).
        Some((a, b)) => (
            (a - 1).saturating_mul(spf).min(len),
            b.saturating_mul(spf).min(len),
        ),
        None => (0, (len / 10).max(1).min(len)),
    };
    if b <= a {
        return out;
    }
    for (j, o) in out.iter_mut().enumerate() {
        let ch = &analog.samples[plate.channels[j]][a..b];
        *o = ch.iter().sum::<f64>() / ch.len() as f64;
    }
    out
}

/// One plate's ground reaction on the subject, lab frame, every analog sample.
pub fn plate_reaction(
    plate: &ForcePlate,
    analog: &Analog,
    spf: usize,
    up: DVec3,
    opts: &ReadOptions,
) -> GroundReaction {
    let base = baseline(plate, analog, spf, opts);
    reaction_with(plate, analog, &base, up, opts)
}

/// [`plate_reaction`] with the channels' baseline given.
fn reaction_with(
    plate: &ForcePlate,
    analog: &Analog,
    base: &[f64],
    up: DVec3,
    opts: &ReadOptions,
) -> GroundReaction {
    let r = plate.lab_from_plate();
    let centre = plate.centre_m();
    let len = analog.len();
    let mut origin = plate.origin_m;
    if plate.plate_type != 3 && origin.z > 0.0 {
        origin = -origin;
    }
    let mut force_n = Vec::with_capacity(len);
    let mut cop_m = Vec::with_capacity(len);
    let mut free_moment_nm = Vec::with_capacity(len);
    let mut ch = [0.0f64; 8];
    for i in 0..len {
        for (j, &c) in plate.channels.iter().enumerate() {
            ch[j] = analog.samples[c][i] - base[j];
        }
        let (f, cop_p, tz) = match plate.plate_type {
            1 => {
                let f = DVec3::new(ch[0], ch[1], ch[2]);
                let cop = DVec3::new(ch[3], ch[4], 0.0) * plate.length_to_m;
                (f, cop, ch[5] * plate.moment_to_nm)
            }
            3 => {
                let (a, b, az0) = (plate.origin_m.x, plate.origin_m.y, plate.origin_m.z);
                let f = DVec3::new(ch[0] + ch[1], ch[2] + ch[3], ch[4] + ch[5] + ch[6] + ch[7]);
                let mut m = DVec3::new(
                    b * (ch[4] + ch[5] - ch[6] - ch[7]),
                    a * (ch[5] + ch[6] - ch[4] - ch[7]),
                    b * (ch[1] - ch[0]) + a * (ch[2] - ch[3]),
                );
                m += f.cross(DVec3::new(0.0, 0.0, az0));
                cop_and_free_moment(f, m)
            }
            _ => {
                let mut d = [ch[0], ch[1], ch[2], ch[3], ch[4], ch[5]];
                if let Some(cal) = &plate.cal_matrix {
                    let mut out = [0.0; 6];
                    for (o, row) in out.iter_mut().zip(cal.iter()) {
                        *o = row.iter().zip(d.iter()).map(|(a, b)| a * b).sum();
                    }
                    d = out;
                }
                let f = DVec3::new(d[0], d[1], d[2]);
                let m_o = DVec3::new(d[3], d[4], d[5]) * plate.moment_to_nm;
                let m_c = m_o + f.cross(origin);
                cop_and_free_moment(f, m_c)
            }
        };
        // Rotated to the lab, the channels give the reaction on the subject (as ezc3d, BTK and
        // OpenSim read them: vertical positive under load).
        let reaction = r * f;
        let vertical = reaction.dot(up);
        if vertical > opts.cop_threshold_n && cop_p.is_finite() {
            cop_m.push(r * cop_p + centre);
            free_moment_nm.push((r * DVec3::new(0.0, 0.0, tz)).dot(up));
        } else {
            cop_m.push(DVec3::NAN);
            free_moment_nm.push(f64::NAN);
        }
        force_n.push(reaction);
    }
    GroundReaction {
        name: String::new(),
        side: None,
        rate_hz: analog.rate_hz,
        first_time_s: 0.0,
        force_n,
        cop_m,
        free_moment_nm,
    }
}

/// COP (plate frame, relative to the surface centre) and free moment from the force and the
/// moment about the surface centre.
fn cop_and_free_moment(f: DVec3, m_c: DVec3) -> (DVec3, DVec3, f64) {
    let cop = DVec3::new(-m_c.y / f.z, m_c.x / f.z, 0.0);
    let tz = m_c.z + f.x * cop.y - f.y * cop.x;
    (f, cop, tz)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(rate_hz: f64, vertical_n: &[f64]) -> GroundReaction {
        GroundReaction {
            name: "fp1".into(),
            side: None,
            rate_hz,
            first_time_s: 0.0,
            force_n: vertical_n
                .iter()
                .map(|&z| DVec3::new(0.0, 0.0, z))
                .collect(),
            cop_m: vec![DVec3::NAN; vertical_n.len()],
            free_moment_nm: vec![f64::NAN; vertical_n.len()],
        }
    }

    /// A step held on both sides is a fault at 400 Hz and more, not below; a one-sample spike is
    /// not; rates that are not numbers, or so high that 2.5 ms outnumbers the samples, find
    /// nothing (and do not overflow).
    #[test]
    fn steps_are_faults_spikes_and_slow_rates_are_not() {
        let mut step = vec![600.0; 20];
        step[10..].fill(0.0);
        let up = DVec3::Z;
        let found = signal_faults(&series(1000.0, &step), up);
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].sample, 9);
        assert!((found[0].step_n + 600.0).abs() < 1e-9);
        assert!(signal_faults(&series(200.0, &step), up).is_empty());
        let mut spike = vec![600.0; 20];
        spike[10] = 0.0;
        assert!(signal_faults(&series(1000.0, &spike), up).is_empty());
        for rate in [f64::NAN, f64::INFINITY, 1e300, 1e7] {
            assert!(signal_faults(&series(rate, &step), up).is_empty(), "{rate}");
        }
    }
}
