//! Amplitude spectra and dominant-frequency detection, used by the wave
//! analysis (e.g. the dominant frequency of the catenary response after a
//! pantograph passage).
//!
//! [`amplitude_spectrum`] removes the mean, applies a periodic Hann window,
//! zero-pads to a power of two of at least 8× the signal length and returns
//! the one-sided spectrum scaled so that a sine of amplitude `A` whose
//! frequency falls on a bin shows a peak of height `A`.
//! [`dominant_frequency`] picks the highest local maximum of that spectrum
//! inside a frequency range and refines it by parabolic interpolation of the
//! log-amplitude (exact for a Gaussian peak, very accurate for Hann).

use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// Zero-padding factor: the FFT length is the next power of two of at least
/// `ZERO_PAD_FACTOR · x.len()`.
const ZERO_PAD_FACTOR: usize = 8;

/// One-sided amplitude spectrum.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Spectrum {
    /// Bin frequencies `k·fs/n_fft`, `k = 0..=n_fft/2`, in Hz.
    pub frequency_hz: Vec<f64>,
    /// Amplitude of each bin, in the unit of the signal (peak amplitude,
    /// not RMS).
    pub amplitude: Vec<f64>,
}

impl Spectrum {
    /// Number of bins.
    pub fn len(&self) -> usize {
        self.amplitude.len()
    }

    /// `true` when the spectrum has no bin (empty or invalid input).
    pub fn is_empty(&self) -> bool {
        self.amplitude.is_empty()
    }

    /// Bin spacing `fs/n_fft` in Hz (0 for fewer than two bins).
    pub fn resolution_hz(&self) -> f64 {
        match self.frequency_hz.as_slice() {
            [f0, f1, ..] => f1 - f0,
            _ => 0.0,
        }
    }
}

/// A spectral peak.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Interpolated peak frequency in Hz.
    pub frequency_hz: f64,
    /// Interpolated peak amplitude, in the unit of the signal.
    pub amplitude: f64,
}

/// Mean with one correction pass (accurate even for large offsets).
fn accurate_mean(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    mean + x.iter().map(|v| v - mean).sum::<f64>() / n
}

/// One-sided amplitude spectrum of `x` sampled at `sample_rate_hz`.
///
/// Mean removed, periodic Hann window, zero-padded to a power of two
/// `n_fft >= 8·x.len()`, one-sided (`n_fft/2 + 1` bins from 0 Hz to fs/2)
/// and amplitude-corrected: `amplitude = c·|X_k| / Σw` with `c = 2` except
/// at 0 Hz and fs/2 (`c = 1`). Returns an empty spectrum if `x` is empty,
/// contains a non-finite sample or `sample_rate_hz` is not finite and
/// positive.
pub fn amplitude_spectrum(x: &[f64], sample_rate_hz: f64) -> Spectrum {
    let n = x.len();
    if n == 0
        || !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0)
        || x.iter().any(|v| !v.is_finite())
    {
        return Spectrum::default();
    }
    let n_fft = (ZERO_PAD_FACTOR * n).next_power_of_two();
    let mean = accurate_mean(x);
    let mut window_sum = 0.0;
    let mut buf: Vec<Complex64> = Vec::with_capacity(n_fft);
    for (i, v) in x.iter().enumerate() {
        let w = 0.5 - 0.5 * (2.0 * PI * i as f64 / n as f64).cos();
        window_sum += w;
        buf.push(Complex64::new((v - mean) * w, 0.0));
    }
    buf.resize(n_fft, Complex64::new(0.0, 0.0));
    FftPlanner::<f64>::new()
        .plan_fft_forward(n_fft)
        .process(&mut buf);

    let n_bins = n_fft / 2 + 1;
    let df_hz = sample_rate_hz / n_fft as f64;
    let frequency_hz = (0..n_bins).map(|k| k as f64 * df_hz).collect();
    let amplitude = buf[..n_bins]
        .iter()
        .enumerate()
        .map(|(k, c)| {
            if window_sum <= 0.0 {
                0.0
            } else if k == 0 || k == n_fft / 2 {
                c.norm() / window_sum
            } else {
                2.0 * c.norm() / window_sum
            }
        })
        .collect();
    Spectrum {
        frequency_hz,
        amplitude,
    }
}

