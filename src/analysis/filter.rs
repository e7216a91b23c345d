//! Butterworth IIR filters in cascaded second-order-section (SOS) form.
//!
//! Filters are designed exactly like SciPy's `butter(..., output='sos')`:
//!
//! 1. analog Butterworth prototype of order `N` (poles on the unit circle of
//!    the s-plane, no finite zeros);
//! 2. frequency pre-warping `ω_a = 2·fs·tan(π·f/fs)` of the critical
//!    frequencies so that the digital filter has its −3 dB point exactly at
//!    the requested frequency;
//! 3. analog low-pass → low-pass / high-pass / band-pass transform
//!    (band-pass is the true `s → (s² + ω₀²)/(s·B)` transform, not a cascade);
//! 4. bilinear transform to the z-plane;
//! 5. grouping of poles and zeros into second-order sections with SciPy's
//!    `zpk2sos(pairing='nearest')` algorithm, so that coefficients match
//!    SciPy section by section. Odd orders contain one first-order section
//!    (stored as a second-order section with `b2 = a2 = 0`).
//!
//! # Orders
//!
//! * [`butter_lowpass`] / [`butter_highpass`] of order `N` have `N` poles,
//!   `⌈N/2⌉` sections and a roll-off of `20·N` dB/decade.
//! * [`butter_bandpass`] of order `N` has `2N` poles and `N` sections (SciPy's
//!   convention): each band edge rolls off at `20·N` dB/decade.
//!
//! # Causal and zero-phase filtering
//!
//! [`Sos::filter`] is a causal direct-form-II-transposed filter starting from
//! rest (SciPy `sosfilt`). [`Sos::filtfilt`] runs the filter forward and then
//! backward (SciPy `sosfiltfilt` with its defaults: odd-reflection padding and
//! steady-state initial conditions). The forward–backward result has **zero
//! phase** and magnitude response **|H(f)|²**: the effective order is doubled
//! (`2N` for low/high-pass, `4N` poles for band-pass) and the gain at the
//! cutoff frequency is 1/2 (−6 dB) instead of 1/√2 (−3 dB).

use rustfft::num_complex::Complex64;
use std::f64::consts::PI;
use std::fmt;

/// Errors raised by filter design and filtering.
#[derive(Debug, Clone, PartialEq)]
pub enum FilterError {
    /// The filter order must be at least 1.
    InvalidOrder {
        /// The rejected order.
        order: usize,
    },
    /// The sample rate must be finite and strictly positive.
    InvalidSampleRate {
        /// The rejected sample rate.
        sample_rate_hz: f64,
    },
    /// A critical frequency is not strictly inside `(0, fs/2)`.
    FrequencyOutOfRange {
        /// The rejected frequency.
        frequency_hz: f64,
        /// The Nyquist frequency `fs/2` of the design.
        nyquist_hz: f64,
    },
    /// The band-pass edges are not ordered `low_hz < high_hz`.
    InvalidBand {
        /// Requested lower edge.
        low_hz: f64,
        /// Requested upper edge.
        high_hz: f64,
    },
    /// User-supplied section coefficients are unusable (non-finite, `a0 = 0`
    /// or no section at all).
    InvalidCoefficients,
    /// The signal is too short for the zero-phase padding: `filtfilt` needs
    /// `len > pad_len`, i.e. `len >= min_len`.
    SignalTooShort {
        /// Length of the given signal.
        len: usize,
        /// Minimum accepted length.
        min_len: usize,
    },
    /// Input and output buffers of an `_into` method differ in length.
    LengthMismatch {
        /// Input length.
        input_len: usize,
        /// Output length.
        output_len: usize,
    },
    /// A section has a pole at `z = 1`, so no step steady state exists for
    /// the initial conditions of [`Sos::filtfilt`].
    NoSteadyState,
}

impl fmt::Display for FilterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidOrder { order } => {
                write!(f, "filter order must be at least 1 (got {order})")
            }
            Self::InvalidSampleRate { sample_rate_hz } => write!(
                f,
                "sample rate must be finite and positive (got {sample_rate_hz} Hz)"
            ),
            Self::FrequencyOutOfRange {
                frequency_hz,
                nyquist_hz,
            } => write!(
                f,
                "critical frequency {frequency_hz} Hz must satisfy 0 < f < fs/2 = {nyquist_hz} Hz"
            ),
            Self::InvalidBand { low_hz, high_hz } => write!(
                f,
                "band-pass edges must satisfy low < high (got {low_hz} Hz .. {high_hz} Hz)"
            ),
            Self::InvalidCoefficients => write!(
                f,
                "second-order sections must be finite, non-empty and have a0 != 0"
            ),
            Self::SignalTooShort { len, min_len } => write!(
                f,
                "signal of {len} samples is too short for zero-phase filtering \
                 (at least {min_len} samples needed for the edge padding)"
            ),
            Self::LengthMismatch {
                input_len,
                output_len,
            } => write!(
                f,
                "output buffer has {output_len} samples but input has {input_len}"
            ),
            Self::NoSteadyState => write!(
                f,
                "filter has a pole at z = 1: no step steady state for the initial conditions"
            ),
        }
    }
}

impl std::error::Error for FilterError {}

/// A digital IIR filter as a cascade of second-order sections.
///
/// Each section is `[b0, b1, b2, a0, a1, a2]` with `a0 = 1` (normalised on
/// construction), representing
/// `H_k(z) = (b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)`;
/// the overall response is the product of the sections.
#[derive(Debug, Clone, PartialEq)]
pub struct Sos {
    sections: Vec<[f64; 6]>,
    sample_rate_hz: f64,
    /// Per-section step steady state (SciPy `sosfilt_zi`), `None` if a
    /// section has a pole at `z = 1`.
    zi: Option<Vec<[f64; 2]>>,
}

/// Number of sections whose filter state lives on the stack.
const STACK_SECTIONS: usize = 16;

