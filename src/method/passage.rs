//! `L_c` and `f_c` from the uplift history of one observation point under a constant force
//! moving at speed `v` (method.md §4).
//!
//! # Steps
//!
//! (a) **Uplift velocity.** The uplift is smoothed by a zero-phase Butterworth low-pass
//! ([`crate::analysis::filter::butter_lowpass`] run forward and backward with
//! [`Sos::filtfilt`]; default order 4, cut-off 20 Hz) and differentiated by central differences
//! (second-order one-sided differences at the two ends). Why this and not Savitzky–Golay:
//! the forward–backward filter has zero phase, so the times of the velocity extrema, which
//! define `L_c`, are not shifted; its cut-off is a physical frequency, independent of the
//! sampling rate (a Savitzky–Golay window is a number of samples), and 20 Hz is the band of
//! EN 50318 contact-force analysis, which keeps the post-passage fluctuation (`f_c` is expected
//! at a few hertz) and the dropper-passing ripple (`v`/dropper spacing, about 10 Hz at
//! 350 km/h) while removing element-passing and integration noise; and the filter is already
//! implemented and tested against SciPy. Filtering and differencing are linear and
//! time-invariant, so smoothing the uplift and then differencing equals differencing and then
//! smoothing (away from the record ends). The forward–backward gain at the cut-off is 1/2.
//!
//! (b) **Passing stage.** With `W = search_half_width_spans · L / v` (default one span of
//! travel), the stage starts at the global maximum of the velocity in
//! `[t_pass − W, t_pass + max_lag_fraction · W]` (the force approaching; the small lag, by
//! default 5 % of `W`, tolerates an error in `t_pass` of a few samples or metres) and ends at
//! the global minimum of the velocity in `(t_max, t_pass + W]` (the force passing and the wire
//! dropping). Both windows are clipped to the record. Searching a global extremum over a window
//! of one span, rather than the first local extremum, makes the search insensitive to noise
//! spikes and to the ripple of the forward wave. Both extrema are refined to sub-sample
//! precision by a parabola through the extreme sample and its neighbours. Then
//! `L_c = v · (t_min − t_max)`. A maximum on the late edge of its window means the velocity is
//! still rising after the passage: an error ([`PassageError::RisingAfterPass`], e.g. a force
//! pulling down). A maximum on the early edge or a minimum on the late edge (the true one may
//! lie outside) is reported as a [`PassageDiagnostic`], not an error.
//!
//! **Noise.** The velocity extrema of a smooth passage are flat, so their times are sensitive
//! to the noise left inside the low-pass band. Simulation outputs are smooth and need nothing
//! more; for noisy (measured) records lower `lowpass_cutoff_hz` towards `1.5/(t_min − t_max)`:
//! on a synthetic 0.2 s passing stage with ±5 % white noise sampled at 10 kHz this brings the
//! `L_c` error from about 6 % rms (20 Hz) to under 1 % rms (7.5 Hz), for a bias of 0.2 % on the
//! clean signal (see the tests). Conversely, when the velocity drops as a step at the passage
//! (a point load on a taut wire), the smoothing alone sets the duration of the drop: the
//! overshoot and undershoot of the smoothed step are `1/lowpass_cutoff_hz` apart (0.05 s, or
//! 4.9 m of `L_c` at 350 km/h, for 20 Hz). Compare `L_c` with `v/lowpass_cutoff_hz` before
//! reading it as physics.
//!
//! (c) **Post-passage frequency.** The analysed window starts after a settling margin of
//! `settling_fraction · (t_min − t_max)` after `t_min` (default one passing-stage duration,
//! long enough for the velocity to recover from its minimum) and runs to the end of the record
//! or for at most `post_max_duration_s`. It must last at least one period of `band_min_hz`.
//! `f_c` is the dominant frequency of the velocity (default) or of the uplift there, found by
//! [`dominant_frequency`] in `[band_min_hz, band_max_hz]` (default 0.5–20 Hz). The Hann
//! window of the spectrum further suppresses the start of the window, where the passage
//! transient may linger.
//!
//! (d) **Report.** [`PassageReport`] holds `L_c`, `f_c`, the times of the extrema, the three
//! stages (pre-passage `[start, t_max]`, passing `[t_max, t_min]`, post-passage
//! `[t_min, end]`), the analysed spectrum window, the peak uplift, the velocity extrema and the
//! whole velocity signal. [`combine`] puts the reports of several observation points (a support
//! and a mid-span point) side by side with a combined estimate.
//!
//! # Units
//! Times in s, uplift in m (positive upwards, the force pushes the wire up), velocity in m/s,
//! lengths in m, frequencies in Hz.