/// Dominant frequency of `x` in `[min_hz, max_hz]`.
///
/// Among the bins of [`amplitude_spectrum`] inside the range, the highest
/// local maximum (a bin not lower than both neighbours; neighbours outside
/// the range are considered, so a skirt of a peak outside the range is not a
/// peak) is refined by parabolic interpolation on the log-amplitude of the
/// bin and its two neighbours. The refined frequency lies within half a bin
/// (`fs/(2·n_fft)`) of a bin inside the range.
///
/// Returns `None` for empty, constant or non-finite input, an invalid sample
/// rate or range, or when no peak above round-off level (`1e-12·max|x|`)
/// lies inside the range.
pub fn dominant_frequency(
    x: &[f64],
    sample_rate_hz: f64,
    min_hz: f64,
    max_hz: f64,
) -> Option<Peak> {
    if min_hz.is_nan() || max_hz.is_nan() || min_hz > max_hz {
        return None;
    }
    let spec = amplitude_spectrum(x, sample_rate_hz);
    let amp = &spec.amplitude;
    if amp.len() < 2 {
        return None;
    }
    let threshold = 1e-12 * x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let last = amp.len() - 1;
    let neighbours = |k: usize| {
        let left = if k == 0 { amp[1] } else { amp[k - 1] };
        let right = if k == last { amp[k - 1] } else { amp[k + 1] };
        (left, right)
    };
    let mut best: Option<usize> = None;
    for (k, (&f, &a)) in spec.frequency_hz.iter().zip(amp).enumerate() {
        if f < min_hz || f > max_hz || a <= threshold {
            continue;
        }
        let (left, right) = neighbours(k);
        if a >= left && a >= right && best.is_none_or(|b| a > amp[b]) {
            best = Some(k);
        }
    }
    let k = best?;
    let df_hz = spec.resolution_hz();
    let (left, right) = neighbours(k);
    let (alpha, beta, gamma) = (left.ln(), amp[k].ln(), right.ln());
    let curvature = alpha - 2.0 * beta + gamma;
    let offset = if k > 0 && k < last && alpha.is_finite() && gamma.is_finite() && curvature < 0.0 {
        (0.5 * (alpha - gamma) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    Some(Peak {
        frequency_hz: (k as f64 + offset) * df_hz,
        amplitude: (beta - 0.25 * (alpha - gamma) * offset).exp(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tiny deterministic xorshift64 generator, uniform in [-1, 1).
    struct XorShift(u64);

    impl XorShift {
        fn next_unit(&mut self) -> f64 {
            let mut s = self.0;
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            self.0 = s;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    fn sine(n: usize, fs: f64, f_hz: f64, amp: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|i| amp * (2.0 * PI * f_hz * i as f64 / fs + phase).sin())
            .collect()
    }

    #[test]
    fn noisy_sine_frequency_within_0_02_hz() {
        let fs = 1000.0;
        let mut rng = XorShift(0x9E37_79B9_7F4A_7C15);
        let x: Vec<f64> = sine(4000, fs, 3.7, 1.0, 0.4)
            .into_iter()
            .map(|v| 0.35 + v + 0.5 * rng.next_unit())
            .collect();
        let peak = dominant_frequency(&x, fs, 0.5, 50.0).expect("peak");
        assert!((peak.frequency_hz - 3.7).abs() < 0.02, "{peak:?}");
        assert!((peak.amplitude - 1.0).abs() < 0.05, "{peak:?}");
    }

    #[test]
    fn larger_of_two_sines_wins_and_range_restricts() {
        let fs = 500.0;
        let a = sine(3000, fs, 2.0, 1.0, 0.0);
        let b = sine(3000, fs, 6.5, 1.5, 1.0);
        let x: Vec<f64> = a.iter().zip(&b).map(|(p, q)| 10.0 + p + q).collect();
        let peak = dominant_frequency(&x, fs, 0.0, 100.0).expect("peak");
        assert!((peak.frequency_hz - 6.5).abs() < 0.01, "{peak:?}");
        assert!((peak.amplitude - 1.5).abs() < 0.015, "{peak:?}");
        let peak = dominant_frequency(&x, fs, 1.0, 4.0).expect("peak");
        assert!((peak.frequency_hz - 2.0).abs() < 0.01, "{peak:?}");
        assert!((peak.amplitude - 1.0).abs() < 0.01, "{peak:?}");
        // Left of the 6.5 Hz main lobe only Hann side lobes (< −31 dB) and
        // the 2 Hz skirt remain: the main lobe's flank is not a peak.
        if let Some(p) = dominant_frequency(&x, fs, 5.0, 6.0) {
            assert!(p.amplitude < 0.05 * 1.5, "{p:?}");
        }
    }

    #[test]
    fn degenerate_inputs_give_none() {
        assert_eq!(dominant_frequency(&[], 1000.0, 0.0, 100.0), None);
        assert_eq!(dominant_frequency(&[4.2; 1000], 1000.0, 0.0, 500.0), None);
        assert_eq!(
            dominant_frequency(&[1e6 + 0.1; 777], 100.0, 0.0, 50.0),
            None
        );
        assert_eq!(dominant_frequency(&[0.0; 64], 100.0, 0.0, 50.0), None);
        let x = sine(1000, 1000.0, 5.0, 1.0, 0.0);
        assert_eq!(dominant_frequency(&x, 1000.0, 20.0, 10.0), None);
        assert_eq!(dominant_frequency(&x, 0.0, 1.0, 10.0), None);
        let mut bad = x.clone();
        bad[3] = f64::NAN;
        assert_eq!(dominant_frequency(&bad, 1000.0, 1.0, 10.0), None);
        assert!(amplitude_spectrum(&[], 1000.0).is_empty());
        assert!(amplitude_spectrum(&x, f64::NAN).is_empty());
    }

    #[test]
    fn spectrum_grid_and_amplitude_scaling() {
        let fs = 1000.0;
        let n = 1000;
        // 8000 -> 8192 points; 125 Hz = bin 1024 exactly.
        let x = sine(n, fs, 125.0, 2.5, 0.3);
        let s = amplitude_spectrum(&x, fs);
        assert_eq!(s.len(), 8192 / 2 + 1);
        assert_eq!(s.frequency_hz[0], 0.0);
        assert_eq!(*s.frequency_hz.last().expect("bins"), fs / 2.0);
        assert!((s.resolution_hz() - fs / 8192.0).abs() < 1e-15);
        assert!(
            (s.amplitude[1024] - 2.5).abs() < 1e-9,
            "{}",
            s.amplitude[1024]
        );
        assert!(s.amplitude[0] < 1e-9, "mean removed");
        let constant = amplitude_spectrum(&[7.0; 300], fs);
        assert!(constant.amplitude.iter().all(|a| *a < 1e-12));
    }
}