impl Sos {
    /// Builds a filter from raw `[b0, b1, b2, a0, a1, a2]` sections at
    /// `sample_rate_hz`. Sections are normalised so that `a0 = 1`.
    pub fn new(sections: Vec<[f64; 6]>, sample_rate_hz: f64) -> Result<Self, FilterError> {
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(FilterError::InvalidSampleRate { sample_rate_hz });
        }
        if sections.is_empty() {
            return Err(FilterError::InvalidCoefficients);
        }
        let mut sections = sections;
        for s in &mut sections {
            if s.iter().any(|c| !c.is_finite()) || s[3] == 0.0 {
                return Err(FilterError::InvalidCoefficients);
            }
            if s[3] != 1.0 {
                let a0 = s[3];
                for c in s.iter_mut() {
                    *c /= a0;
                }
            }
        }
        let zi = steady_state(&sections);
        Ok(Self {
            sections,
            sample_rate_hz,
            zi,
        })
    }

    /// The normalised sections `[b0, b1, b2, 1, a1, a2]`, in processing order.
    pub fn sections(&self) -> &[[f64; 6]] {
        &self.sections
    }

    /// Number of second-order sections.
    pub fn n_sections(&self) -> usize {
        self.sections.len()
    }

    /// Sample rate the filter was designed for.
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// Complex frequency response `H(e^{jω})`, `ω = 2π·frequency_hz/fs`, of the
    /// causal filter (one pass).
    pub fn frequency_response(&self, frequency_hz: f64) -> Complex64 {
        let omega = 2.0 * PI * frequency_hz / self.sample_rate_hz;
        let z1 = Complex64::new(omega.cos(), -omega.sin());
        let z2 = z1 * z1;
        self.sections
            .iter()
            .fold(Complex64::new(1.0, 0.0), |acc, s| {
                let num = s[0] + z1 * s[1] + z2 * s[2];
                let den = s[3] + z1 * s[4] + z2 * s[5];
                acc * num / den
            })
    }

    /// Magnitude `|H(f)|` of the causal filter (one pass). The zero-phase
    /// [`Sos::filtfilt`] has magnitude `|H(f)|²`.
    pub fn magnitude(&self, frequency_hz: f64) -> f64 {
        self.frequency_response(frequency_hz).norm()
    }

    /// Length of the odd-reflection padding added on each side by
    /// [`Sos::filtfilt`]: `3·ntaps` with `ntaps = 2·n_sections + 1`, reduced
    /// by one per first-order section (exactly SciPy's `sosfiltfilt` default).
    /// For a Butterworth filter of order `N` this is `3·(N + 1)`
    /// (`3·(2N + 1)` for band-pass).
    pub fn pad_len(&self) -> usize {
        let b2_zero = self.sections.iter().filter(|s| s[2] == 0.0).count();
        let a2_zero = self.sections.iter().filter(|s| s[5] == 0.0).count();
        let ntaps = 2 * self.sections.len() + 1 - b2_zero.min(a2_zero);
        3 * ntaps
    }

    /// Minimum signal length accepted by [`Sos::filtfilt`] (`pad_len + 1`).
    pub fn min_filtfilt_len(&self) -> usize {
        self.pad_len() + 1
    }

    /// Causal filtering from rest (zero initial state), direct form II
    /// transposed. Equivalent to SciPy `sosfilt(sos, x)`.
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; x.len()];
        self.filter_signal(x, &mut out);
        out
    }

    /// Non-allocating twin of [`Sos::filter`]: writes into `out`, which must
    /// have the same length as `x`.
    pub fn filter_into(&self, x: &[f64], out: &mut [f64]) -> Result<(), FilterError> {
        if x.len() != out.len() {
            return Err(FilterError::LengthMismatch {
                input_len: x.len(),
                output_len: out.len(),
            });
        }
        self.filter_signal(x, out);
        Ok(())
    }

    fn filter_signal(&self, x: &[f64], out: &mut [f64]) {
        with_states(self.sections.len(), |state, _| {
            state.fill([0.0; 2]);
            for (xi, yi) in x.iter().zip(out.iter_mut()) {
                *yi = step(&self.sections, state, *xi);
            }
        });
    }

    /// Zero-phase forward–backward filtering, equivalent to SciPy
    /// `sosfiltfilt(sos, x)` with its defaults (`padtype='odd'`,
    /// `padlen = pad_len()`, initial conditions from the step steady state
    /// scaled by the first sample of each pass).
    ///
    /// The result has zero phase and magnitude `|H(f)|²`: the effective order
    /// is twice the design order and the gain at a Butterworth cutoff is 1/2.
    /// Requires `x.len() >= min_filtfilt_len()`.
    pub fn filtfilt(&self, x: &[f64]) -> Result<Vec<f64>, FilterError> {
        let mut out = vec![0.0; x.len()];
        self.filtfilt_into(x, &mut out)?;
        Ok(out)
    }

    /// Non-allocating twin of [`Sos::filtfilt`]: writes into `out`, which must
    /// have the same length as `x`. No heap allocation is made for filters of
    /// up to 16 sections (order 32 low-/high-pass).
    pub fn filtfilt_into(&self, x: &[f64], out: &mut [f64]) -> Result<(), FilterError> {
        let n = x.len();
        if n != out.len() {
            return Err(FilterError::LengthMismatch {
                input_len: n,
                output_len: out.len(),
            });
        }
        let pad = self.pad_len();
        if n <= pad {
            return Err(FilterError::SignalTooShort {
                len: n,
                min_len: pad + 1,
            });
        }
        let zi = self.zi.as_deref().ok_or(FilterError::NoSteadyState)?;
        let secs = &self.sections;
        // Virtual odd-extended signal of length n + 2·pad (never materialised):
        // ext[e] = 2·x[0] − x[pad − e]            for e < pad,
        //          x[e − pad]                     for pad <= e < pad + n,
        //          2·x[n−1] − x[2n + pad − 2 − e] otherwise.
        let ext = |e: usize| -> f64 {
            if e < pad {
                2.0 * x[0] - x[pad - e]
            } else if e < pad + n {
                x[e - pad]
            } else {
                2.0 * x[n - 1] - x[2 * n + pad - 2 - e]
            }
        };
        let total = n + 2 * pad;
        with_states(secs.len(), |fwd, bwd| {
            // Forward pass. The forward output at ext index e >= 2·pad is kept
            // in out[e − 2·pad]; the first 2·pad outputs are recomputed later.
            init_state(fwd, zi, ext(0));
            let mut y_last = 0.0;
            for e in 0..total {
                y_last = step(secs, fwd, ext(e));
                if e >= 2 * pad {
                    out[e - 2 * pad] = y_last;
                }
            }
            // Backward pass over ext indices total−1 down to pad (outputs at
            // indices < pad are discarded by the un-padding, so they are not
            // computed). The result for ext index e goes to out[e − pad],
            // a slot whose forward value has already been consumed.
            init_state(bwd, zi, y_last);
            for e in (2 * pad..total).rev() {
                let y = step(secs, bwd, out[e - 2 * pad]);
                if e < pad + n {
                    out[e - pad] = y;
                }
            }
            // Recompute the forward outputs at ext indices pad..2·pad into
            // out[0..pad] (free now), then finish the backward pass there.
            init_state(fwd, zi, ext(0));
            for e in 0..2 * pad {
                let y = step(secs, fwd, ext(e));
                if e >= pad {
                    out[e - pad] = y;
                }
            }
            for slot in out[..pad].iter_mut().rev() {
                *slot = step(secs, bwd, *slot);
            }
        });
        Ok(())
    }
}