use crate::analysis::filter::{FilterError, Sos, butter_lowpass};
use crate::analysis::spectrum::dominant_frequency;

/// Fewest samples a record may have.
pub const MIN_SAMPLES: usize = 32;

/// Relative round-off level: velocity extrema below `ROUND_OFF · max|uplift| / dt` count as
/// zero (no passage).
pub const ROUND_OFF: f64 = 1e-9;

/// Relative tolerance on the sample times: `|t_i − (t_0 + i·dt)| ≤ TIME_TOLERANCE · dt`.
pub const TIME_TOLERANCE: f64 = 1e-3;

/// Errors of the passage analysis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PassageError {
    /// Time and uplift have different lengths.
    #[error("time has {time_len} samples but uplift has {uplift_len}")]
    LengthMismatch {
        /// Number of time samples.
        time_len: usize,
        /// Number of uplift samples.
        uplift_len: usize,
    },
    /// The record is too short to be filtered and analysed.
    #[error("record of {len} samples is too short (at least {min_len} needed)")]
    TooShort {
        /// Number of samples.
        len: usize,
        /// Minimum number of samples.
        min_len: usize,
    },
    /// A sample is NaN or infinite.
    #[error("{signal} sample {index} is not finite")]
    NonFinite {
        /// `"time_s"` or `"uplift_m"`.
        signal: &'static str,
        /// Index of the sample.
        index: usize,
    },
    /// The time samples are not uniformly spaced and increasing.
    #[error(
        "time samples must be uniform and increasing: sample {index} is at {time_s} s, \
         expected {expected_s} s"
    )]
    NonUniformTime {
        /// Index of the first offending sample.
        index: usize,
        /// Its time \[s\].
        time_s: f64,
        /// The uniform-grid time \[s\].
        expected_s: f64,
    },
    /// An input or setting is out of its range.
    #[error("{name} must be {expected} (got {value})")]
    InvalidValue {
        /// Name of the input or setting, with its unit suffix.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The low-pass cut-off is not below the Nyquist frequency of the record.
    #[error("low-pass cut-off {cutoff_hz} Hz must be below the Nyquist frequency {nyquist_hz} Hz")]
    CutoffAboveNyquist {
        /// The cut-off \[Hz\].
        cutoff_hz: f64,
        /// Half the sampling rate \[Hz\].
        nyquist_hz: f64,
    },
    /// The force does not pass the observation point inside the record.
    #[error("the force passes at {pass_time_s} s, outside the record [{start_s} s, {end_s} s]")]
    PassOutsideRecord {
        /// `t_pass` \[s\].
        pass_time_s: f64,
        /// First sample time \[s\].
        start_s: f64,
        /// Last sample time \[s\].
        end_s: f64,
    },
    /// A search window holds too few samples (it lies mostly outside the record).
    #[error("the {stage} search window [{start_s} s, {end_s} s] holds fewer than 3 samples")]
    SearchWindowTooShort {
        /// `"maximum"` or `"minimum"`.
        stage: &'static str,
        /// Window start \[s\].
        start_s: f64,
        /// Window end \[s\].
        end_s: f64,
    },
    /// No passage is visible: the velocity does not rise before, or drop after, the passage.
    #[error(
        "no passage in the record: the velocity maximum {velocity_max_mps} m/s must be > 0 and \
         the following minimum {velocity_min_mps} m/s < 0 (beyond round-off)"
    )]
    NoPassage {
        /// Velocity maximum found [m/s].
        velocity_max_mps: f64,
        /// Velocity minimum found [m/s].
        velocity_min_mps: f64,
    },
    /// The velocity still rises at the end of the maximum search window: no approach maximum
    /// before the passage (a force pulling down, or `t_pass` wrong).
    #[error(
        "the uplift velocity still rises at {window_end_s} s, the end of the maximum search \
         window: no velocity maximum before the passage"
    )]
    RisingAfterPass {
        /// End of the maximum search window, `t_pass + max_lag_fraction · W` \[s\].
        window_end_s: f64,
    },
    /// The post-passage window is shorter than one period of the lowest band frequency.
    #[error(
        "post-passage window of {duration_s} s is too short (at least {min_duration_s} s, one \
         period of the lowest band frequency)"
    )]
    PostPassageTooShort {
        /// Available duration \[s\].
        duration_s: f64,
        /// Required duration \[s\].
        min_duration_s: f64,
    },
    /// The spectrum of the post-passage window has no peak inside the band.
    #[error("no spectral peak between {min_hz} Hz and {max_hz} Hz after the passage")]
    NoDominantFrequency {
        /// Band start \[Hz\].
        min_hz: f64,
        /// Band end \[Hz\].
        max_hz: f64,
    },
    /// Filter design or filtering failed.
    #[error("smoothing filter: {0}")]
    Filter(#[from] FilterError),
    /// [`combine`] was given no report.
    #[error("no passage report to combine")]
    NothingToCombine,
}

