//! Signal conditioning for marker trajectories: zero-lag Butterworth
//! low-pass filtering, gap filling and finite-difference derivatives.
//!
//! All functions take uniformly sampled data (`rate_hz` samples per second,
//! or `dt_s` seconds between samples). None of them panics on user input:
//! invalid arguments are reported as [`SignalError`], whose messages say
//! which function complained, what was wrong and where (sample index, value).
//!
//! # 1. Zero-lag Butterworth low-pass ([`LowPass`])
//!
//! Biomechanics convention (Winter 2009, *Biomechanics and Motor Control of
//! Human Movement*, 4th ed., Wiley, ch. 3 "Kinematics", on digital
//! filtering of kinematic data): a "4th-order zero-lag Butterworth" is a 2nd-order Butterworth
//! run forward and then backward over the data. The backward pass cancels
//! the phase lag of the forward pass, so the combined filter has zero phase
//! and an amplitude response equal to the *square* of the single-pass
//! magnitude. [`LowPass::new`] therefore takes the order of the final
//! zero-lag filter, which must be even; the single-pass order is
//! `n = order / 2`.
//!
//! **Design.** The single-pass filter is an analog Butterworth prototype
//! mapped to the z-plane by the bilinear transform with pre-warping, and is
//! stored as cascaded second-order sections (biquads, plus one first-order
//! section when `n` is odd) rather than one high-order polynomial, which is
//! numerically fragile at low normalised cut-offs. With the warped frequency
//! `W(f) = tan(pi f / rate_hz)` the bilinear-transformed Butterworth has the
//! exact digital magnitude
//!
//! ```text
//! |H(f)|^2 = 1 / (1 + (W(f) / W_d)^(2n))
//! ```
//!
//! where `W_d = W(f_d)` belongs to the single-pass design cut-off `f_d`.
//!
//! **Winter's cut-off correction.** Two passes give `|H(f)|^4` (power) or
//! `|H(f)|^2` (amplitude), so a single pass designed at the requested cut-off
//! `f_c` would be at -6 dB there, not -3 dB. Requiring the two-pass power
//! gain to be 1/2 at `f_c`:
//!
//! ```text
//! |H(f_c)|^4 = 1/2  <=>  1 + (W(f_c)/W_d)^(2n) = 2^(1/2)
//!                   <=>  W_d = W(f_c) / C,   C = (2^(1/2) - 1)^(1/(2n))
//! ```
//!
//! (Winter's `C = (2^(1/passes) - 1)^(1/(2n))` with 2 passes; for the
//! common `n = 2`, `C = 0.802`.) The correction is applied to the
//! *pre-warped* frequency, exactly as in Winter's recursive-filter
//! formulae (`omega_c = tan(pi f_c / f_s) / C`), which makes the two-pass
//! response exactly -3 dB at `f_c` at any cut-off. The equivalent single-pass
//! cut-off in hertz, reported by [`LowPass::design_cutoff_hz`] and the
//! value to pass to `scipy.signal.butter(n, f_d, fs=rate_hz)`, is
//!
//! ```text
//! f_d = rate_hz / pi * atan(tan(pi f_c / rate_hz) / C)
//! ```
//!
//! For `f_c << rate_hz` this is `f_c / C`; the plain-hertz `f_c / C` is
//! only that approximation (and could exceed the Nyquist frequency), while
//! the warped form always stays below Nyquist for `f_c` below Nyquist. The
//! "corrected cut-off at/above Nyquist" error is therefore only reachable
//! through floating-point rounding (a cut-off within one ulp of Nyquist at
//! some rates). As a further guard the finished design is checked for unit
//! DC gain, poles strictly inside the unit circle and -3 dB at the cut-off;
//! a cut-off within rounding distance of 0 Hz or Nyquist fails that and is
//! refused rather than producing a marginally stable filter.
//!
//! **Edges** ([`LowPass::filtfilt`]) follow `scipy.signal.filtfilt` /
//! `sosfiltfilt` defaults (method "pad", `padtype="odd"`): the signal is
//! extended at each end by `padlen = 3 * (n + 1)` samples (3 times the number
//! of coefficients of the single-pass filter) by odd (point) reflection,
//! `2 x[0] - x[k]`, each pass starts from the steady state of every section
//! for a constant input equal to the first sample it sees (scipy's
//! `lfilter_zi`/`sosfilt_zi`), and the padding is cut off afterwards. A
//! constant or slowly varying signal therefore starts without a transient
//! and the ends do not ring. scipy requires `len > padlen`; here, for
//! shorter signals the largest possible pad, `len - 1`, is used (identical to
//! scipy with an explicit `padlen=len-1`), and signals shorter than
//! `n + 2` samples (so that the pad covers at least the `n + 1` filter
//! coefficients; e.g. 4 samples for zero-lag order 4) are refused. The
//! initial-state idea is from Gustafsson, F. (1996) "Determining the initial
//! states in forward-backward filtering", IEEE Trans. Signal Processing
//! 44(4):988-992, which scipy's `filtfilt` cites; scipy's simpler
//! steady-state variant is what is implemented (and matched in the tests to
//! ~1e-12).
//!
//! Non-finite samples are refused with the index of the first one: fill gaps
//! with [`fill_gaps`] first.
//!
//! # 2. Gap filling ([`fill_gaps`], [`longest_gap`])
//!
//! Marker dropouts are NaN runs. A run of at most `max_gap` samples with
//! valid samples on both sides is filled by a *local natural cubic spline*
//! through up to [`SPLINE_KNOTS_PER_SIDE`] (10) valid samples on each side of
//! the gap. Knots are only originally valid samples, so fills never depend on
//! other fills or on processing order; the knot search skips over other
//! fillable gaps but stops at gaps that are not filled (too long, or touching
//! the start/end of the signal) and at the signal ends. Local instead of
//! global: the cost is O(len), a distant artefact cannot influence the fill,
//! and for uniform knots the error of the natural (zero-curvature) end
//! conditions decays by a factor of about 2 - sqrt(3) = 0.27 per knot, so with
//! 10 knots per side it is attenuated about 10^-6-fold at the gap. Gaps longer
//! than `max_gap` or touching either end are left NaN (no extrapolation); use
//! [`longest_gap`] to find and report them.
//!
//! # 3. Derivatives ([`derivative_into`], [`second_derivative_into`])
//!
//! Second-order accurate finite differences (Winter 2009, ch. 3, on
//! calculating velocities and accelerations, for the central differences;
//! the one-sided end formulae are the standard 3- and 4-point second-order
//! ones):
//!
//! ```text
//! x'  : (x[i+1] - x[i-1]) / (2 dt)               error  dt^2/6  x'''
//!       ends: (-3x[0] + 4x[1] - x[2]) / (2 dt)   error -dt^2/3  x'''
//!             (3x[N-1] - 4x[N-2] + x[N-3]) / (2 dt)
//! x'' : (x[i+1] - 2x[i] + x[i-1]) / dt^2          error  dt^2/12 x''''
//!       ends: (2x[0] - 5x[1] + 4x[2] - x[3]) / dt^2  error -11 dt^2/12 x''''
//!             (2x[N-1] - 5x[N-2] + 4x[N-3] - x[N-4]) / dt^2
//! ```
//!
//! Differentiation amplifies noise (by `2 pi f` per derivative): filter
//! first.

use std::f64::consts::{PI, SQRT_2};

use glam::DVec3;
use thiserror::Error;

/// Largest zero-lag order accepted by [`LowPass::new`] (a single-pass order
/// of 32). Far beyond anything used in biomechanics; the cap only keeps
/// absurd requests from allocating without bound.
pub const MAX_ORDER: usize = 64;

/// Number of valid samples used on each side of a gap by [`fill_gaps`].
pub const SPLINE_KNOTS_PER_SIDE: usize = 10;