/// One sample through the cascade (direct form II transposed).
#[inline]
fn step(sections: &[[f64; 6]], state: &mut [[f64; 2]], x: f64) -> f64 {
    let mut cur = x;
    for (s, z) in sections.iter().zip(state.iter_mut()) {
        let y = s[0] * cur + z[0];
        z[0] = s[1] * cur - s[4] * y + z[1];
        z[1] = s[2] * cur - s[5] * y;
        cur = y;
    }
    cur
}

fn init_state(state: &mut [[f64; 2]], zi: &[[f64; 2]], scale: f64) {
    for (s, z) in state.iter_mut().zip(zi) {
        *s = [z[0] * scale, z[1] * scale];
    }
}

/// Runs `f` with two zeroed state buffers of `n` sections, on the stack when
/// `n <= STACK_SECTIONS`.
fn with_states<R>(n: usize, f: impl FnOnce(&mut [[f64; 2]], &mut [[f64; 2]]) -> R) -> R {
    if n <= STACK_SECTIONS {
        let mut a = [[0.0; 2]; STACK_SECTIONS];
        let mut b = [[0.0; 2]; STACK_SECTIONS];
        f(&mut a[..n], &mut b[..n])
    } else {
        let mut a = vec![[0.0; 2]; n];
        let mut b = vec![[0.0; 2]; n];
        f(&mut a, &mut b)
    }
}

/// Step steady state of every section for a unit input step at the cascade
/// input (SciPy `sosfilt_zi`): each section's `lfilter_zi` scaled by the DC
/// gain of the sections before it.
fn steady_state(sections: &[[f64; 6]]) -> Option<Vec<[f64; 2]>> {
    let mut zi = Vec::with_capacity(sections.len());
    let mut scale = 1.0;
    for s in sections {
        let (b0, b1, b2, a1, a2) = (s[0], s[1], s[2], s[4], s[5]);
        let den = 1.0 + a1 + a2;
        if den == 0.0 {
            return None;
        }
        let z0 = (b1 + b2 - (a1 + a2) * b0) / den;
        let z1 = b2 - a2 * b0 - a2 * z0;
        zi.push([scale * z0, scale * z1]);
        scale *= (b0 + b1 + b2) / (s[3] + a1 + a2);
    }
    if zi.iter().flatten().all(|v| v.is_finite()) {
        Some(zi)
    } else {
        None
    }
}

fn check_design(order: usize, sample_rate_hz: f64, freqs_hz: &[f64]) -> Result<(), FilterError> {
    if order < 1 {
        return Err(FilterError::InvalidOrder { order });
    }
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(FilterError::InvalidSampleRate { sample_rate_hz });
    }
    let nyquist_hz = sample_rate_hz / 2.0;
    for &frequency_hz in freqs_hz {
        if !(frequency_hz > 0.0 && frequency_hz < nyquist_hz) {
            return Err(FilterError::FrequencyOutOfRange {
                frequency_hz,
                nyquist_hz,
            });
        }
    }
    Ok(())
}

/// Pre-warped analog angular frequency for the bilinear transform with the
/// normalised sample rate 2 used by SciPy: `4·tan(π·f/fs)`.
fn prewarp(frequency_hz: f64, sample_rate_hz: f64) -> f64 {
    let wn = frequency_hz / (sample_rate_hz / 2.0);
    2.0 * 2.0 * (PI * wn / 2.0).tan()
}

/// Poles of the analog Butterworth prototype of order `order` (unit cutoff).
fn butter_prototype(order: usize) -> Vec<Complex64> {
    let n = order as f64;
    (0..order)
        .map(|j| {
            let m = -n + 1.0 + 2.0 * j as f64;
            let theta = PI * m / (2.0 * n);
            -Complex64::new(theta.cos(), theta.sin())
        })
        .collect()
}

/// Bilinear transform (normalised sample rate 2, i.e. `s = 4·(z−1)/(z+1)`)
/// of an analog zpk system; zeros at infinity map to `z = −1`.
fn bilinear(z: &[Complex64], p: &[Complex64], k: f64) -> (Vec<Complex64>, Vec<Complex64>, f64) {
    let fs2 = Complex64::new(4.0, 0.0);
    let mut zd: Vec<Complex64> = z.iter().map(|&zz| (fs2 + zz) / (fs2 - zz)).collect();
    let pd: Vec<Complex64> = p.iter().map(|&pp| (fs2 + pp) / (fs2 - pp)).collect();
    zd.extend(std::iter::repeat_n(
        Complex64::new(-1.0, 0.0),
        p.len().saturating_sub(z.len()),
    ));
    let num: Complex64 = z.iter().map(|&zz| fs2 - zz).product();
    let den: Complex64 = p.iter().map(|&pp| fs2 - pp).product();
    (zd, pd, k * (num / den).re)
}

/// Butterworth low-pass of order `order` with −3 dB cutoff `cutoff_hz`
/// (SciPy `butter(order, cutoff_hz, fs=sample_rate_hz, output='sos')`).
pub fn butter_lowpass(
    order: usize,
    cutoff_hz: f64,
    sample_rate_hz: f64,
) -> Result<Sos, FilterError> {
    check_design(order, sample_rate_hz, &[cutoff_hz])?;
    let wo = prewarp(cutoff_hz, sample_rate_hz);
    let p: Vec<Complex64> = butter_prototype(order)
        .into_iter()
        .map(|p| p * wo)
        .collect();
    let k = wo.powf(order as f64);
    let (zd, pd, kd) = bilinear(&[], &p, k);
    Sos::new(zpk2sos(zd, pd, kd), sample_rate_hz)
}

/// Butterworth high-pass of order `order` with −3 dB cutoff `cutoff_hz`
/// (SciPy `butter(order, cutoff_hz, 'highpass', fs=..., output='sos')`).
pub fn butter_highpass(
    order: usize,
    cutoff_hz: f64,
    sample_rate_hz: f64,
) -> Result<Sos, FilterError> {
    check_design(order, sample_rate_hz, &[cutoff_hz])?;
    let wo = prewarp(cutoff_hz, sample_rate_hz);
    let proto = butter_prototype(order);
    let p: Vec<Complex64> = proto.iter().map(|&p| wo / p).collect();
    let z = vec![Complex64::new(0.0, 0.0); order];
    let prod_neg_p: Complex64 = proto.iter().map(|&p| -p).product();
    let k = (Complex64::new(1.0, 0.0) / prod_neg_p).re;
    let (zd, pd, kd) = bilinear(&z, &p, k);
    Sos::new(zpk2sos(zd, pd, kd), sample_rate_hz)
}