/// Which signal the post-passage spectrum is taken of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum SpectrumSignal {
    /// The uplift velocity (the method's choice: the fluctuation is read on the velocity, and
    /// the slow return of the uplift to rest does not dominate the low frequencies).
    Velocity,
    /// The smoothed uplift.
    Uplift,
}

/// Settings of the analysis, with the defaults of the module documentation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PassageSettings {
    /// Order of the Butterworth smoothing low-pass (default 4, run forward and backward).
    pub lowpass_order: usize,
    /// −3 dB cut-off of one pass of the smoothing low-pass \[Hz\] (default 20).
    pub lowpass_cutoff_hz: f64,
    /// Search half-width `W` in spans of travel: `W = this · L / v` [-] (default 1).
    pub search_half_width_spans: f64,
    /// How far after `t_pass` the maximum is searched, as a fraction of `W` [-] (default 0.05).
    pub max_lag_fraction: f64,
    /// Settling margin after `t_min`, as a multiple of the passing-stage duration [-]
    /// (default 1).
    pub settling_fraction: f64,
    /// Longest post-passage window analysed \[s\]; `None` (default) runs to the record's end.
    pub post_max_duration_s: Option<f64>,
    /// Lowest frequency searched for `f_c` \[Hz\] (default 0.5).
    pub band_min_hz: f64,
    /// Highest frequency searched for `f_c` \[Hz\] (default 20).
    pub band_max_hz: f64,
    /// Signal whose spectrum gives `f_c` (default the velocity).
    pub spectrum_signal: SpectrumSignal,
}

impl Default for PassageSettings {
    fn default() -> Self {
        Self {
            lowpass_order: 4,
            lowpass_cutoff_hz: 20.0,
            search_half_width_spans: 1.0,
            max_lag_fraction: 0.05,
            settling_fraction: 1.0,
            post_max_duration_s: None,
            band_min_hz: 0.5,
            band_max_hz: 20.0,
            spectrum_signal: SpectrumSignal::Velocity,
        }
    }
}

impl PassageSettings {
    /// Checks every setting.
    ///
    /// # Errors
    /// [`PassageError::InvalidValue`] naming the first offending setting.
    pub fn validate(&self) -> Result<(), PassageError> {
        if self.lowpass_order == 0 {
            return Err(invalid("lowpass_order", 0.0, "at least 1"));
        }
        positive("lowpass_cutoff_hz", self.lowpass_cutoff_hz)?;
        positive("search_half_width_spans", self.search_half_width_spans)?;
        non_negative("max_lag_fraction", self.max_lag_fraction)?;
        non_negative("settling_fraction", self.settling_fraction)?;
        if let Some(d) = self.post_max_duration_s {
            positive("post_max_duration_s", d)?;
        }
        positive("band_min_hz", self.band_min_hz)?;
        if !(self.band_max_hz.is_finite() && self.band_max_hz > self.band_min_hz) {
            return Err(invalid(
                "band_max_hz",
                self.band_max_hz,
                "finite and above band_min_hz",
            ));
        }
        Ok(())
    }
}

fn invalid(name: &'static str, value: f64, expected: &'static str) -> PassageError {
    PassageError::InvalidValue {
        name,
        value,
        expected,
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), PassageError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(name, value, "finite and positive"))
    }
}