/// Errors of this module. Every message names the function or parameter,
/// the offending value and, for samples, the index.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SignalError {
    /// Zero-lag order zero, odd, or above [`MAX_ORDER`].
    #[error(
        "low-pass filter order {order} is invalid: the zero-lag order must be even, \
         between 2 and {max} (it is twice the order of the single-pass Butterworth \
         run forward and backward)",
        max = MAX_ORDER
    )]
    InvalidOrder { order: usize },

    /// Sampling rate not finite or not positive.
    #[error("sampling rate {rate_hz} Hz is invalid: it must be finite and > 0")]
    InvalidRate { rate_hz: f64 },

    /// Cut-off not finite or not positive.
    #[error("low-pass cut-off {cutoff_hz} Hz is invalid: it must be finite and > 0")]
    InvalidCutoff { cutoff_hz: f64 },

    /// Requested cut-off at or above the Nyquist frequency.
    #[error(
        "low-pass cut-off {cutoff_hz} Hz is at or above the Nyquist frequency \
         {nyquist_hz} Hz of the sampling rate {rate_hz} Hz; choose a cut-off below \
         {nyquist_hz} Hz"
    )]
    CutoffAtOrAboveNyquist {
        cutoff_hz: f64,
        rate_hz: f64,
        nyquist_hz: f64,
    },

    /// Winter-corrected single-pass cut-off at or above Nyquist.
    #[error(
        "low-pass cut-off {cutoff_hz} Hz needs a corrected single-pass cut-off of \
         {corrected_hz} Hz, which is at or above the Nyquist frequency {nyquist_hz} Hz \
         of the sampling rate {rate_hz} Hz; choose a lower cut-off"
    )]
    CorrectedCutoffAtOrAboveNyquist {
        cutoff_hz: f64,
        corrected_hz: f64,
        rate_hz: f64,
        nyquist_hz: f64,
    },

    /// The design is not usable in double precision: the cut-off is within
    /// rounding distance of 0 Hz or of Nyquist for this rate.
    #[error(
        "low-pass cut-off {cutoff_hz} Hz at sampling rate {rate_hz} Hz (corrected \
         single-pass cut-off {corrected_hz} Hz, Nyquist frequency {nyquist_hz} Hz) cannot \
         be designed in double precision: {reason}; choose a cut-off further from 0 Hz \
         and from the Nyquist frequency"
    )]
    DegenerateDesign {
        cutoff_hz: f64,
        rate_hz: f64,
        corrected_hz: f64,
        nyquist_hz: f64,
        reason: &'static str,
    },

    /// Input contains NaN or an infinity where that is not allowed.
    #[error(
        "{context}: sample {index} is {value}; the input must be finite \
         (fill gaps with fill_gaps first and refuse what cannot be filled)"
    )]
    NonFiniteSample {
        context: &'static str,
        index: usize,
        value: f64,
    },

    /// Infinity passed to [`fill_gaps`] (only NaN marks a gap).
    #[error("fill_gaps: sample {index} is {value}; gaps must be marked with NaN, not infinity")]
    InfiniteSample { index: usize, value: f64 },

    /// Signal too short for the filter.
    #[error(
        "filtfilt: signal has {len} samples but the zero-lag order-{order} low-pass \
         needs at least {min_len}"
    )]
    FilterSignalTooShort {
        len: usize,
        min_len: usize,
        order: usize,
    },

    /// Signal too short for a finite-difference formula.
    #[error("{context}: signal has {len} samples but needs at least {min_len}")]
    SignalTooShort {
        context: &'static str,
        len: usize,
        min_len: usize,
    },

    /// Output buffer length differs from the input length.
    #[error("{context}: output has {output_len} samples but the input has {input_len}")]
    LengthMismatch {
        context: &'static str,
        input_len: usize,
        output_len: usize,
    },

    /// Sampling interval not finite or not positive.
    #[error("{context}: time step dt_s = {dt_s} s is invalid: it must be finite and > 0")]
    InvalidTimeStep { context: &'static str, dt_s: f64 },
}

/// One second-order section in direct form II transposed, `a0 = 1`.
/// A first-order section has `b2 = a2 = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Section {
    b: [f64; 3],
    a1: f64,
    a2: f64,
}

impl Section {
    /// Gain at 0 Hz computed from the stored coefficients.
    fn dc_gain(&self) -> f64 {
        (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a1 + self.a2)
    }

    /// State `[z1, z2]` that makes the section output its steady state for a
    /// constant unit input (scipy's `lfilter_zi` for this section).
    fn unit_steady_state(&self) -> [f64; 2] {
        let g = self.dc_gain();
        [g - self.b[0], self.b[2] - self.a2 * g]
    }

    /// |H(e^{j omega})|^2 of this section, omega in rad/sample.
    fn power_gain(&self, omega: f64) -> f64 {
        let (s1, c1) = omega.sin_cos();
        let (s2, c2) = (2.0 * omega).sin_cos();
        let nr = self.b[0] + self.b[1] * c1 + self.b[2] * c2;
        let ni = -(self.b[1] * s1 + self.b[2] * s2);
        let dr = 1.0 + self.a1 * c1 + self.a2 * c2;
        let di = -(self.a1 * s1 + self.a2 * s2);
        (nr * nr + ni * ni) / (dr * dr + di * di)
    }

    /// Filters `buf` in place, front to back or back to front, starting from
    /// the steady state `zi_unit * buf[first]`.
    fn run(&self, buf: &mut [f64], zi_unit: [f64; 2], backward: bool) {
        let first = if backward { buf.last() } else { buf.first() };
        let Some(&x0) = first else { return };
        let [b0, b1, b2] = self.b;
        let (a1, a2) = (self.a1, self.a2);
        let (mut z1, mut z2) = (zi_unit[0] * x0, zi_unit[1] * x0);
        let mut step = |v: &mut f64| {
            let x = *v;
            let y = b0 * x + z1;
            z1 = b1 * x - a1 * y + z2;
            z2 = b2 * x - a2 * y;
            *v = y;
        };
        if backward {
            buf.iter_mut().rev().for_each(&mut step);
        } else {
            buf.iter_mut().for_each(&mut step);
        }
    }
}

/// Zero-lag (forward-backward) Butterworth low-pass filter with Winter's
/// cut-off correction; see the module documentation for the design.
#[derive(Debug, Clone, PartialEq)]
pub struct LowPass {
    order: usize,
    cutoff_hz: f64,
    rate_hz: f64,
    design_cutoff_hz: f64,
    sections: Vec<Section>,
    /// Per-section steady state for a unit input to the whole cascade
    /// (scipy's `sosfilt_zi`): section k's unit state times the DC gain of
    /// sections 0..k.
    zi_unit: Vec<[f64; 2]>,
}