/// Butterworth band-pass with −3 dB edges `low_hz` and `high_hz`, designed
/// with the true low-pass → band-pass transform (SciPy
/// `butter(order, [low_hz, high_hz], 'bandpass', fs=..., output='sos')`).
///
/// Following SciPy, `order` is the prototype order: the filter has `2·order`
/// poles in `order` sections, and each edge rolls off like an `order`-th
/// order low-/high-pass.
pub fn butter_bandpass(
    order: usize,
    low_hz: f64,
    high_hz: f64,
    sample_rate_hz: f64,
) -> Result<Sos, FilterError> {
    check_design(order, sample_rate_hz, &[low_hz, high_hz])?;
    // Both edges are finite here (checked above).
    if low_hz >= high_hz {
        return Err(FilterError::InvalidBand { low_hz, high_hz });
    }
    let w_low = prewarp(low_hz, sample_rate_hz);
    let w_high = prewarp(high_hz, sample_rate_hz);
    let bw = w_high - w_low;
    let wo = (w_low * w_high).sqrt();
    let wo2 = Complex64::new(wo * wo, 0.0);
    let p_lp: Vec<Complex64> = butter_prototype(order)
        .into_iter()
        .map(|p| p * bw / 2.0)
        .collect();
    let mut p: Vec<Complex64> = p_lp.iter().map(|&q| q + (q * q - wo2).sqrt()).collect();
    p.extend(p_lp.iter().map(|&q| q - (q * q - wo2).sqrt()));
    let z = vec![Complex64::new(0.0, 0.0); order];
    let k = bw.powf(order as f64);
    let (zd, pd, kd) = bilinear(&z, &p, k);
    Sos::new(zpk2sos(zd, pd, kd), sample_rate_hz)
}

// ---------------------------------------------------------------------------
// zpk → sos, a port of SciPy's `zpk2sos(pairing='nearest')` for digital
// filters, so that sections are ordered and paired like SciPy's.

const CPLX_TOL: f64 = 100.0 * f64::EPSILON;

#[inline]
fn is_real(c: Complex64) -> bool {
    c.im == 0.0
}

/// SciPy `_cplxreal`: one representative (positive imaginary part) per
/// conjugate pair, sorted by real part then |imag|, followed by the real
/// values sorted ascending (imaginary part set to exactly 0).
fn cplxreal(mut z: Vec<Complex64>) -> Vec<Complex64> {
    z.sort_by(|a, b| {
        a.re.total_cmp(&b.re)
            .then_with(|| a.im.abs().total_cmp(&b.im.abs()))
    });
    let mut real = Vec::new();
    let mut pos = Vec::new();
    let mut neg = Vec::new();
    for c in z {
        if c.im.abs() <= CPLX_TOL * c.norm() {
            real.push(Complex64::new(c.re, 0.0));
        } else if c.im > 0.0 {
            pos.push(c);
        } else {
            neg.push(c);
        }
    }
    // Runs of (approximately) equal real part are sorted by |imag|.
    let mut start = 0;
    while start < pos.len() {
        let mut stop = start + 1;
        while stop < pos.len() && pos[stop].re - pos[stop - 1].re <= CPLX_TOL * pos[stop - 1].norm()
        {
            stop += 1;
        }
        if stop - start > 1 {
            pos[start..stop].sort_by(|a, b| a.im.abs().total_cmp(&b.im.abs()));
            let neg_stop = stop.min(neg.len());
            if start < neg_stop {
                neg[start..neg_stop].sort_by(|a, b| a.im.abs().total_cmp(&b.im.abs()));
            }
        }
        start = stop;
    }
    // Conjugate pairs are averaged to remove round-off asymmetry.
    let mut out: Vec<Complex64> = if pos.len() == neg.len() {
        pos.iter()
            .zip(&neg)
            .map(|(a, b)| (a + b.conj()) / 2.0)
            .collect()
    } else {
        pos
    };
    out.extend(real);
    out
}

/// Index of the pole closest to the unit circle (first one on ties).
fn idx_worst(p: &[Complex64]) -> usize {
    let mut best = 0;
    let mut best_d = f64::INFINITY;
    for (i, c) in p.iter().enumerate() {
        let d = (1.0 - c.norm()).abs();
        if d < best_d {
            best_d = d;
            best = i;
        }
    }
    best
}

#[derive(Clone, Copy, PartialEq)]
enum Which {
    Real,
    Complex,
    Any,
}

/// SciPy `_nearest_real_complex_idx`; falls back to any element if none of
/// the requested kind exists. `None` only for an empty slice.
fn nearest(from: &[Complex64], to: Complex64, which: Which) -> Option<usize> {
    let pick = |filter: Which| {
        from.iter()
            .enumerate()
            .filter(|(_, c)| match filter {
                Which::Real => is_real(**c),
                Which::Complex => !is_real(**c),
                Which::Any => true,
            })
            .min_by(|a, b| (*a.1 - to).norm().total_cmp(&(*b.1 - to).norm()))
            .map(|(i, _)| i)
    };
    pick(which).or_else(|| pick(Which::Any))
}

/// Monic polynomial (descending powers) with the given roots, real part.
fn poly2(roots: &[Complex64]) -> [f64; 3] {
    match roots {
        [] => [0.0, 0.0, 1.0],
        [r] => [0.0, 1.0, -r.re],
        [r1, r2, ..] => [1.0, -(*r1 + *r2).re, (*r1 * *r2).re],
    }
}

fn single_section(z: &[Complex64], p: &[Complex64]) -> [f64; 6] {
    let b = poly2(z);
    let a = poly2(p);
    [b[0], b[1], b[2], a[0], a[1], a[2]]
}