fn non_negative(name: &'static str, value: f64) -> Result<(), PassageError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(invalid(name, value, "finite and non-negative"))
    }
}

/// The uplift history of one observation point and the passage it records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassageRecord<'a> {
    /// Sample times, uniform and increasing \[s\].
    pub time_s: &'a [f64],
    /// Contact-wire uplift at the observation point, positive upwards \[m\].
    pub uplift_m: &'a [f64],
    /// Time the force passes the observation point, `x_obs / v` \[s\].
    pub pass_time_s: f64,
    /// Speed of the force `v` [m/s].
    pub speed_mps: f64,
    /// Span length `L` \[m\], scale of the search windows.
    pub span_length_m: f64,
}

/// A time interval `[start_s, end_s]`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TimeSpan {
    /// Start \[s\].
    pub start_s: f64,
    /// End \[s\].
    pub end_s: f64,
}

impl TimeSpan {
    /// `end_s − start_s` \[s\].
    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }
}

/// A non-fatal finding of the analysis.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum PassageDiagnostic {
    /// The velocity maximum is on the early edge of its search window: the true maximum may be
    /// earlier (widen `search_half_width_spans`, or start the record earlier).
    MaxAtWindowEdge {
        /// Time of the maximum \[s\].
        time_s: f64,
    },
    /// The velocity minimum is on the late edge of its search window: the true minimum may be
    /// later (widen `search_half_width_spans`, or lengthen the record).
    MinAtWindowEdge {
        /// Time of the minimum \[s\].
        time_s: f64,
    },
}

/// Result of the passage analysis of one observation point.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PassageReport {
    /// Passing-stage length `L_c = v · (t_min − t_max)` \[m\].
    pub l_c_m: f64,
    /// Dominant post-passage frequency `f_c` \[Hz\].
    pub f_c_hz: f64,
    /// Spectral amplitude at `f_c`, in the unit of the analysed signal (m/s or m).
    pub f_c_amplitude: f64,
    /// Which signal the spectrum was taken of.
    pub spectrum_signal: SpectrumSignal,
    /// Time of the velocity maximum, start of the passing stage \[s\].
    pub t_max_s: f64,
    /// Time of the velocity minimum, end of the passing stage \[s\].
    pub t_min_s: f64,
    /// Velocity maximum [m/s].
    pub velocity_max_mps: f64,
    /// Velocity minimum [m/s].
    pub velocity_min_mps: f64,
    /// Time the force passes the observation point (input) \[s\].
    pub pass_time_s: f64,
    /// Speed of the force (input) [m/s].
    pub speed_mps: f64,
    /// Pre-passage stage `[record start, t_max]`.
    pub pre_passage: TimeSpan,
    /// Passing stage `[t_max, t_min]`.
    pub passing: TimeSpan,
    /// Post-passage stage `[t_min, record end]`.
    pub post_passage: TimeSpan,
    /// Window whose spectrum gave `f_c` (inside the post-passage stage).
    pub spectrum_window: TimeSpan,
    /// Largest smoothed uplift in the record \[m\].
    pub peak_uplift_m: f64,
    /// Time of the largest smoothed uplift \[s\].
    pub peak_uplift_time_s: f64,
    /// Sampling interval \[s\].
    pub dt_s: f64,
    /// Uplift velocity at every input sample time [m/s].
    pub velocity_mps: Vec<f64>,
    /// Non-fatal findings.
    pub diagnostics: Vec<PassageDiagnostic>,
}

