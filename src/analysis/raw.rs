//! Statistics of the unfiltered contact force: what the EN 50318 0–20 Hz statistics leave out.
//!
//! The EN 50318 values ([`super::stats`]) describe the force low-passed at 20 Hz. A coupled
//! rig–model loop can ring above that band (a barely damped contact mode under actuator
//! delay) while its 0–20 Hz statistics still match; these values show it: the raw force's σ
//! and extremes, and σ of what the low-pass removes.

use super::stats::{StatsConfig, StatsError, check_section, lowpass_zero_phase, mean_std};
use std::ops::Range;

/// Statistics of the raw (unfiltered) force over a section \[N\].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RawForceStats {
    /// σ of the raw force.
    pub std_n: f64,
    /// Largest raw force.
    pub max_n: f64,
    /// Smallest raw force.
    pub min_n: f64,
    /// σ of the raw force minus its zero-phase low-pass at `cfg.lowpass_hz` (the content above
    /// the EN 50318 band).
    pub std_above_lowpass_n: f64,
}

/// [`RawForceStats`] of `force_n` (sampled at `sample_rate_hz`) over `section`; the low-pass is
/// `cfg`'s (the whole signal filtered, as [`super::stats::contact_force_stats`] does).
///
/// # Errors
/// An empty or out-of-range section, or the filter's error (signal too short, bad cut-off).
pub fn raw_force_stats(
    force_n: &[f64],
    sample_rate_hz: f64,
    section: Range<usize>,
    cfg: &StatsConfig,
) -> Result<RawForceStats, StatsError> {
    check_section(&section, force_n.len())?;
    let Range { start, end } = section;
    let lp = lowpass_zero_phase(force_n, sample_rate_hz, cfg.lowpass_hz, cfg.filter_order)?;
    let raw = &force_n[start..end];
    let above: Vec<f64> = raw
        .iter()
        .zip(&lp[start..end])
        .map(|(f, l)| f - l)
        .collect();
    Ok(RawForceStats {
        std_n: std(raw),
        max_n: raw.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        min_n: raw.iter().copied().fold(f64::INFINITY, f64::min),
        std_above_lowpass_n: std(&above),
    })
}

fn std(x: &[f64]) -> f64 {
    mean_std(x).1
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, SQRT_2};

    #[test]
    fn a_tone_above_the_band_shows_only_in_the_raw_values() {
        let fs = 2000.0;
        let n = 8000;
        // 150 N mean, 30 N at 2 Hz (inside the band), 40 N at 60 Hz (above it).
        let f: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 / fs;
                150.0 + 30.0 * (2.0 * PI * 2.0 * t).sin() + 40.0 * (2.0 * PI * 60.0 * t).sin()
            })
            .collect();
        let s = raw_force_stats(&f, fs, 1000..7000, &StatsConfig::default()).unwrap();
        let both = (30.0f64.powi(2) + 40.0f64.powi(2)).sqrt() / SQRT_2;
        assert!((s.std_n - both).abs() < 0.05, "{s:?}");
        // The 4th-order low-pass, applied twice, passes 60 Hz by (1 + 3^8)^-1 ≈ 1.5e-4.
        assert!(
            (s.std_above_lowpass_n - 40.0 / SQRT_2).abs() < 0.05,
            "{s:?}"
        );
        assert!(
            s.max_n > 210.0 && s.max_n <= 220.0 && s.min_n < 90.0,
            "{s:?}"
        );
    }

    #[test]
    fn bad_sections_are_refused() {
        let f = vec![1.0; 100];
        let cfg = StatsConfig::default();
        assert!(matches!(
            raw_force_stats(&f, 1000.0, 50..50, &cfg),
            Err(StatsError::EmptySection { .. })
        ));
        assert!(matches!(
            raw_force_stats(&f, 1000.0, 0..101, &cfg),
            Err(StatsError::SectionOutOfRange { .. })
        ));
    }
}