fn zpk2sos(mut z: Vec<Complex64>, mut p: Vec<Complex64>, k: f64) -> Vec<[f64; 6]> {
    if z.is_empty() && p.is_empty() {
        return vec![[k, 0.0, 0.0, 1.0, 0.0, 0.0]];
    }
    let zero = Complex64::new(0.0, 0.0);
    let len = z.len().max(p.len());
    z.resize(len, zero);
    p.resize(len, zero);
    let n_sections = len.div_ceil(2);
    if len % 2 == 1 {
        z.push(zero);
        p.push(zero);
    }
    let mut z = cplxreal(z);
    let mut p = cplxreal(p);
    let mut sos = vec![[0.0; 6]; n_sections];
    for si in (0..n_sections).rev() {
        if p.is_empty() {
            break;
        }
        let p1 = p.remove(idx_worst(&p));
        let n_real_p = p.iter().filter(|c| is_real(**c)).count();
        let n_real_z = z.iter().filter(|c| is_real(**c)).count();
        let n_z = z.len();
        let mut take_zero = |which: Which| nearest(&z, p1, which).map(|i| z.remove(i));
        sos[si] = if is_real(p1) && n_real_p == 0 {
            // Last remaining real pole: first-order section.
            let zs: Vec<Complex64> = take_zero(Which::Real).into_iter().chain([zero]).collect();
            single_section(&zs, &[p1, zero])
        } else if p.len() + 1 == n_z && !is_real(p1) && n_real_p == 1 && n_real_z == 1 {
            // Must pair with a complex zero to leave the real pair together.
            match take_zero(Which::Complex) {
                Some(z1) => single_section(&[z1, z1.conj()], &[p1, p1.conj()]),
                None => single_section(&[], &[p1, p1.conj()]),
            }
        } else {
            let p2 = if is_real(p1) {
                let real_idx: Vec<usize> = (0..p.len()).filter(|&i| is_real(p[i])).collect();
                let reals: Vec<Complex64> = real_idx.iter().map(|&i| p[i]).collect();
                p.remove(real_idx[idx_worst(&reals)])
            } else {
                p1.conj()
            };
            match take_zero(Which::Any) {
                Some(z1) if !is_real(z1) => single_section(&[z1, z1.conj()], &[p1, p2]),
                Some(z1) => match take_zero(Which::Real) {
                    Some(z2) => single_section(&[z1, z2], &[p1, p2]),
                    None => single_section(&[z1], &[p1, p2]),
                },
                None => single_section(&[], &[p1, p2]),
            }
        };
    }
    for c in &mut sos[0][..3] {
        *c *= k;
    }
    sos
}

#[cfg(test)]
mod tests {
    use super::*;