/// Runs steps (a)–(d) of the module documentation on one record.
///
/// # Errors
/// Invalid records or settings ([`PassageError::LengthMismatch`], [`PassageError::TooShort`],
/// [`PassageError::NonFinite`], [`PassageError::NonUniformTime`],
/// [`PassageError::InvalidValue`], [`PassageError::CutoffAboveNyquist`]), a passage outside the
/// record or not visible in it ([`PassageError::PassOutsideRecord`],
/// [`PassageError::SearchWindowTooShort`], [`PassageError::NoPassage`]), and a post-passage
/// window too short or without a spectral peak ([`PassageError::PostPassageTooShort`],
/// [`PassageError::NoDominantFrequency`]).
pub fn analyse(
    record: &PassageRecord<'_>,
    settings: &PassageSettings,
) -> Result<PassageReport, PassageError> {
    settings.validate()?;
    let grid = check_record(record)?;
    let n = record.uplift_m.len();
    let (t0, dt) = (grid.start_s, grid.dt_s);
    let time_at = |i: f64| t0 + i * dt;
    let end_s = time_at((n - 1) as f64);

    // (a) Smoothed uplift and its velocity.
    let sample_rate_hz = 1.0 / dt;
    let nyquist_hz = 0.5 * sample_rate_hz;
    if settings.lowpass_cutoff_hz >= nyquist_hz {
        return Err(PassageError::CutoffAboveNyquist {
            cutoff_hz: settings.lowpass_cutoff_hz,
            nyquist_hz,
        });
    }
    let sos: Sos = butter_lowpass(
        settings.lowpass_order,
        settings.lowpass_cutoff_hz,
        sample_rate_hz,
    )?;
    if n < sos.min_filtfilt_len() {
        return Err(PassageError::TooShort {
            len: n,
            min_len: sos.min_filtfilt_len(),
        });
    }
    let smooth_m = sos.filtfilt(record.uplift_m)?;
    let velocity_mps = derivative(&smooth_m, dt);

    // (b) Passing stage.
    let w_s = settings.search_half_width_spans * record.span_length_m / record.speed_mps;
    let t_pass = record.pass_time_s;
    let index_from = |t: f64| ((t - t0) / dt - 1e-9).ceil().clamp(0.0, (n - 1) as f64) as usize;
    let index_to = |t: f64| ((t - t0) / dt + 1e-9).floor().clamp(0.0, (n - 1) as f64) as usize;
    let max_lo = index_from(t_pass - w_s);
    let max_hi = index_to(t_pass + settings.max_lag_fraction * w_s);
    if max_hi < max_lo + 2 {
        return Err(PassageError::SearchWindowTooShort {
            stage: "maximum",
            start_s: time_at(max_lo as f64),
            end_s: time_at(max_hi as f64),
        });
    }
    let i_max = extreme_index(&velocity_mps, max_lo, max_hi, |a, b| a > b);
    if i_max == max_hi {
        return Err(PassageError::RisingAfterPass {
            window_end_s: time_at(max_hi as f64),
        });
    }
    let min_lo = i_max + 1;
    let min_hi = index_to(t_pass + w_s);
    if min_hi < min_lo + 1 {
        return Err(PassageError::SearchWindowTooShort {
            stage: "minimum",
            start_s: time_at(min_lo as f64),
            end_s: time_at(min_hi as f64),
        });
    }
    let i_min = extreme_index(&velocity_mps, min_lo, min_hi, |a, b| a < b);
    let (off_max, velocity_max_mps) = refine(&velocity_mps, i_max);
    let (off_min, velocity_min_mps) = refine(&velocity_mps, i_min);
    // Round-off level of the velocity: a flat record differentiates to ±1e-13-ish noise.
    let max_abs_uplift_m = smooth_m.iter().fold(0.0_f64, |m, u| m.max(u.abs()));
    let floor_mps = ROUND_OFF * max_abs_uplift_m / dt;
    if !(velocity_max_mps > floor_mps && velocity_min_mps < -floor_mps) {
        return Err(PassageError::NoPassage {
            velocity_max_mps,
            velocity_min_mps,
        });
    }
    let t_max_s = time_at(i_max as f64 + off_max);
    let t_min_s = time_at(i_min as f64 + off_min);
    let mut diagnostics = Vec::new();
    if i_max == max_lo {
        diagnostics.push(PassageDiagnostic::MaxAtWindowEdge { time_s: t_max_s });
    }
    if i_min == min_hi {
        diagnostics.push(PassageDiagnostic::MinAtWindowEdge { time_s: t_min_s });
    }
    let l_c_m = record.speed_mps * (t_min_s - t_max_s);

    // (c) Post-passage dominant frequency.
    let post_start_s = t_min_s + settings.settling_fraction * (t_min_s - t_max_s);
    let post_end_s = settings
        .post_max_duration_s
        .map_or(end_s, |d| (post_start_s + d).min(end_s));
    let min_duration_s = 1.0 / settings.band_min_hz;
    if post_end_s - post_start_s < min_duration_s {
        return Err(PassageError::PostPassageTooShort {
            duration_s: (post_end_s - post_start_s).max(0.0),
            min_duration_s,
        });
    }
    let (post_lo, post_hi) = (index_from(post_start_s), index_to(post_end_s));
    let signal = match settings.spectrum_signal {
        SpectrumSignal::Velocity => &velocity_mps[post_lo..=post_hi],
        SpectrumSignal::Uplift => &smooth_m[post_lo..=post_hi],
    };
    let peak = dominant_frequency(
        signal,
        sample_rate_hz,
        settings.band_min_hz,
        settings.band_max_hz,
    )
    .ok_or(PassageError::NoDominantFrequency {
        min_hz: settings.band_min_hz,
        max_hz: settings.band_max_hz,
    })?;

    // (d) Report.
    let i_peak = extreme_index(&smooth_m, 0, n - 1, |a, b| a > b);
    Ok(PassageReport {
        l_c_m,
        f_c_hz: peak.frequency_hz,
        f_c_amplitude: peak.amplitude,
        spectrum_signal: settings.spectrum_signal,
        t_max_s,
        t_min_s,
        velocity_max_mps,
        velocity_min_mps,
        pass_time_s: t_pass,
        speed_mps: record.speed_mps,
        pre_passage: TimeSpan {
            start_s: t0,
            end_s: t_max_s,
        },
        passing: TimeSpan {
            start_s: t_max_s,
            end_s: t_min_s,
        },
        post_passage: TimeSpan {
            start_s: t_min_s,
            end_s,
        },
        spectrum_window: TimeSpan {
            start_s: time_at(post_lo as f64),
            end_s: time_at(post_hi as f64),
        },
        peak_uplift_m: smooth_m[i_peak],
        peak_uplift_time_s: time_at(i_peak as f64),
        dt_s: dt,
        velocity_mps,
        diagnostics,
    })
}