impl LowPass {
    /// Designs a zero-lag low-pass of even `order` (>= 2, the order of the
    /// forward-backward filter; single-pass order `order / 2`) that is -3 dB
    /// (amplitude 1/sqrt(2)) at `cutoff_hz` for data sampled at `rate_hz`.
    ///
    /// Errors: order zero, odd or above [`MAX_ORDER`]; rate or cut-off not
    /// finite and positive; cut-off at or above Nyquist (`rate_hz / 2`);
    /// corrected single-pass cut-off at or above Nyquist; a cut-off within
    /// rounding distance of 0 Hz or Nyquist, where the double-precision
    /// design would lose unit DC gain, stability or its -3 dB point
    /// ([`SignalError::DegenerateDesign`]; e.g. 1e-200 Hz, or the largest
    /// `f64` below 50 Hz at 100 Hz).
    pub fn new(order: usize, cutoff_hz: f64, rate_hz: f64) -> Result<LowPass, SignalError> {
        if order == 0 || !order.is_multiple_of(2) || order > MAX_ORDER {
            return Err(SignalError::InvalidOrder { order });
        }
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(SignalError::InvalidRate { rate_hz });
        }
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) {
            return Err(SignalError::InvalidCutoff { cutoff_hz });
        }
        let nyquist_hz = rate_hz / 2.0;
        if cutoff_hz >= nyquist_hz {
            return Err(SignalError::CutoffAtOrAboveNyquist {
                cutoff_hz,
                rate_hz,
                nyquist_hz,
            });
        }
        let n = order / 2;
        let correction = (SQRT_2 - 1.0).powf(1.0 / (2.0 * n as f64));
        let w = (PI * cutoff_hz / rate_hz).tan() / correction;
        let design_cutoff_hz = rate_hz / PI * w.atan();
        if !(w.is_finite() && design_cutoff_hz < nyquist_hz) {
            return Err(SignalError::CorrectedCutoffAtOrAboveNyquist {
                cutoff_hz,
                corrected_hz: design_cutoff_hz,
                rate_hz,
                nyquist_hz,
            });
        }

        // Bilinear transform s = (1 - z^-1) / (1 + z^-1) of the prototype
        // scaled to the pre-warped cut-off w.
        let w2 = w * w;
        let mut sections = Vec::with_capacity(n.div_ceil(2));
        for k in 0..n / 2 {
            // Pole pair s^2 + 2 zeta w s + w^2, 2 zeta = 2 sin(pi (2k+1) / (2n)).
            let two_zeta = 2.0 * (PI * (2 * k + 1) as f64 / (2 * n) as f64).sin();
            let a0 = 1.0 + two_zeta * w + w2;
            let g = w2 / a0;
            sections.push(Section {
                b: [g, 2.0 * g, g],
                a1: 2.0 * (w2 - 1.0) / a0,
                a2: (1.0 - two_zeta * w + w2) / a0,
            });
        }
        if n % 2 == 1 {
            // Real pole s + w.
            let g = w / (1.0 + w);
            sections.push(Section {
                b: [g, g, 0.0],
                a1: (w - 1.0) / (1.0 + w),
                a2: 0.0,
            });
        }

        let mut zi_unit = Vec::with_capacity(sections.len());
        let mut dc_gain = 1.0;
        for s in &sections {
            let [z1, z2] = s.unit_steady_state();
            zi_unit.push([z1 * dc_gain, z2 * dc_gain]);
            dc_gain *= s.dc_gain();
        }
        let degenerate = |reason| SignalError::DegenerateDesign {
            cutoff_hz,
            rate_hz,
            corrected_hz: design_cutoff_hz,
            nyquist_hz,
            reason,
        };
        if !(zi_unit.iter().flatten().all(|z| z.is_finite()) && (dc_gain - 1.0).abs() <= 1e-6) {
            return Err(degenerate("its gain at 0 Hz would not be 1"));
        }
        // Jury stability conditions, strict.
        if !sections
            .iter()
            .all(|s| s.a2.abs() < 1.0 && s.a1.abs() < 1.0 + s.a2)
        {
            return Err(degenerate("a pole would lie on or outside the unit circle"));
        }
        let lp = LowPass {
            order,
            cutoff_hz,
            rate_hz,
            design_cutoff_hz,
            sections,
            zi_unit,
        };
        let g = lp.amplitude_gain(cutoff_hz);
        let db3_error = (g * g - 0.5).abs();
        if db3_error.is_nan() || db3_error > 1e-6 {
            return Err(degenerate("its response at the cut-off would not be -3 dB"));
        }
        Ok(lp)
    }

    /// Zero-lag order (even).
    pub fn order(&self) -> usize {
        self.order
    }

    /// Requested -3 dB cut-off of the zero-lag filter.
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// Sampling rate.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Winter-corrected cut-off of each single pass (what
    /// `scipy.signal.butter(order / 2, f_d, fs=rate_hz)` needs as `Wn`).
    pub fn design_cutoff_hz(&self) -> f64 {
        self.design_cutoff_hz
    }

    /// Default edge pad of scipy: 3 times the number of single-pass
    /// coefficients, `3 * (order / 2 + 1)`.
    pub fn default_padlen(&self) -> usize {
        3 * (self.order / 2 + 1)
    }

    /// Shortest signal [`filtfilt`](Self::filtfilt) accepts: `order / 2 + 2`.
    pub fn min_len(&self) -> usize {
        self.order / 2 + 2
    }

    /// Pad used for a signal of `len` samples: the
    /// [default](Self::default_padlen) when `len` exceeds it (as scipy
    /// requires), else the largest possible, `len - 1`. Errors below
    /// [`min_len`](Self::min_len).
    pub fn padlen(&self, len: usize) -> Result<usize, SignalError> {
        if len < self.min_len() {
            return Err(SignalError::FilterSignalTooShort {
                len,
                min_len: self.min_len(),
                order: self.order,
            });
        }
        Ok(self.default_padlen().min(len - 1))
    }

    /// Amplitude gain of the zero-lag filter at `freq_hz`, i.e. the squared
    /// single-pass magnitude |H(f)|^2, evaluated from the actual section
    /// coefficients. 1 at 0 Hz, 1/sqrt(2) at the cut-off.
    pub fn amplitude_gain(&self, freq_hz: f64) -> f64 {
        let omega = 2.0 * PI * freq_hz / self.rate_hz;
        self.sections.iter().map(|s| s.power_gain(omega)).product()
    }

    /// Filters `x` forward and backward with scipy-style odd-extension edges
    /// and returns a new vector. See [`filtfilt_into`](Self::filtfilt_into).
    pub fn filtfilt(&self, x: &[f64]) -> Result<Vec<f64>, SignalError> {
        let mut out = vec![0.0; x.len()];
        let mut scratch = Vec::new();
        self.filtfilt_into(x, &mut out, &mut scratch)?;
        Ok(out)
    }

    /// Like [`filtfilt`](Self::filtfilt) but writes into `out` (same length as
    /// `x`) and uses `scratch` for the padded signal. `scratch` is cleared and
    /// refilled with `x.len() + 2 * padlen` values; it allocates only when its
    /// capacity is too small, so reusing it makes repeated calls
    /// allocation-free.
    ///
    /// Errors: `out.len() != x.len()`; fewer than [`min_len`](Self::min_len)
    /// samples; a non-finite sample (the first one's index is reported).
    pub fn filtfilt_into(
        &self,
        x: &[f64],
        out: &mut [f64],
        scratch: &mut Vec<f64>,
    ) -> Result<(), SignalError> {
        const CONTEXT: &str = "filtfilt";
        if out.len() != x.len() {
            return Err(SignalError::LengthMismatch {
                context: CONTEXT,
                input_len: x.len(),
                output_len: out.len(),
            });
        }
        check_finite(CONTEXT, x)?;
        let pad = self.padlen(x.len())?;
        let len = x.len();
        let (first, last) = (x[0], x[len - 1]);

        // Odd extension: x[pad], ..., x[1] mirrored about x[0], the signal,
        // then x[len-2], ..., x[len-1-pad] mirrored about x[len-1].
        scratch.clear();
        scratch.reserve(len + 2 * pad);
        scratch.extend(x[1..=pad].iter().rev().map(|&v| 2.0 * first - v));
        scratch.extend_from_slice(x);
        scratch.extend(
            x[len - 1 - pad..len - 1]
                .iter()
                .rev()
                .map(|&v| 2.0 * last - v),
        );

        self.forward(scratch);
        for (s, &zi) in self.sections.iter().zip(&self.zi_unit) {
            s.run(scratch, zi, true);
        }
        out.copy_from_slice(&scratch[pad..pad + len]);
        Ok(())
    }

    /// One causal pass over `buf` in place (steady-state start).
    fn forward(&self, buf: &mut [f64]) {
        for (s, &zi) in self.sections.iter().zip(&self.zi_unit) {
            s.run(buf, zi, false);
        }
    }
}

fn check_finite(context: &'static str, x: &[f64]) -> Result<(), SignalError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SignalError::NonFiniteSample {
            context,
            index,
            value: x[index],
        }),
        None => Ok(()),
    }
}

/// The `p` quantile (0–1) of the finite values, selected, not sorted (NaN without one).
pub fn percentile(mut v: Vec<f64>, p: f64) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    let k = ((v.len() - 1) as f64 * p).round() as usize;
    *v.select_nth_unstable_by(k, f64::total_cmp).1
}

/// Longest run of NaN samples as `(start, len)`; the first one if several are
/// equally long; `None` if there is no NaN.
pub fn longest_gap(x: &[f64]) -> Option<(usize, usize)> {
    let mut best: Option<(usize, usize)> = None;
    for (start, len) in nan_runs(x) {
        if best.is_none_or(|(_, l)| len > l) {
            best = Some((start, len));
        }
    }
    best
}

/// Iterator over the NaN runs of `x` as `(start, len)`.
fn nan_runs(x: &[f64]) -> impl Iterator<Item = (usize, usize)> + '_ {
    let mut i = 0;
    std::iter::from_fn(move || {
        while i < x.len() && !x[i].is_nan() {
            i += 1;
        }
        if i >= x.len() {
            return None;
        }
        let start = i;
        while i < x.len() && x[i].is_nan() {
            i += 1;
        }
        Some((start, i - start))
    })
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Valid,
    /// In a gap that will be filled.
    Fill,
    /// In a gap that stays NaN (too long or touching an end).
    Barrier,
}