    // Generated by tests/golden/scipy_filter.py (SciPy 1.17.1, NumPy 2.4.6).
    const RESPONSE_FREQS_HZ: [f64; 11] = [
        0.0, 1.0, 3.0, 5.0, 8.0, 12.5, 20.0, 35.0, 100.0, 250.0, 499.0,
    ];
    const GOLDEN_INDICES: [usize; 48] = [
        0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 20, 35, 50, 65, 80, 95, 110, 125, 140, 155, 170, 185,
        200, 215, 230, 245, 260, 275, 290, 305, 320, 335, 350, 365, 388, 389, 390, 391, 392, 393,
        394, 395, 396, 397, 398, 399,
    ];
    const SOS_LP4_20: [[f64; 6]; 2] = [
        [
            1.32937288987529e-05,
            2.65874577975058e-05,
            1.32937288987529e-05,
            1.0,
            -1.778313488139435,
            0.7924474718329468,
        ],
        [1.0, 2.0, 1.0, 1.0, -1.8934156010225003, 0.9084644129492953],
    ];
    const H_RE_LP4_20: [f64; 11] = [
        0.9999999999999927,
        0.9914930830315724,
        0.9238811743115126,
        0.7910130834616541,
        0.4801085493409272,
        -0.17538130890206924,
        -0.7071067811865471,
        -0.00034636919625913055,
        0.0012277611530922196,
        1.5456291326868573e-05,
        1.5262046206164577e-15,
    ];
    const H_IM_LP4_20: [f64; 11] = [
        0.0,
        -0.13015938791304166,
        -0.3826791372548349,
        -0.6117868854717918,
        -0.876838992396844,
        -0.9729493775372192,
        -2.051989010464779e-15,
        0.10488436199745373,
        0.0006846090649513838,
        2.565649935757786e-06,
        7.882724529931104e-19,
    ];
    const FILTFILT_LP4_20: [f64; 48] = [
        1.657508140010996,
        1.7014258513669915,
        1.7455677593631673,
        1.7897019260020344,
        1.8335929675946268,
        1.8770044700838986,
        1.9197013286489841,
        1.9614519757481663,
        2.002030475362468,
        2.0412184734937173,
        2.0788070061212136,
        2.114598175501044,
        2.330517073493458,
        2.222710066502981,
        1.917086345584913,
        2.0036080629446125,
        2.5220006908400983,
        2.931298446606248,
        2.7391785023416935,
        2.061465810500559,
        1.4958610592772505,
        1.448794511141369,
        1.6905054057529947,
        1.6531004514978114,
        1.086315364924885,
        0.3310806519615223,
        0.07256500336934998,
        0.7219555896150649,
        1.652004762989671,
        1.8655103182446942,
        1.4863596040463667,
        1.302094117523494,
        1.736700330403777,
        2.5398746564500625,
        3.090429522970289,
        3.0743689423411165,
        2.701078046351083,
        2.6927636113540294,
        2.6853073511441066,
        2.6786726426143677,
        2.6728178384070342,
        2.6676971165518784,
        2.663261295175255,
        2.6594586263750832,
        2.6562355807114053,
        2.6535376288259758,
        2.6513100211489085,
        2.6494985608548824,
    ];
    const SOSFILT_LP4_20: [f64; 48] = [
        2.1904876103858987e-05,
        0.0001929753835132425,
        0.0008555540562201751,
        0.0026037566923624816,
        0.006229784980435787,
        0.012638469468175543,
        0.02276640937859866,
        0.037516851423877395,
        0.05771354190479667,
        0.08406708030886535,
        0.11714413279156749,
        0.1573358879673783,
        0.8137218604373033,
        2.1908785284979286,
        2.4783644096849033,
        2.037096551801172,
        1.87612244005013,
        2.257853007287894,
        2.792965074426213,
        2.904644694925972,
        2.395469297229923,
        1.6903126190165345,
        1.3808223943587201,
        1.5569265043924565,
        1.7205048874258577,
        1.3828553144218576,
        0.6505877507543282,
        0.12532526160456187,
        0.28143138292136877,
        1.2627967428860987,
        1.9316250735308604,
        1.7107178534365257,
        1.3335756994390036,
        1.4766054356398002,
        2.1750815393846104,
        2.9257226221204533,
        3.0839801775695532,
        3.062970764861868,
        3.0408061336463303,
        3.017856952239421,
        2.994478648355325,
        2.9709803498225913,
        2.947611023377512,
        2.924562972128804,
        2.901983253476063,
        2.879982548306565,
        2.858638626505208,
        2.83800076199324,
    ];
    const SOS_BP4_5_20: [[f64; 6]; 4] = [
        [
            4.372688797820075e-06,
            8.74537759564015e-06,
            4.372688797820075e-06,
            1.0,
            -1.8809625678723962,
            0.8887584679381298,
        ],
        [1.0, 2.0, 1.0, 1.0, -1.9302334152533147, 0.9446738512197325],
        [1.0, -2.0, 1.0, 1.0, -1.9433244052981582, 0.9451611062016515],
        [1.0, -2.0, 1.0, 1.0, -1.98393075372447, 0.9849710723395653],
    ];
    const H_RE_BP4_5_20: [f64; 11] = [
        0.0,
        0.0004865799673744333,
        0.013393365288508008,
        -0.7071067811866945,
        0.7000767048732994,
        0.7018644824909338,
        -0.7071067811865326,
        0.014390626444771092,
        0.0004288407356257355,
        4.947248885673308e-06,
        4.836958456369554e-16,
    ];
    const H_IM_BP4_5_20: [f64; 11] = [
        0.0,
        -0.00020419209323815365,
        -0.05822433246696108,
        6.967704913243742e-14,
        0.714021267413956,
        -0.7122651323144225,
        -3.959582971980126e-15,
        0.04456180957405899,
        0.00017346854043760453,
        6.14180124000547e-07,
        1.8744584466136846e-19,
    ];
    const FILTFILT_BP4_5_20: [f64; 48] = [
        0.02702550781856608,
        0.06201384423007733,
        0.09697274303989603,
        0.13164957156982474,
        0.16579144056542303,
        0.1991474093409909,
        0.23147065774094855,
        0.26252060243074793,
        0.29206493744900486,
        0.3198815814108512,
        0.34576051621290876,
        0.369505504468846,
        0.4634095778639432,
        0.12566751336409038,
        -0.37883232711219467,
        -0.41503724202167375,
        0.05565827800832887,
        0.48558722874168503,
        0.38434597924227726,
        -0.13100660542640488,
        -0.4672143518062672,
        -0.2454929435958526,
        0.2692499504682317,
        0.496397425492088,
        0.14679666943216083,
        -0.4932234239682891,
        -0.7116210795626018,
        -0.09703935549419493,
        0.6941391637432736,
        0.6865266807795192,
        -0.018602899203429557,
        -0.5601020442451569,
        -0.44927520193327125,
        0.05450715327192274,
        0.33485047559417414,
        0.16140700029298335,
        -0.09488032343310787,
        -0.0929892577182717,
        -0.09032388858192537,
        -0.08698184206740632,
        -0.0830629552401312,
        -0.07866774594211486,
        -0.07389592783476788,
        -0.06884499088539581,
        -0.06360886667291901,
        -0.058276697053288466,
        -0.052931723660898655,
        -0.047650314385815615,
    ];
    const SOSFILT_BP4_5_20: [f64; 48] = [
        7.205142145328869e-06,
        6.395588148280245e-05,
        0.0002860406764429246,
        0.0008789510892901901,
        0.0021243024614803017,
        0.004353544291752641,
        0.007920438306656754,
        0.013176433611009872,
        0.02045071058157462,
        0.030033490851002802,
        0.042159953832848034,
        0.056993819363871184,
        0.29669266273782147,
        0.5336880358100995,
        -0.24907099999678117,
        -1.0278866403129274,
        -0.6851136454946095,
        0.1810731400888509,
        0.5899489319060797,
        0.3639659772982076,
        -0.06919870025458275,
        -0.18596800310701422,
        0.16157838188392437,
        0.5487388910691435,
        0.44427078270508435,
        -0.1260208245859282,
        -0.5790990464080357,
        -0.4480263760182367,
        0.10363535583356077,
        0.5834471048993086,
        0.2754532657850328,
        -0.5832742393157173,
        -0.8327502977680014,
        -0.23415805371728526,
        0.4399364734567888,
        0.5534831771750138,
        -0.14003389722066717,
        -0.16998076218811692,
        -0.1984025811662157,
        -0.225084272640765,
        -0.24982227227258402,
        -0.2724364064224042,
        -0.29277665669338737,
        -0.3107242449637478,
        -0.32618969225413574,
        -0.3391111251677518,
        -0.349453866136287,
        -0.35720937170608313,
    ];
    const SOS_HP3_5: [[f64; 6]; 2] = [
        [
            0.969071174031813,
            -0.969071174031813,
            0.0,
            1.0,
            -0.9690674171937933,
            0.0,
        ],
        [1.0, -2.0, 1.0, 1.0, -1.9681033112560975, 0.9690749308698331],
    ];
    const H_RE_HP3_5: [f64; 11] = [
        0.0,
        -0.003134819232253686,
        -0.20303438006120464,
        -0.5000000000000919,
        0.206643084265969,
        0.677508453578247,
        0.8750962770069842,
        0.9594976367286222,
        0.9953249065507296,
        0.9995064385793299,
        0.9999999951287121,
    ];
    const H_IM_HP3_5: [f64; 11] = [
        0.0,
        -0.007357887092344298,
        -0.05779135763158089,
        0.5000000000000082,
        0.9492564041917773,
        0.7327438299823065,
        0.4836984869950214,
        0.28170194330185594,
        0.0965832160742136,
        0.03141463390578797,
        9.870448684114111e-05,
    ];
    const FILTFILT_HP3_5: [f64; 48] = [
        -0.140679629688727,
        0.07692225151176968,
        0.21378584648943522,
        0.24689214803506757,
        0.2212467822545871,
        0.20732895674904667,
        0.24059787205221916,
        0.2932444923377666,
        0.30131971757248766,
        0.22426547828228488,
        0.0867962895167122,
        -0.032598669353483545,
        0.6009487561967393,
        0.32064834051127944,
        -0.3602531734128055,
        -0.6102693608765726,
        -0.12035899406187539,
        0.4185950931084844,
        0.31209661480311846,
        -0.16457704143064056,
        -0.2757034410514357,
        0.11783395058313592,
        0.5246842198976416,
        0.5275531186422577,
        0.08758600896520674,
        -0.5588709736231632,
        -0.9604694959843524,
        -0.7545627272631887,
        0.577786974504745,
        0.6723015256048332,
        0.11248788383004249,
        -0.3839471253076927,
        -0.19218161040353482,
        0.31612025616953304,
        0.38285225921037636,
        -0.05227328935062907,
        0.1718995568782489,
        0.1348112029848332,
        0.004764765825488487,
        -0.14248739708216648,
        -0.228310225985806,
        -0.2278458668726579,
        -0.18151233758374588,
        -0.15312270004799272,
        -0.17035466786215817,
        -0.1976231086256039,
        -0.1643289160147431,
        -0.025353205750846652,
    ];
    const SOSFILT_HP3_5: [f64; 48] = [
        1.5967968178574334,
        1.7167824933004363,
        1.7479260672648385,
        1.6732153966647634,
        1.5427982126615036,
        1.4285635071292102,
        1.3640579365421217,
        1.3193812000338714,
        1.2313953206244987,
        1.0635598751616155,
        0.8449701457547854,
        0.6551638351528755,
        0.6426791296777403,
        -0.2477578816966357,
        -0.8548566634955919,
        -0.7657549374006781,
        -0.22083321091164054,
        -0.009361318797151408,
        -0.3972147441165534,
        -0.6898810743048897,
        -0.25477231635098196,
        0.5382154612065579,
        0.8699911245702955,
        0.5376225713188958,
        -0.0005332645289626292,
        -0.28948024466328803,
        -0.178335623092573,
        0.2115704096513742,
        0.8331926416995783,
        0.21431598171267752,
        -0.4367343496204614,
        -0.49067863957326674,
        0.12038883584427179,
        0.5686805357332785,
        0.2050968631876735,
        -0.5490816109406544,
        -0.21864456194867432,
        -0.2651895604521156,
        -0.39923248535308087,
        -0.5417807854894939,
        -0.615838674803987,
        -0.6013412195889098,
        -0.5428709631772164,
        -0.5050520200584963,
        -0.5135170480957281,
        -0.5309433473071019,
        -0.4883326499855213,
        -0.3456961511041926,
    ];