/// Start and step of a checked uniform time grid.
struct Grid {
    start_s: f64,
    dt_s: f64,
}

fn check_record(record: &PassageRecord<'_>) -> Result<Grid, PassageError> {
    let (time, uplift) = (record.time_s, record.uplift_m);
    if time.len() != uplift.len() {
        return Err(PassageError::LengthMismatch {
            time_len: time.len(),
            uplift_len: uplift.len(),
        });
    }
    let n = time.len();
    if n < MIN_SAMPLES {
        return Err(PassageError::TooShort {
            len: n,
            min_len: MIN_SAMPLES,
        });
    }
    if let Some(index) = time.iter().position(|t| !t.is_finite()) {
        return Err(PassageError::NonFinite {
            signal: "time_s",
            index,
        });
    }
    if let Some(index) = uplift.iter().position(|u| !u.is_finite()) {
        return Err(PassageError::NonFinite {
            signal: "uplift_m",
            index,
        });
    }
    positive("speed_mps", record.speed_mps)?;
    positive("span_length_m", record.span_length_m)?;
    if !record.pass_time_s.is_finite() {
        return Err(invalid("pass_time_s", record.pass_time_s, "finite"));
    }
    let (start_s, end_s) = (time[0], time[n - 1]);
    let dt_s = (end_s - start_s) / (n - 1) as f64;
    for (index, &time_s) in time.iter().enumerate() {
        let expected_s = start_s + index as f64 * dt_s;
        if !(dt_s > 0.0 && (time_s - expected_s).abs() <= TIME_TOLERANCE * dt_s) {
            return Err(PassageError::NonUniformTime {
                index,
                time_s,
                expected_s,
            });
        }
    }
    if !(record.pass_time_s >= start_s && record.pass_time_s <= end_s) {
        return Err(PassageError::PassOutsideRecord {
            pass_time_s: record.pass_time_s,
            start_s,
            end_s,
        });
    }
    Ok(Grid { start_s, dt_s })
}

/// Derivative of uniformly sampled `y` (step `dt`): central differences inside, second-order
/// one-sided differences at the ends. `y` has at least 3 samples.
fn derivative(y: &[f64], dt: f64) -> Vec<f64> {
    let n = y.len();
    let mut d = Vec::with_capacity(n);
    d.push((-3.0 * y[0] + 4.0 * y[1] - y[2]) / (2.0 * dt));
    d.extend(y.windows(3).map(|w| (w[2] - w[0]) / (2.0 * dt)));
    d.push((3.0 * y[n - 1] - 4.0 * y[n - 2] + y[n - 3]) / (2.0 * dt));
    d
}