/// Fills NaN gaps of at most `max_gap` samples that have valid samples on
/// both sides, in place, with a local natural cubic spline through up to
/// [`SPLINE_KNOTS_PER_SIDE`] originally valid samples on each side (see the
/// module documentation). Longer gaps and gaps touching the start or end stay
/// NaN; check with [`longest_gap`] afterwards if they must be refused.
///
/// Returns one flag per sample, `true` exactly where a value was filled.
/// Errors: an infinite sample (only NaN marks a gap).
pub fn fill_gaps(x: &mut [f64], max_gap: usize) -> Result<Vec<bool>, SignalError> {
    if let Some(index) = x.iter().position(|v| v.is_infinite()) {
        return Err(SignalError::InfiniteSample {
            index,
            value: x[index],
        });
    }
    let len = x.len();
    let mut kind: Vec<Kind> = x
        .iter()
        .map(|v| {
            if v.is_nan() {
                Kind::Barrier
            } else {
                Kind::Valid
            }
        })
        .collect();
    let gaps: Vec<(usize, usize)> = nan_runs(x)
        .filter(|&(start, n)| start > 0 && start + n < len && n <= max_gap)
        .collect();
    for &(start, n) in &gaps {
        kind[start..start + n].fill(Kind::Fill);
    }

    let mut filled = vec![false; len];
    let mut t = [0.0; 2 * SPLINE_KNOTS_PER_SIDE];
    let mut y = [0.0; 2 * SPLINE_KNOTS_PER_SIDE];
    for &(start, n) in &gaps {
        // Knots left of the gap, nearest first, then reversed into order.
        let mut m = 0;
        let mut i = start;
        while i > 0 && m < SPLINE_KNOTS_PER_SIDE {
            i -= 1;
            match kind[i] {
                Kind::Valid => {
                    t[m] = i as f64;
                    y[m] = x[i];
                    m += 1;
                }
                Kind::Fill => {}
                Kind::Barrier => break,
            }
        }
        t[..m].reverse();
        y[..m].reverse();
        let left = m;
        let mut i = start + n;
        while i < len && m < left + SPLINE_KNOTS_PER_SIDE {
            match kind[i] {
                Kind::Valid => {
                    t[m] = i as f64;
                    y[m] = x[i];
                    m += 1;
                }
                Kind::Fill => {}
                Kind::Barrier => break,
            }
            i += 1;
        }
        // The gap has a valid neighbour on each side, so left >= 1 and m > left.
        let spline = NaturalSpline::new(&t[..m], &y[..m]);
        for j in start..start + n {
            x[j] = spline.eval_in(left - 1, j as f64);
            filled[j] = true;
        }
    }
    Ok(filled)
}

/// Natural cubic spline through at most `2 * SPLINE_KNOTS_PER_SIDE` knots,
/// on the stack.
struct NaturalSpline<'a> {
    t: &'a [f64],
    y: &'a [f64],
    /// Second derivatives at the knots (zero at both ends).
    m: [f64; 2 * SPLINE_KNOTS_PER_SIDE],
}

impl<'a> NaturalSpline<'a> {
    /// `t` strictly increasing, `t.len() == y.len()`, 2 to 20 knots.
    fn new(t: &'a [f64], y: &'a [f64]) -> Self {
        let k = t.len();
        let mut m = [0.0; 2 * SPLINE_KNOTS_PER_SIDE];
        if k >= 3 {
            // Tridiagonal system for m[1..k-1] (Thomas algorithm):
            // h[i-1] m[i-1] + 2 (h[i-1] + h[i]) m[i] + h[i] m[i+1]
            //   = 6 ((y[i+1]-y[i]) / h[i] - (y[i]-y[i-1]) / h[i-1]).
            let mut c = [0.0; 2 * SPLINE_KNOTS_PER_SIDE];
            let mut d = [0.0; 2 * SPLINE_KNOTS_PER_SIDE];
            for i in 1..k - 1 {
                let h0 = t[i] - t[i - 1];
                let h1 = t[i + 1] - t[i];
                let rhs = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
                let diag = 2.0 * (h0 + h1) - h0 * c[i - 1];
                c[i] = h1 / diag;
                d[i] = (rhs - h0 * d[i - 1]) / diag;
            }
            for i in (1..k - 1).rev() {
                m[i] = d[i] - c[i] * m[i + 1];
            }
        }
        NaturalSpline { t, y, m }
    }

    /// Value at `s` in the interval `[t[j], t[j+1]]`.
    fn eval_in(&self, j: usize, s: f64) -> f64 {
        let (t0, t1) = (self.t[j], self.t[j + 1]);
        let (m0, m1) = (self.m[j], self.m[j + 1]);
        let h = t1 - t0;
        let (a, b) = (t1 - s, s - t0);
        (m0 * a * a * a + m1 * b * b * b) / (6.0 * h)
            + (self.y[j] / h - m0 * h / 6.0) * a
            + (self.y[j + 1] / h - m1 * h / 6.0) * b
    }
}

fn check_derivative_args(
    context: &'static str,
    x: &[f64],
    dt_s: f64,
    out: &[f64],
    min_len: usize,
) -> Result<(), SignalError> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(SignalError::InvalidTimeStep { context, dt_s });
    }
    if out.len() != x.len() {
        return Err(SignalError::LengthMismatch {
            context,
            input_len: x.len(),
            output_len: out.len(),
        });
    }
    if x.len() < min_len {
        return Err(SignalError::SignalTooShort {
            context,
            len: x.len(),
            min_len,
        });
    }
    check_finite(context, x)
}

/// First derivative of `x` (sampled every `dt_s` seconds) into `out`:
/// central differences inside, 3-point one-sided differences at both ends,
/// all second-order accurate. Units: units of `x` per second.
///
/// Errors: `dt_s` not finite and positive, `out.len() != x.len()`, fewer than
/// 3 samples, a non-finite sample.
pub fn derivative_into(x: &[f64], dt_s: f64, out: &mut [f64]) -> Result<(), SignalError> {
    check_derivative_args("derivative_into", x, dt_s, out, 3)?;
    let n = x.len();
    let inv = 1.0 / (2.0 * dt_s);
    for (o, w) in out[1..n - 1].iter_mut().zip(x.windows(3)) {
        *o = (w[2] - w[0]) * inv;
    }
    out[0] = (-3.0 * x[0] + 4.0 * x[1] - x[2]) * inv;
    out[n - 1] = (3.0 * x[n - 1] - 4.0 * x[n - 2] + x[n - 3]) * inv;
    Ok(())
}

/// Second derivative of `x` (sampled every `dt_s` seconds) into `out`:
/// central 3-point differences inside, 4-point one-sided differences at both
/// ends, all second-order accurate. Units: units of `x` per second squared.
///
/// Errors: `dt_s` not finite and positive, `out.len() != x.len()`, fewer than
/// 4 samples, a non-finite sample.
pub fn second_derivative_into(x: &[f64], dt_s: f64, out: &mut [f64]) -> Result<(), SignalError> {
    check_derivative_args("second_derivative_into", x, dt_s, out, 4)?;
    let n = x.len();
    let inv = 1.0 / (dt_s * dt_s);
    for (o, w) in out[1..n - 1].iter_mut().zip(x.windows(3)) {
        *o = (w[2] - 2.0 * w[1] + w[0]) * inv;
    }
    out[0] = (2.0 * x[0] - 5.0 * x[1] + 4.0 * x[2] - x[3]) * inv;
    out[n - 1] = (2.0 * x[n - 1] - 5.0 * x[n - 2] + 4.0 * x[n - 3] - x[n - 4]) * inv;
    Ok(())
}

/// The runs of indices `0..n` where `mask` holds, as half-open ranges in order (the frames a
/// marker is seen, a plate is loaded, a foot is planted).
pub fn runs(n: usize, mask: impl Fn(usize) -> bool) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        if !mask(i) {
            i += 1;
            continue;
        }
        let a = i;
        while i < n && mask(i) {
            i += 1;
        }
        out.push(a..i);
    }
    out
}