    fn test_signal() -> Vec<f64> {
        (0..400)
            .map(|i| {
                let t = i as f64 / 1000.0;
                let mut v = 1.5
                    + (2.0 * PI * 3.0 * t).sin()
                    + 0.5 * (2.0 * PI * 12.0 * t + 0.3).sin()
                    + 0.25 * (2.0 * PI * 60.0 * t).sin()
                    + 0.1 * (2.0 * PI * 150.0 * t).sin();
                if i >= 250 {
                    v += 0.8;
                }
                v
            })
            .collect()
    }

    fn max_abs(v: &[f64]) -> f64 {
        v.iter().fold(0.0, |m, x| m.max(x.abs()))
    }

    fn assert_sos_eq(ours: &Sos, golden: &[[f64; 6]]) {
        assert_eq!(ours.n_sections(), golden.len());
        for (s, g) in ours.sections().iter().zip(golden) {
            for (a, b) in s.iter().zip(g) {
                assert!(
                    (a - b).abs() <= 1e-9 * b.abs() + 1e-15,
                    "section {s:?} vs scipy {g:?}"
                );
            }
        }
    }

    fn assert_response_eq(ours: &Sos, re: &[f64], im: &[f64]) {
        for ((&f, &r), &i) in RESPONSE_FREQS_HZ.iter().zip(re).zip(im) {
            let h = ours.frequency_response(f);
            let g = Complex64::new(r, i);
            assert!(
                (h - g).norm() <= 1e-9 * g.norm() + 1e-15,
                "H({f} Hz) = {h} vs scipy {g}"
            );
        }
    }

    fn assert_samples_eq(ours: &[f64], golden: &[f64]) {
        let scale = max_abs(golden);
        for (&idx, &g) in GOLDEN_INDICES.iter().zip(golden) {
            let y = ours[idx];
            assert!(
                (y - g).abs() <= 1e-9 * scale,
                "sample {idx}: {y} vs scipy {g}"
            );
        }
    }

    fn check_golden(
        sos: &Sos,
        coeffs: &[[f64; 6]],
        re: &[f64],
        im: &[f64],
        ff: &[f64],
        sf: &[f64],
    ) {
        assert_sos_eq(sos, coeffs);
        assert_response_eq(sos, re, im);
        let x = test_signal();
        let y = sos.filtfilt(&x).expect("filtfilt");
        assert_samples_eq(&y, ff);
        assert_samples_eq(&sos.filter(&x), sf);
    }

    #[test]
    fn golden_lowpass_order4_20hz() {
        let sos = butter_lowpass(4, 20.0, 1000.0).expect("design");
        check_golden(
            &sos,
            &SOS_LP4_20,
            &H_RE_LP4_20,
            &H_IM_LP4_20,
            &FILTFILT_LP4_20,
            &SOSFILT_LP4_20,
        );
    }

    #[test]
    fn golden_bandpass_order4_5_20hz() {
        let sos = butter_bandpass(4, 5.0, 20.0, 1000.0).expect("design");
        check_golden(
            &sos,
            &SOS_BP4_5_20,
            &H_RE_BP4_5_20,
            &H_IM_BP4_5_20,
            &FILTFILT_BP4_5_20,
            &SOSFILT_BP4_5_20,
        );
    }

    #[test]
    fn golden_highpass_order3_5hz() {
        let sos = butter_highpass(3, 5.0, 1000.0).expect("design");
        assert_eq!(
            sos.pad_len(),
            12,
            "first-order section reduces ntaps like scipy"
        );
        check_golden(
            &sos,
            &SOS_HP3_5,
            &H_RE_HP3_5,
            &H_IM_HP3_5,
            &FILTFILT_HP3_5,
            &SOSFILT_HP3_5,
        );
    }

    #[test]
    fn golden_responses_are_pairing_independent() {
        // Reversing the section order changes nothing but round-off.
        let sos = butter_bandpass(4, 5.0, 20.0, 1000.0).expect("design");
        let mut rev = sos.sections().to_vec();
        rev.reverse();
        let rev = Sos::new(rev, 1000.0).expect("sos");
        assert_response_eq(&rev, &H_RE_BP4_5_20, &H_IM_BP4_5_20);
        let y = rev.filtfilt(&test_signal()).expect("filtfilt");
        assert_samples_eq(&y, &FILTFILT_BP4_5_20);
    }