/// Index of the global extremum of `x[lo..=hi]`: the maximum for `better = >`, the minimum for
/// `<` (the first one on ties).
fn extreme_index(x: &[f64], lo: usize, hi: usize, better: impl Fn(f64, f64) -> bool) -> usize {
    (lo + 1..=hi).fold(lo, |best, i| if better(x[i], x[best]) { i } else { best })
}

/// Sub-sample offset (in samples, within ±½) and value of the extremum at `i`, from the parabola
/// through `x[i−1], x[i], x[i+1]`; `(0, x[i])` at the ends or for a flat top.
fn refine(x: &[f64], i: usize) -> (f64, f64) {
    if i == 0 || i + 1 >= x.len() {
        return (0.0, x[i]);
    }
    let (a, b, c) = (x[i - 1], x[i], x[i + 1]);
    let curvature = a - 2.0 * b + c;
    if curvature == 0.0 {
        return (0.0, b);
    }
    let offset = (0.5 * (a - c) / curvature).clamp(-0.5, 0.5);
    (offset, b - 0.25 * (a - c) * offset)
}

/// Statistics of one quantity over several observation points, in the unit of the quantity.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// Mean.
    pub mean: f64,
    /// Median (the robust estimate; equal to the mean for two points).
    pub median: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// `max − min`.
    pub spread: f64,
    /// `spread / |median|` [-] (0 when the median is 0).
    pub relative_spread: f64,
}

impl Estimate {
    fn of(values: &[f64]) -> Self {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let mean = sorted.iter().sum::<f64>() / n as f64;
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        let (min, max) = (sorted[0], sorted[n - 1]);
        let spread = max - min;
        let relative_spread = if median == 0.0 {
            0.0
        } else {
            spread / median.abs()
        };
        Self {
            mean,
            median,
            min,
            max,
            spread,
            relative_spread,
        }
    }
}

/// The key values of one observation point, for side-by-side tables.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PassageSummary {
    /// Time the force passes the point \[s\].
    pub pass_time_s: f64,
    /// `L_c` \[m\].
    pub l_c_m: f64,
    /// `f_c` \[Hz\].
    pub f_c_hz: f64,
    /// Start of the passing stage \[s\].
    pub t_max_s: f64,
    /// End of the passing stage \[s\].
    pub t_min_s: f64,
    /// Number of diagnostics of the point's report.
    pub diagnostic_count: usize,
}

/// Several observation points side by side, with combined estimates of `L_c` and `f_c`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CombinedPassage {
    /// One summary per report, in the order given.
    pub points: Vec<PassageSummary>,
    /// `L_c` over the points \[m\].
    pub l_c_m: Estimate,
    /// `f_c` over the points \[Hz\].
    pub f_c_hz: Estimate,
}

/// Puts the reports of several observation points (e.g. a support and a mid-span point) side
/// by side and combines their `L_c` and `f_c` (use the medians; the spreads show how far the
/// points agree).
///
/// # Errors
/// [`PassageError::NothingToCombine`] for an empty slice.
pub fn combine(reports: &[PassageReport]) -> Result<CombinedPassage, PassageError> {
    if reports.is_empty() {
        return Err(PassageError::NothingToCombine);
    }
    let points: Vec<PassageSummary> = reports
        .iter()
        .map(|r| PassageSummary {
            pass_time_s: r.pass_time_s,
            l_c_m: r.l_c_m,
            f_c_hz: r.f_c_hz,
            t_max_s: r.t_max_s,
            t_min_s: r.t_min_s,
            diagnostic_count: r.diagnostics.len(),
        })
        .collect();
    let l_c: Vec<f64> = points.iter().map(|p| p.l_c_m).collect();
    let f_c: Vec<f64> = points.iter().map(|p| p.f_c_hz).collect();
    Ok(CombinedPassage {
        points,
        l_c_m: Estimate::of(&l_c),
        f_c_hz: Estimate::of(&f_c),
    })
}

#[cfg(test)]
mod tests;