/// Low-pass filters each coordinate of a trajectory over every run of finite samples long
/// enough for the filter; shorter runs and gaps are left as they are.
pub fn filter_trajectory(t: &mut [DVec3], lp: &LowPass) -> Result<(), SignalError> {
    let mut buf = Vec::new();
    let mut out = Vec::new();
    let mut scratch = Vec::new();
    for r in runs(t.len(), |i| t[i].is_finite()) {
        let run = &mut t[r];
        if run.len() < lp.min_len() {
            continue;
        }
        for k in 0..3 {
            buf.clear();
            buf.extend(run.iter().map(|p| p[k]));
            out.resize(buf.len(), 0.0);
            lp.filtfilt_into(&buf, &mut out, &mut scratch)?;
            for (p, v) in run.iter_mut().zip(&out) {
                p[k] = *v;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
        assert!(
            (got - want).abs() <= tol,
            "{what}: got {got:.17e}, want {want:.17e}, |diff| {:.3e} > {tol:.1e}",
            (got - want).abs()
        );
    }

    // ---------------------------------------------------------------- filter

    /// Test signal shared with tools/scipy_reference.py: sines at 1.3, 7 and
    /// 23 Hz plus a unit step at sample 120, 200 samples at 100 Hz.
    fn reference_signal() -> Vec<f64> {
        (0..200)
            .map(|i| {
                let t = i as f64 / 100.0;
                (2.0 * PI * 1.3 * t).sin()
                    + 0.5 * (2.0 * PI * 7.0 * t + 0.3).sin()
                    + 0.2 * (2.0 * PI * 23.0 * t).sin()
                    + if i >= 120 { 1.0 } else { 0.0 }
            })
            .collect()
    }

    // Reference values from scipy 1.17.1 / numpy 2.4.6. The script is also
    // saved as tools/scipy_reference.py in the scratch crate:
    //
    // import numpy as np
    // from scipy import signal
    // fs = 100.0
    // fc = 6.0
    // i = np.arange(200)
    // t = i / fs
    // x = (np.sin(2*np.pi*1.3*t) + 0.5*np.sin(2*np.pi*7.0*t + 0.3)
    //      + 0.2*np.sin(2*np.pi*23.0*t) + np.where(i >= 120, 1.0, 0.0))
    // def wn_corrected(order_zero_lag):
    //     n = order_zero_lag // 2                      # single-pass order
    //     C = (np.sqrt(2.0) - 1.0) ** (1.0 / (2*n))    # Winter's correction, 2 passes
    //     return fs/np.pi * np.arctan(np.tan(np.pi*fc/fs) / C)
    // idx = [0, 1, 2, 50, 99, 119, 120, 121, 150, 197, 198, 199]
    // b, a = signal.butter(2, wn_corrected(4), fs=fs)        # zero-lag order 4
    // print(repr(float(wn_corrected(4))), b.tolist(), a.tolist())
    // y4 = signal.filtfilt(b, a, x)                          # scipy defaults
    // print([(k, repr(float(y4[k]))) for k in idx])
    // sos6 = signal.butter(3, wn_corrected(6), fs=fs, output='sos')
    // print(repr(float(wn_corrected(6))))
    // y6 = signal.sosfiltfilt(sos6, x)                       # zero-lag order 6
    // print([(k, repr(float(y6[k]))) for k in idx])
    // sos8 = signal.butter(4, wn_corrected(8), fs=fs, output='sos')
    // y8 = signal.sosfiltfilt(sos8, x)                       # zero-lag order 8
    // print([(k, repr(float(y8[k]))) for k in idx])
    // ys = signal.filtfilt(b, a, x[:8], padlen=7)            # short signal
    // print([repr(float(v)) for v in ys])
    const REF_IDX: [usize; 12] = [0, 1, 2, 50, 99, 119, 120, 121, 150, 197, 198, 199];
    const REF_ORDER4: [f64; 12] = [
        0.14514877994129766,
        0.2977298532153594,
        0.42523106718001813,
        -0.8912818549129755,
        0.9325176308163301,
        0.3243995910742368,
        0.30276498232142796,
        0.25598426578495237,
        0.6082941916413358,
        0.30109654432136623,
        0.23433040757432244,
        0.1801875507302291,
    ];
    const REF_ORDER6: [f64; 12] = [
        0.1544262573209729,
        0.2847070384314931,
        0.394665826869454,
        -0.8802899977163597,
        0.9395353117616814,
        0.30468394962283896,
        0.2816420151797628,
        0.24002747624619242,
        0.6193903224040554,
        0.32761542601658405,
        0.2437133430282058,
        0.17287447303457038,
    ];
    const REF_ORDER8: [f64; 12] = [
        0.15116077371903058,
        0.25813548763602756,
        0.3510909000074438,
        -0.8687910865098586,
        0.9434078352310433,
        0.2811757009650729,
        0.26540564306475667,
        0.23487217723903278,
        0.6295444389851518,
        0.3591625446583196,
        0.26299823219056595,
        0.17802759341219773,
    ];
    const REF_SHORT8: [f64; 8] = [
        0.1610275770284962,
        0.31735625798736045,
        0.445479516379652,
        0.5275886921280487,
        0.5547805159809734,
        0.5250756389930206,
        0.44483300764146355,
        0.33157775419253455,
    ];

    #[test]
    fn design_matches_scipy_butter_coefficients() {
        let lp = LowPass::new(4, 6.0, 100.0).unwrap();
        assert_close(
            lp.design_cutoff_hz(),
            7.430884958470513,
            1e-12,
            "Wn order 4",
        );
        assert_eq!(lp.sections.len(), 1);
        let s = lp.sections[0];
        let b = [
            0.04059468144744043,
            0.08118936289488086,
            0.04059468144744043,
        ];
        for (k, (&got, &want)) in s.b.iter().zip(&b).enumerate() {
            assert_close(got, want, 1e-14, &format!("b{k}"));
        }
        assert_close(s.a1, -1.3547488151988256, 1e-14, "a1");
        assert_close(s.a2, 0.5171275409885875, 1e-14, "a2");

        let lp6 = LowPass::new(6, 6.0, 100.0).unwrap();
        assert_close(
            lp6.design_cutoff_hz(),
            6.921689163330411,
            1e-12,
            "Wn order 6",
        );
        // One biquad and one first-order section; scipy's first-order pole.
        assert_eq!(lp6.sections.len(), 2);
        assert_eq!((lp6.sections[1].b[2], lp6.sections[1].a2), (0.0, 0.0));
        assert_close(
            lp6.sections[1].a1,
            -0.6380757365624158,
            1e-14,
            "order 6 real pole",
        );
        assert_close(lp6.sections[0].a1, -1.4982081526651738, 1e-14, "order 6 a1");
        assert_close(lp6.sections[0].a2, 0.651990090178549, 1e-14, "order 6 a2");
        // Winter's n = 2 value and the small-cut-off limit f_d ~ f_c / C.
        let c2 = (SQRT_2 - 1.0).powf(0.25);
        assert_close(c2, 0.802, 5e-4, "Winter C for 2 passes of 2nd order");
        let low = LowPass::new(4, 0.01, 1000.0).unwrap();
        assert_close(low.design_cutoff_hz(), 0.01 / c2, 1e-9, "f_c/C limit");
    }

    #[test]
    fn filtfilt_matches_scipy() {
        let x = reference_signal();
        for (order, reference) in [(4, REF_ORDER4), (6, REF_ORDER6), (8, REF_ORDER8)] {
            let lp = LowPass::new(order, 6.0, 100.0).unwrap();
            assert_eq!(lp.padlen(x.len()).unwrap(), 3 * (order / 2 + 1));
            let y = lp.filtfilt(&x).unwrap();
            assert_eq!(y.len(), x.len());
            for (&i, &want) in REF_IDX.iter().zip(&reference) {
                assert_close(y[i], want, 1e-9, &format!("order {order} sample {i}"));
            }
        }
    }

    #[test]
    fn short_signal_uses_largest_pad_like_scipy() {
        let x = reference_signal();
        let lp = LowPass::new(4, 6.0, 100.0).unwrap();
        assert_eq!(lp.default_padlen(), 9);
        assert_eq!(lp.padlen(8).unwrap(), 7);
        let y = lp.filtfilt(&x[..8]).unwrap();
        for (i, (&got, &want)) in y.iter().zip(&REF_SHORT8).enumerate() {
            assert_close(got, want, 1e-9, &format!("short sample {i}"));
        }
        // Shortest accepted signal for order 4 is 4 samples.
        assert_eq!(lp.min_len(), 4);
        assert!(lp.filtfilt(&x[..4]).is_ok());
        let err = lp.filtfilt(&x[..3]).unwrap_err();
        assert_eq!(
            err,
            SignalError::FilterSignalTooShort {
                len: 3,
                min_len: 4,
                order: 4
            }
        );
        assert!(err.to_string().contains("3 samples"), "{err}");
        assert!(lp.filtfilt(&[]).is_err());
    }

    #[test]
    fn minus_3db_at_cutoff_for_all_orders_and_cutoffs() {
        for order in [2, 4, 6, 8, 10, 16] {
            for fc in [0.5, 6.0, 15.0, 30.0, 45.0, 49.5] {
                let lp = LowPass::new(order, fc, 100.0).unwrap();
                let g = lp.amplitude_gain(fc);
                // |H2(f_c)|^2 of the two-pass filter H2 = |H|^2.
                assert_close(g * g, 0.5, 1e-12, &format!("order {order} fc {fc}"));
                assert_close(lp.amplitude_gain(0.0), 1.0, 1e-12, "DC gain");
                // Coefficients reproduce the analytic Butterworth magnitude.
                let n = (order / 2) as i32;
                let wd = (PI * lp.design_cutoff_hz() / 100.0).tan();
                for f in [0.3 * fc, 0.9 * fc, 1.1 * fc, 0.5 * (fc + 50.0)] {
                    let r = (PI * f / 100.0).tan() / wd;
                    let want = 1.0 / (1.0 + r.powi(2 * n));
                    assert_close(lp.amplitude_gain(f), want, 1e-12, "analytic");
                }
            }
        }
    }

    /// Amplitude of a sinusoid of `freq_hz` in `y[range]` by projection;
    /// exact when the window holds whole periods.
    fn amplitude(y: &[f64], freq_hz: f64, rate_hz: f64, range: std::ops::Range<usize>) -> f64 {
        let n = range.len() as f64;
        let (mut s, mut c) = (0.0, 0.0);
        for i in range {
            let phase = 2.0 * PI * freq_hz * i as f64 / rate_hz;
            s += y[i] * phase.sin();
            c += y[i] * phase.cos();
        }
        2.0 / n * s.hypot(c)
    }

    fn filtered_sine(lp: &LowPass, freq_hz: f64) -> Vec<f64> {
        let x: Vec<f64> = (0..1000)
            .map(|i| (2.0 * PI * freq_hz * i as f64 / 100.0 + 0.7).sin())
            .collect();
        lp.filtfilt(&x).unwrap()
    }

    #[test]
    fn constant_passes_unchanged() {
        for order in [2, 4, 6, 8] {
            let lp = LowPass::new(order, 6.0, 100.0).unwrap();
            for len in [lp.min_len(), 10, 200] {
                let y = lp.filtfilt(&vec![3.7; len]).unwrap();
                for (i, &v) in y.iter().enumerate() {
                    assert_close(
                        v,
                        3.7,
                        1e-12,
                        &format!("order {order} len {len} sample {i}"),
                    );
                }
            }
        }
    }

    #[test]
    fn sine_below_cutoff_passes() {
        // 1 Hz (gait-like) through a 6 Hz zero-lag order-4 filter.
        let lp = LowPass::new(4, 6.0, 100.0).unwrap();
        let y = filtered_sine(&lp, 1.0);
        let amp = amplitude(&y, 1.0, 100.0, 300..700);
        assert!((amp - 1.0).abs() < 0.01, "1 Hz amplitude {amp}");
        assert_close(amp, lp.amplitude_gain(1.0), 1e-6, "1 Hz vs theory");
    }

    #[test]
    fn sine_at_cutoff_has_amplitude_one_over_sqrt2() {
        let lp = LowPass::new(4, 6.0, 100.0).unwrap();
        let y = filtered_sine(&lp, 6.0);
        let amp = amplitude(&y, 6.0, 100.0, 300..700);
        assert_close(amp, 1.0 / SQRT_2, 1e-6, "6 Hz amplitude");
    }

    #[test]
    fn sine_far_above_cutoff_is_attenuated_per_theory() {
        let lp = LowPass::new(4, 6.0, 100.0).unwrap();
        let y = filtered_sine(&lp, 30.0);
        let amp = amplitude(&y, 30.0, 100.0, 300..700);
        // Analytic zero-lag amplitude 1 / (1 + (tan(pi f/fs) / W_d)^4).
        let wd = (PI * 6.0 / 100.0).tan() / (SQRT_2 - 1.0).powf(0.25);
        let want = 1.0 / (1.0 + ((PI * 30.0 / 100.0).tan() / wd).powi(4));
        assert!(want < 1e-3, "theory {want}");
        assert_close(amp, want, 1e-3 * want, "30 Hz amplitude");
        // No other component left either: max residual ~ the amplitude.
        let peak = y[300..700].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(peak <= want * 1.001, "peak {peak} vs {want}");
    }

    #[test]
    fn zero_phase_keeps_symmetric_pulse_symmetric() {
        let lp = LowPass::new(4, 6.0, 100.0).unwrap();
        let centre = 100;
        let x: Vec<f64> = (0..=2 * centre)
            .map(|i| {
                let d = (i as f64 - centre as f64) / 4.0;
                (-0.5 * d * d).exp()
            })
            .collect();
        let argmax = |y: &[f64]| (0..y.len()).max_by(|&a, &b| y[a].total_cmp(&y[b])).unwrap();
        let y = lp.filtfilt(&x).unwrap();
        assert_eq!(argmax(&y), centre);
        for k in 1..=centre {
            assert_close(
                y[centre - k],
                y[centre + k],
                1e-12,
                &format!("symmetry at {k}"),
            );
        }
        // The peak was smoothed (the filter did something)...
        assert!(y[centre] < 0.95, "peak {}", y[centre]);
        // ...and a single causal pass would have delayed it.
        let mut causal = x.clone();
        lp.forward(&mut causal);
        assert!(
            argmax(&causal) > centre + 2,
            "causal peak {}",
            argmax(&causal)
        );
    }

    #[test]
    fn filtfilt_into_matches_and_reuses_scratch() {
        let x = reference_signal();
        let lp = LowPass::new(4, 6.0, 100.0).unwrap();
        let want = lp.filtfilt(&x).unwrap();
        let mut out = vec![0.0; x.len()];
        let mut scratch = Vec::new();
        lp.filtfilt_into(&x, &mut out, &mut scratch).unwrap();
        assert_eq!(out, want);
        assert_eq!(scratch.len(), x.len() + 2 * 9);
        let (ptr, cap) = (scratch.as_ptr(), scratch.capacity());
        out.fill(0.0);
        lp.filtfilt_into(&x, &mut out, &mut scratch).unwrap();
        assert_eq!(out, want);
        assert_eq!((scratch.as_ptr(), scratch.capacity()), (ptr, cap));
        let err = lp
            .filtfilt_into(&x, &mut out[..10], &mut scratch)
            .unwrap_err();
        assert!(matches!(
            err,
            SignalError::LengthMismatch {
                input_len: 200,
                output_len: 10,
                ..
            }
        ));
    }

    #[test]
    fn filtfilt_refuses_nan_with_first_index() {
        let lp = LowPass::new(4, 6.0, 100.0).unwrap();
        let mut x = reference_signal();
        x[57] = f64::NAN;
        x[90] = f64::NAN;
        let err = lp.filtfilt(&x).unwrap_err();
        assert!(matches!(
            err,
            SignalError::NonFiniteSample { index: 57, .. }
        ));
        let msg = err.to_string();
        assert!(msg.contains("sample 57 is NaN"), "{msg}");
        x[3] = f64::INFINITY;
        assert!(matches!(
            lp.filtfilt(&x).unwrap_err(),
            SignalError::NonFiniteSample { index: 3, .. }
        ));
    }

    #[test]
    fn design_errors() {
        for order in [0, 1, 3, 5, MAX_ORDER + 2, usize::MAX] {
            let err = LowPass::new(order, 6.0, 100.0).unwrap_err();
            assert_eq!(err, SignalError::InvalidOrder { order });
            assert!(err.to_string().contains("must be even"), "{err}");
        }
        assert!(LowPass::new(MAX_ORDER, 6.0, 100.0).is_ok());
        for cutoff_hz in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let err = LowPass::new(4, cutoff_hz, 100.0).unwrap_err();
            assert!(matches!(err, SignalError::InvalidCutoff { .. }), "{err}");
        }
        for rate_hz in [0.0, -100.0, f64::NAN, f64::INFINITY] {
            let err = LowPass::new(4, 6.0, rate_hz).unwrap_err();
            assert!(matches!(err, SignalError::InvalidRate { .. }), "{err}");
        }
        for cutoff_hz in [60.0, 60.000001, 100.0, 500.0] {
            let err = LowPass::new(4, cutoff_hz, 120.0).unwrap_err();
            assert_eq!(
                err,
                SignalError::CutoffAtOrAboveNyquist {
                    cutoff_hz,
                    rate_hz: 120.0,
                    nyquist_hz: 60.0
                }
            );
            let msg = err.to_string();
            assert!(
                msg.contains(&format!("{cutoff_hz} Hz"))
                    && msg.contains("Nyquist frequency 60 Hz")
                    && msg.contains("sampling rate 120 Hz"),
                "{msg}"
            );
        }
        // The corrected cut-off can only reach Nyquist by rounding: at
        // 1000 Hz the largest f64 below 500 Hz gives exactly 500 Hz.
        let just_below = f64::from_bits(500.0_f64.to_bits() - 1);
        let err = LowPass::new(4, just_below, 1000.0).unwrap_err();
        assert!(
            matches!(
                err,
                SignalError::CorrectedCutoffAtOrAboveNyquist {
                    corrected_hz: 500.0,
                    ..
                }
            ),
            "{err}"
        );
        assert!(
            err.to_string().contains("Nyquist frequency 500 Hz"),
            "{err}"
        );
        // At 100 Hz it stays 1 ulp below 50 Hz, but the poles round onto
        // z = -1: refused as degenerate instead of a marginally stable filter.
        let just_below = f64::from_bits(50.0_f64.to_bits() - 1);
        let err = LowPass::new(4, just_below, 100.0).unwrap_err();
        assert!(matches!(err, SignalError::DegenerateDesign { .. }), "{err}");
        assert!(err.to_string().contains("Nyquist frequency 50 Hz"), "{err}");
        // Absurdly low normalised cut-off.
        let err = LowPass::new(4, 1e-200, 100.0).unwrap_err();
        assert!(
            matches!(
                err,
                SignalError::DegenerateDesign {
                    reason: "its gain at 0 Hz would not be 1",
                    ..
                }
            ),
            "{err}"
        );
        // Close to, but usable: 49.9 Hz and 1e-3 Hz at 100 Hz.
        assert!(LowPass::new(4, 49.9, 100.0).is_ok());
        let slow = LowPass::new(4, 1e-3, 100.0).unwrap();
        let y = slow.filtfilt(&[2.5; 50]).unwrap();
        assert!(y.iter().all(|v| (v - 2.5).abs() < 1e-6), "{y:?}");
    }

    // ------------------------------------------------------------------ gaps

    fn punch(x: &mut [f64], holes: &[std::ops::Range<usize>]) {
        for h in holes {
            x[h.clone()].fill(f64::NAN);
        }
    }

    #[test]
    fn cubic_with_hole_is_filled_accurately() {
        let p = |i: f64| {
            let u = i - 50.0;
            1e-4 * u * u * u - 0.01 * u * u + 0.3 * u + 2.0
        };
        let truth: Vec<f64> = (0..100).map(|i| p(i as f64)).collect();
        let mut x = truth.clone();
        x[45..50].fill(f64::NAN);
        let flags = fill_gaps(&mut x, 5).unwrap();
        let max_err = (45..50)
            .map(|i| (x[i] - truth[i]).abs())
            .fold(0.0, f64::max);
        // 10 knots per side damp the natural end-condition error to ~1e-6 of
        // the curvature (~0.03): the fill is exact to well below 1e-6.
        assert!(max_err < 1e-6, "cubic fill error {max_err:e}");
        // Meaningful: linear interpolation across the hole is far off.
        let lin = |i: usize| truth[44] + (truth[50] - truth[44]) * (i - 44) as f64 / 6.0;
        let lin_err = (45..50)
            .map(|i| (lin(i) - truth[i]).abs())
            .fold(0.0, f64::max);
        assert!(lin_err > 1e-2, "linear error {lin_err:e}");
        let expected: Vec<bool> = (0..100).map(|i| (45..50).contains(&i)).collect();
        assert_eq!(flags, expected);
        // Valid samples untouched.
        for i in (0..45).chain(50..100) {
            assert_eq!(x[i], truth[i]);
        }
    }

    #[test]
    fn sine_with_hole_within_spline_error_bound() {
        // 2 Hz at 100 Hz, 5-sample hole: one knot interval of H = 0.06 s.
        let f = 2.0;
        let truth: Vec<f64> = (0..200)
            .map(|i| (2.0 * PI * f * i as f64 / 100.0).sin())
            .collect();
        let mut x = truth.clone();
        x[100..105].fill(f64::NAN);
        fill_gaps(&mut x, 5).unwrap();
        let err = (100..105)
            .map(|i| (x[i] - truth[i]).abs())
            .fold(0.0, f64::max);
        // Cubic-spline bound 5/384 H^4 max|f''''| = 5/384 * 0.06^4 * (4 pi)^4.
        let bound = 5.0 / 384.0 * 0.06_f64.powi(4) * (2.0 * PI * f).powi(4);
        assert!(err < bound, "sine fill error {err:e} vs bound {bound:e}");
        assert!(bound < 5e-3);
        // Linear interpolation would be off by ~H^2/8 max|f''| = 0.07.
        let lin = |i: usize| truth[99] + (truth[105] - truth[99]) * (i - 99) as f64 / 6.0;
        let lin_err = (100..105)
            .map(|i| (lin(i) - truth[i]).abs())
            .fold(0.0, f64::max);
        assert!(lin_err > 20.0 * err, "linear {lin_err:e} vs spline {err:e}");
    }

    #[test]
    fn linear_data_filled_exactly_across_several_gaps() {
        let truth: Vec<f64> = (0..60).map(|i| 0.25 * i as f64 - 3.0).collect();
        let mut x = truth.clone();
        // Two gaps separated by a single valid sample, one gap with only one
        // valid sample to its left.
        punch(&mut x, &[1..4, 20..23, 24..27, 40..42]);
        let flags = fill_gaps(&mut x, 3).unwrap();
        for (i, (&v, &t)) in x.iter().zip(&truth).enumerate() {
            assert_close(v, t, 1e-12, &format!("linear sample {i}"));
        }
        assert_eq!(flags.iter().filter(|&&f| f).count(), 3 + 3 + 3 + 2);
        // Two knots only: straight line.
        let mut y = [1.0, f64::NAN, 3.0];
        assert_eq!(fill_gaps(&mut y, 1).unwrap(), [false, true, false]);
        assert_close(y[1], 2.0, 1e-15, "two-knot fill");
    }

    #[test]
    fn long_and_edge_gaps_stay_nan_and_flags_are_exact() {
        let truth: Vec<f64> = (0..80).map(|i| (i as f64 * 0.1).cos()).collect();
        let mut x = truth.clone();
        let holes = [0..2, 10..13, 30..37, 50..54, 77..80];
        punch(&mut x, &holes);
        assert_eq!(longest_gap(&x), Some((30, 7)));
        let flags = fill_gaps(&mut x, 4).unwrap();
        for i in 0..80 {
            let fillable = (10..13).contains(&i) || (50..54).contains(&i);
            let was_nan = holes.iter().any(|h| h.contains(&i));
            assert_eq!(flags[i], fillable, "flag at {i}");
            assert_eq!(x[i].is_nan(), was_nan && !fillable, "NaN at {i}");
            if !was_nan {
                assert_eq!(x[i], truth[i], "valid sample {i} changed");
            }
        }
        // Remaining gaps are reported so callers can refuse.
        assert_eq!(longest_gap(&x), Some((30, 7)));
        // The gap at 50 is bounded by the 7-sample gap: knots stop there but
        // the fill is still accurate.
        for i in 50..54 {
            assert_close(x[i], truth[i], 1e-4, &format!("sample {i}"));
        }
        // max_gap = 0 fills nothing.
        let mut z = truth.clone();
        z[10] = f64::NAN;
        assert_eq!(fill_gaps(&mut z, 0).unwrap(), vec![false; 80]);
        assert!(z[10].is_nan());
    }

    #[test]
    fn longest_gap_cases() {
        assert_eq!(longest_gap(&[]), None);
        assert_eq!(longest_gap(&[1.0, 2.0]), None);
        let n = f64::NAN;
        assert_eq!(longest_gap(&[n, 1.0, n, n, 2.0, n, n]), Some((2, 2)));
        assert_eq!(longest_gap(&[n, n, n]), Some((0, 3)));
        assert_eq!(longest_gap(&[1.0, n, n, n]), Some((1, 3)));
        let mut all_nan = [n; 4];
        assert_eq!(fill_gaps(&mut all_nan, 10).unwrap(), vec![false; 4]);
        assert!(fill_gaps(&mut [], 3).unwrap().is_empty());
    }

    #[test]
    fn fill_gaps_refuses_infinity() {
        let mut x = [1.0, f64::NAN, f64::NEG_INFINITY, 2.0];
        let err = fill_gaps(&mut x, 2).unwrap_err();
        assert_eq!(
            err,
            SignalError::InfiniteSample {
                index: 2,
                value: f64::NEG_INFINITY
            }
        );
        assert!(err.to_string().contains("sample 2 is -inf"), "{err}");
        assert!(x[1].is_nan(), "input must be untouched on error");
    }

    // ----------------------------------------------------------- derivatives

    #[test]
    fn derivatives_exact_on_quadratic_including_ends() {
        let dt = 0.01;
        let q = |t: f64| 3.0 * t * t - 2.0 * t + 0.5;
        let x: Vec<f64> = (0..50).map(|i| q(i as f64 * dt)).collect();
        let mut d1 = vec![0.0; 50];
        let mut d2 = vec![0.0; 50];
        derivative_into(&x, dt, &mut d1).unwrap();
        second_derivative_into(&x, dt, &mut d2).unwrap();
        for i in 0..50 {
            let t = i as f64 * dt;
            assert_close(d1[i], 6.0 * t - 2.0, 1e-10, &format!("x' at {i}"));
            assert_close(d2[i], 6.0, 1e-8, &format!("x'' at {i}"));
        }
        // Minimum lengths work and are exact too.
        let mut o3 = [0.0; 3];
        derivative_into(&x[..3], dt, &mut o3).unwrap();
        assert_close(o3[2], 6.0 * 2.0 * dt - 2.0, 1e-10, "x' n=3 end");
        let mut o4 = [0.0; 4];
        second_derivative_into(&x[..4], dt, &mut o4).unwrap();
        assert!(o4.iter().all(|v| (v - 6.0).abs() < 1e-8), "{o4:?}");
    }

    #[test]
    fn second_derivative_exact_on_cubic() {
        // All four second-derivative formulae have an x'''' leading error.
        let dt = 0.02;
        let x: Vec<f64> = (0..30)
            .map(|i| {
                let t = i as f64 * dt;
                t * t * t - t
            })
            .collect();
        let mut d2 = vec![0.0; 30];
        second_derivative_into(&x, dt, &mut d2).unwrap();
        for (i, &v) in d2.iter().enumerate() {
            assert_close(v, 6.0 * i as f64 * dt, 1e-8, &format!("x'' at {i}"));
        }
    }

    /// Errors of both derivatives of sin(w t + phi) sampled at `dt`:
    /// (max interior relative error of x', x''; signed end errors of x', x''
    /// at first and last sample).
    fn sine_derivative_errors(dt: f64) -> ([f64; 2], [f64; 4]) {
        let (w, phi, n) = (2.0 * PI, 0.4, (2.0 / dt) as usize + 1);
        let x: Vec<f64> = (0..n).map(|i| (w * i as f64 * dt + phi).sin()).collect();
        let mut d1 = vec![0.0; n];
        let mut d2 = vec![0.0; n];
        derivative_into(&x, dt, &mut d1).unwrap();
        second_derivative_into(&x, dt, &mut d2).unwrap();
        let e1 = |i: usize| d1[i] - w * (w * i as f64 * dt + phi).cos();
        let e2 = |i: usize| d2[i] + w * w * (w * i as f64 * dt + phi).sin();
        let interior1 = (1..n - 1).map(|i| e1(i).abs() / w).fold(0.0, f64::max);
        let interior2 = (1..n - 1)
            .map(|i| e2(i).abs() / (w * w))
            .fold(0.0, f64::max);
        ([interior1, interior2], [e1(0), e1(n - 1), e2(0), e2(n - 1)])
    }

    #[test]
    fn derivatives_of_sine_at_100_hz() {
        // 1 Hz sine (gait-like), 2 s at 100 Hz; errors relative to the
        // derivative amplitude (w resp. w^2).
        let dt = 0.01;
        let w = 2.0 * PI;
        let ([i1, i2], ends) = sine_derivative_errors(dt);
        assert!(i1 < 1e-3, "interior x' relative error {i1:e}");
        assert!(i2 < 1e-3, "interior x'' relative error {i2:e}");
        // Interior leading terms dt^2 w^2 / 6 and / 12 (max over samples).
        assert_close(i1, (dt * w).powi(2) / 6.0, 0.02 * i1, "x' interior theory");
        assert_close(
            i2,
            (dt * w).powi(2) / 12.0,
            0.02 * i2,
            "x'' interior theory",
        );
        // Ends: one-sided truncation errors up to the next order,
        //   x'  first: -dt^2/3 x''' - dt^3/4 x'''',  last: same with + dt^3/4
        //   x'' first: -11 dt^2/12 x'''' - dt^3 x^(5), last: same with + dt^3
        // (relative errors up to 1.3e-3 and 3.6e-3 here, above the interior
        // ones, which is why only the interior gets the 1e-3 bound).
        let t_end = 2.0;
        for (k, t, sign) in [(0, 0.0, -1.0), (1, t_end, 1.0)] {
            let ph = w * t + 0.4;
            let x3 = -w.powi(3) * ph.cos();
            let x4 = w.powi(4) * ph.sin();
            let x5 = w.powi(5) * ph.cos();
            let want1 = -dt * dt / 3.0 * x3 + sign * dt.powi(3) / 4.0 * x4;
            let want2 = -11.0 * dt * dt / 12.0 * x4 + sign * dt.powi(3) * x5;
            assert_close(ends[k], want1, 0.05 * want1.abs(), "x' end vs theory");
            assert_close(ends[2 + k], want2, 0.05 * want2.abs(), "x'' end vs theory");
            assert!(ends[k].abs() / w < 1.5e-3 && ends[2 + k].abs() / (w * w) < 4e-3);
        }
    }

    #[test]
    fn derivatives_converge_at_second_order() {
        let (int_a, end_a) = sine_derivative_errors(0.01);
        let (int_b, end_b) = sine_derivative_errors(0.005);
        for k in 0..2 {
            let ratio = int_a[k] / int_b[k];
            assert!((3.8..4.2).contains(&ratio), "interior ratio {ratio}");
        }
        for k in 0..4 {
            let ratio = end_a[k] / end_b[k];
            assert!((3.4..4.6).contains(&ratio), "end {k} ratio {ratio}");
        }
    }

    #[test]
    fn derivative_errors() {
        let x = [1.0, 2.0, 4.0, 7.0];
        let mut out = [0.0; 4];
        for dt_s in [0.0, -0.01, f64::NAN, f64::INFINITY] {
            let err = derivative_into(&x, dt_s, &mut out).unwrap_err();
            assert!(matches!(err, SignalError::InvalidTimeStep { .. }), "{err}");
            assert!(
                err.to_string().starts_with("derivative_into: time step"),
                "{err}"
            );
        }
        let err = second_derivative_into(&x, 0.01, &mut out[..3]).unwrap_err();
        assert!(matches!(err, SignalError::LengthMismatch { .. }), "{err}");
        let err = derivative_into(&x[..2], 0.01, &mut out[..2]).unwrap_err();
        assert_eq!(
            err,
            SignalError::SignalTooShort {
                context: "derivative_into",
                len: 2,
                min_len: 3
            }
        );
        let err = second_derivative_into(&x[..3], 0.01, &mut out[..3]).unwrap_err();
        assert!(err.to_string().contains("needs at least 4"), "{err}");
        let y = [1.0, 2.0, f64::NAN, 7.0];
        let err = derivative_into(&y, 0.01, &mut out).unwrap_err();
        assert!(
            err.to_string()
                .starts_with("derivative_into: sample 2 is NaN"),
            "{err}"
        );
        assert!(derivative_into(&[], 0.01, &mut []).is_err());
    }
}