    #[test]
    fn analytic_cutoff_and_dc_gains() {
        let fs = 1000.0;
        for order in 1..=9 {
            let lp = butter_lowpass(order, 37.0, fs).expect("lp");
            let hp = butter_highpass(order, 37.0, fs).expect("hp");
            assert_eq!(lp.n_sections(), order.div_ceil(2));
            assert!(
                (lp.magnitude(37.0) - 0.5_f64.sqrt()).abs() < 1e-12,
                "order {order}"
            );
            assert!(
                (hp.magnitude(37.0) - 0.5_f64.sqrt()).abs() < 1e-12,
                "order {order}"
            );
            assert!((lp.magnitude(0.0) - 1.0).abs() < 1e-12);
            assert!(hp.magnitude(0.0) < 1e-12);
            assert!((hp.magnitude(fs / 2.0) - 1.0).abs() < 1e-9);
            assert!(lp.magnitude(fs / 2.0) < 1e-9);
            let bp = butter_bandpass(order, 5.0, 20.0, fs).expect("bp");
            assert_eq!(bp.n_sections(), order);
            assert!((bp.magnitude(5.0) - 0.5_f64.sqrt()).abs() < 1e-9);
            assert!((bp.magnitude(20.0) - 0.5_f64.sqrt()).abs() < 1e-9);
            // Unit gain at the centre: geometric mean of the pre-warped edges.
            let w0 = (prewarp(5.0, fs) * prewarp(20.0, fs)).sqrt();
            let f0_hz = fs / PI * (w0 / 4.0).atan();
            assert!((bp.magnitude(f0_hz) - 1.0).abs() < 1e-9);
            assert!(bp.magnitude(0.0) < 1e-12);
        }
    }

    #[test]
    fn filtfilt_is_zero_phase_with_squared_magnitude() {
        let fs = 1000.0;
        let sos = butter_lowpass(4, 20.0, fs).expect("lp");
        let n = 4000;
        for &f in &[5.0, 20.0, 40.0] {
            let x: Vec<f64> = (0..n)
                .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
                .collect();
            let y = sos.filtfilt(&x).expect("filtfilt");
            let g = sos.magnitude(f).powi(2);
            for i in 1000..3000 {
                assert!((y[i] - g * x[i]).abs() < 1e-6, "f = {f} Hz, i = {i}");
            }
        }
    }

    #[test]
    fn filtfilt_preserves_constants() {
        let sos = butter_lowpass(5, 10.0, 500.0).expect("lp");
        let x = vec![3.25; 200];
        let y = sos.filtfilt(&x).expect("filtfilt");
        assert!(y.iter().all(|v| (v - 3.25).abs() < 1e-12));
        let hp = butter_highpass(2, 10.0, 500.0).expect("hp");
        let y = hp.filtfilt(&x).expect("filtfilt");
        assert!(y.iter().all(|v| v.abs() < 1e-12));
    }

    #[test]
    fn into_twins_match_and_check_lengths() {
        let sos = butter_bandpass(3, 5.0, 20.0, 1000.0).expect("bp");
        let x = test_signal();
        let mut out = vec![0.0; x.len()];
        sos.filtfilt_into(&x, &mut out).expect("into");
        assert_eq!(out, sos.filtfilt(&x).expect("filtfilt"));
        sos.filter_into(&x, &mut out).expect("into");
        assert_eq!(out, sos.filter(&x));
        let mut short = vec![0.0; 3];
        assert!(matches!(
            sos.filtfilt_into(&x, &mut short),
            Err(FilterError::LengthMismatch { .. })
        ));
        assert!(matches!(
            sos.filter_into(&x, &mut short),
            Err(FilterError::LengthMismatch { .. })
        ));
    }

    #[test]
    fn many_sections_use_heap_state() {
        // 20 sections > STACK_SECTIONS: same code path results.
        let sos = butter_lowpass(40, 100.0, 1000.0).expect("lp");
        assert_eq!(sos.n_sections(), 20);
        assert!((sos.magnitude(100.0) - 0.5_f64.sqrt()).abs() < 1e-9);
        let x = vec![1.0; 500];
        let y = sos.filtfilt(&x).expect("filtfilt");
        assert!(y.iter().all(|v| (v - 1.0).abs() < 1e-9));
    }

    #[test]
    fn short_signal_is_rejected() {
        let sos = butter_lowpass(4, 20.0, 1000.0).expect("lp");
        assert_eq!(sos.pad_len(), 15);
        assert_eq!(
            sos.filtfilt(&[0.0; 15]),
            Err(FilterError::SignalTooShort {
                len: 15,
                min_len: 16
            })
        );
        assert!(sos.filtfilt(&[0.0; 16]).is_ok());
        assert!(sos.filter(&[]).is_empty());
    }

    #[test]
    fn invalid_designs_are_rejected() {
        assert_eq!(
            butter_lowpass(0, 10.0, 100.0),
            Err(FilterError::InvalidOrder { order: 0 })
        );
        for f in [0.0, -1.0, 50.0, 60.0, f64::NAN] {
            assert!(matches!(
                butter_lowpass(2, f, 100.0),
                Err(FilterError::FrequencyOutOfRange { .. })
            ));
            assert!(matches!(
                butter_highpass(2, f, 100.0),
                Err(FilterError::FrequencyOutOfRange { .. })
            ));
        }
        for fs in [0.0, -5.0, f64::INFINITY, f64::NAN] {
            assert!(matches!(
                butter_lowpass(2, 1.0, fs),
                Err(FilterError::InvalidSampleRate { .. })
            ));
        }
        assert!(matches!(
            butter_bandpass(2, 20.0, 5.0, 1000.0),
            Err(FilterError::InvalidBand { .. })
        ));
        assert!(matches!(
            butter_bandpass(2, 5.0, 600.0, 1000.0),
            Err(FilterError::FrequencyOutOfRange { .. })
        ));
        assert_eq!(
            Sos::new(vec![], 10.0),
            Err(FilterError::InvalidCoefficients)
        );
        assert_eq!(
            Sos::new(vec![[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]], 10.0),
            Err(FilterError::InvalidCoefficients)
        );
        let msg = butter_lowpass(2, 60.0, 100.0).expect_err("err").to_string();
        assert!(msg.contains("fs/2 = 50"), "{msg}");
    }

    #[test]
    fn new_normalises_a0_and_integrator_has_no_steady_state() {
        let s = Sos::new(vec![[2.0, 0.0, 0.0, 2.0, -1.0, 0.0]], 10.0).expect("sos");
        assert_eq!(s.sections()[0], [1.0, 0.0, 0.0, 1.0, -0.5, 0.0]);
        let integ = Sos::new(vec![[1.0, 0.0, 0.0, 1.0, -1.0, 0.0]], 10.0).expect("sos");
        assert_eq!(integ.filter(&[1.0, 1.0, 1.0]), vec![1.0, 2.0, 3.0]);
        assert_eq!(integ.filtfilt(&[1.0; 20]), Err(FilterError::NoSteadyState));
    }
}
