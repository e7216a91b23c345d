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
//! (b) **Passing stage: the drop through the passage.** method.md §4: the velocity rises to a
//! maximum as the force approaches, then "drops sharply to its minimum as the force passes".
//! The stage is that one drop. Its centre is the steepest fall of the smoothed velocity
//! (the most negative central difference) within `t_pass ± drop_search_fraction · W`, with
//! `W = search_half_width_spans · L / v` (defaults 5 % of one span of travel: this tolerates an
//! error in `t_pass` of a few samples or metres). From there the search walks back while the
//! velocity rises to the stage's start `t_max`, and forward while it falls to its end `t_min`.
//! By default a walk stops at the first reversal: the stage is the one monotone fall through
//! the passage. For noisy records, `drop_hysteresis_fraction` lets the walks pass reversals
//! smaller than that fraction of the drop's amplitude (measured between the nearest strict
//! extrema). The walks are bounded by `t_pass ± W`, clipped to the record. Both extrema are refined to sub-sample precision by a parabola through the extreme
//! sample and its neighbours. Then `L_c = v · (t_min − t_max)`.
//!
//! *Why the drop, and not the global extrema of a window.* Until 14 Dec 2026 the stage ran
//! from the global maximum of `[t_pass − W, t_pass + 5 % W]` to the global minimum of
//! `(t_max, t_pass + W]`. On the finite-element lines the velocity before and after the
//! passage carries a ripple from the droppers the force passes, and its peaks are as high as
//! the approach maximum. On Beijing–Tianjin at 300 km/h, two peaks at the support were
//! 0.2110 and 0.2100 m/s, 0.1 s apart. Which one won depended on the mesh: `L_c` was 12.2 m on
//! the 0.5 m mesh and 3.8 m on the 0.25 m one. At mid-span the global minimum was a
//! backward-wave trough 0.4 s after the passage (`L_c` 35.5 m against 12.2 m at the support).
//! The drop is one feature, well defined at every point and on every mesh.
//!
//! If the velocity does not fall anywhere in the drop window, the error is
//! [`PassageError::NoDropAtPass`] (e.g. a force pulling down). A walk that reaches its bound is
//! reported as a [`PassageDiagnostic`], not an error: the true extremum may lie outside. So is
//! a stage shorter than 1.5 smoothing widths (`1.5 / lowpass_cutoff_hz`): its duration is then
//! set by the smoothing, not by the line (see **Noise** below).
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
use crate::display::Sig;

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
    #[error(
        "{name} must be {expected} (got {})",
        Sig(*value)
    )]
    InvalidValue {
        /// Name of the input or setting, with its unit suffix.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The low-pass cut-off is not below the Nyquist frequency of the record.
    #[error(
        "low-pass cut-off {} Hz must be below the Nyquist frequency {} Hz",
        Sig(*cutoff_hz),
        Sig(*nyquist_hz)
    )]
    CutoffAboveNyquist {
        /// The cut-off \[Hz\].
        cutoff_hz: f64,
        /// Half the sampling rate \[Hz\].
        nyquist_hz: f64,
    },
    /// The force does not pass the observation point inside the record.
    #[error(
        "the force passes at {} s, outside the record [{} s, {} s]",
        Sig(*pass_time_s),
        Sig(*start_s),
        Sig(*end_s)
    )]
    PassOutsideRecord {
        /// `t_pass` \[s\].
        pass_time_s: f64,
        /// First sample time \[s\].
        start_s: f64,
        /// Last sample time \[s\].
        end_s: f64,
    },
    /// A search window holds too few samples (it lies mostly outside the record).
    #[error(
        "the {stage} search window [{} s, {} s] holds fewer than 3 samples",
        Sig(*start_s),
        Sig(*end_s)
    )]
    SearchWindowTooShort {
        /// `"drop"` (the window of the steepest fall).
        stage: &'static str,
        /// Window start \[s\].
        start_s: f64,
        /// Window end \[s\].
        end_s: f64,
    },
    /// No passage is visible: the velocity does not rise before, or drop after, the passage.
    #[error(
        "no passage in the record: the velocity maximum {} m/s must be > 0 and \
         the drop to the following minimum {} m/s must exceed round-off",
        Sig(*velocity_max_mps),
        Sig(*velocity_min_mps)
    )]
    NoPassage {
        /// Velocity maximum found [m/s].
        velocity_max_mps: f64,
        /// Velocity minimum found [m/s].
        velocity_min_mps: f64,
    },
    /// The uplift velocity does not fall anywhere in the drop window around the passage: no
    /// passing stage (a force pulling down, or `t_pass` wrong).
    #[error(
        "the uplift velocity does not fall anywhere in [{} s, {} s] around the \
         passage: no passing-stage drop (a force pulling down, or a wrong passage time)",
        Sig(*start_s),
        Sig(*end_s)
    )]
    NoDropAtPass {
        /// Start of the drop window, `t_pass − drop_search_fraction · W` \[s\].
        start_s: f64,
        /// End of the drop window, `t_pass + drop_search_fraction · W` \[s\].
        end_s: f64,
    },
    /// The post-passage window is shorter than one period of the lowest band frequency.
    #[error(
        "post-passage window of {} s is too short (at least {} s, one \
         period of the lowest band frequency)",
        Sig(*duration_s),
        Sig(*min_duration_s)
    )]
    PostPassageTooShort {
        /// Available duration \[s\].
        duration_s: f64,
        /// Required duration \[s\].
        min_duration_s: f64,
    },
    /// The spectrum of the post-passage window has no peak inside the band.
    #[error(
        "no spectral peak between {} Hz and {} Hz after the passage",
        Sig(*min_hz),
        Sig(*max_hz)
    )]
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
    /// Half-width of the window around `t_pass` in which the steepest fall of the velocity
    /// (the centre of the passing stage) is searched, as a fraction of `W` [-] (default 0.05).
    pub drop_search_fraction: f64,
    /// Reversals of the velocity smaller than this fraction of the drop's amplitude are walked
    /// through on the way to the stage's ends (noise) [-] (default 0: the nearest extrema).
    pub drop_hysteresis_fraction: f64,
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
            drop_search_fraction: 0.05,
            drop_hysteresis_fraction: 0.0,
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
        positive("drop_search_fraction", self.drop_search_fraction)?;
        if !(self.drop_hysteresis_fraction.is_finite()
            && (0.0..1.0).contains(&self.drop_hysteresis_fraction))
        {
            return Err(invalid(
                "drop_hysteresis_fraction",
                self.drop_hysteresis_fraction,
                "in [0, 1)",
            ));
        }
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
    /// The passing stage is shorter than 1.5 smoothing widths: its duration (and `L_c`) is set
    /// mostly by the smoothing low-pass, not by the line (a velocity step smooths to a drop of
    /// one width, `1 / lowpass_cutoff_hz`).
    AtSmoothingResolution {
        /// `t_min − t_max` \[s\].
        duration_s: f64,
        /// `1 / lowpass_cutoff_hz` \[s\].
        smoothing_width_s: f64,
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

    // (b) Passing stage: the drop through the passage. A record ending less than one period
    // of the lowest band frequency after the passage cannot give `f_c`: said first.
    let min_duration_s = 1.0 / settings.band_min_hz;
    if end_s - record.pass_time_s < min_duration_s {
        return Err(PassageError::PostPassageTooShort {
            duration_s: (end_s - record.pass_time_s).max(0.0),
            min_duration_s,
        });
    }
    let w_s = settings.search_half_width_spans * record.span_length_m / record.speed_mps;
    let t_pass = record.pass_time_s;
    let index_from = |t: f64| ((t - t0) / dt - 1e-9).ceil().clamp(0.0, (n - 1) as f64) as usize;
    let index_to = |t: f64| ((t - t0) / dt + 1e-9).floor().clamp(0.0, (n - 1) as f64) as usize;
    // The steepest fall needs both neighbours of a sample.
    let d_s = settings.drop_search_fraction * w_s;
    let drop_lo = index_from(t_pass - d_s).max(1);
    let drop_hi = index_to(t_pass + d_s).min(n - 2);
    if drop_hi < drop_lo + 2 {
        return Err(PassageError::SearchWindowTooShort {
            stage: "drop",
            start_s: time_at(drop_lo as f64),
            end_s: time_at(drop_hi as f64),
        });
    }
    // Round-off level of the velocity: a flat record differentiates to ±1e-13-ish noise.
    let max_abs_uplift_m = smooth_m.iter().fold(0.0_f64, |m, u| m.max(u.abs()));
    let floor_mps = ROUND_OFF * max_abs_uplift_m / dt;
    let v = &velocity_mps;
    let fall = |i: usize| v[i + 1] - v[i - 1];
    let i_drop =
        (drop_lo + 1..=drop_hi).fold(drop_lo, |b, i| if fall(i) < fall(b) { i } else { b });
    if fall(i_drop) >= -floor_mps {
        let window = &v[drop_lo - 1..=drop_hi + 1];
        let (lo, hi) = window
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        if hi - lo <= 2.0 * floor_mps {
            return Err(PassageError::NoPassage {
                velocity_max_mps: hi,
                velocity_min_mps: lo,
            });
        }
        return Err(PassageError::NoDropAtPass {
            start_s: time_at(drop_lo as f64),
            end_s: time_at(drop_hi as f64),
        });
    }
    let (bound_lo, bound_hi) = (
        index_from(t_pass - w_s).min(i_drop),
        index_to(t_pass + w_s).max(i_drop),
    );
    // The nearest strict extrema end the stage; with a hysteresis, they give the drop's
    // amplitude and the walks go on through reversals below it.
    let strict_max = walk(v, i_drop, bound_lo, Direction::Back, 0.0);
    let strict_min = walk(v, i_drop, bound_hi, Direction::Forward, 0.0);
    let hysteresis = settings.drop_hysteresis_fraction * (v[strict_max] - v[strict_min]);
    let (i_max, i_min) = if hysteresis > 0.0 {
        (
            walk(v, i_drop, bound_lo, Direction::Back, hysteresis),
            walk(v, i_drop, bound_hi, Direction::Forward, hysteresis),
        )
    } else {
        (strict_max, strict_min)
    };
    let (off_max, velocity_max_mps) = refine(v, i_max);
    let (off_min, velocity_min_mps) = refine(v, i_min);
    // The minimum may stay positive: the drop is a change of slope of the uplift, and the wave
    // may still lift the point (Beijing–Tianjin at 320 km/h, mid-span).
    if !(velocity_max_mps > floor_mps && velocity_max_mps - velocity_min_mps > 2.0 * floor_mps) {
        return Err(PassageError::NoPassage {
            velocity_max_mps,
            velocity_min_mps,
        });
    }
    let t_max_s = time_at(i_max as f64 + off_max);
    let t_min_s = time_at(i_min as f64 + off_min);
    let mut diagnostics = Vec::new();
    if i_max == bound_lo {
        diagnostics.push(PassageDiagnostic::MaxAtWindowEdge { time_s: t_max_s });
    }
    if i_min == bound_hi {
        diagnostics.push(PassageDiagnostic::MinAtWindowEdge { time_s: t_min_s });
    }
    let smoothing_width_s = 1.0 / settings.lowpass_cutoff_hz;
    if t_min_s - t_max_s < 1.5 * smoothing_width_s {
        diagnostics.push(PassageDiagnostic::AtSmoothingResolution {
            duration_s: t_min_s - t_max_s,
            smoothing_width_s,
        });
    }
    let l_c_m = record.speed_mps * (t_min_s - t_max_s);

    // (c) Post-passage dominant frequency.
    let post_start_s = t_min_s + settings.settling_fraction * (t_min_s - t_max_s);
    let post_end_s = settings
        .post_max_duration_s
        .map_or(end_s, |d| (post_start_s + d).min(end_s));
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

/// Which way [`walk`] goes from the drop.
#[derive(Clone, Copy)]
enum Direction {
    /// Towards earlier samples, while the velocity rises: to the stage's maximum.
    Back,
    /// Towards later samples, while the velocity falls: to the stage's minimum.
    Forward,
}

/// From `from`, walks towards `bound` (inclusive) along the drop's slope and returns the index
/// of the extremum reached: the maximum going [`Direction::Back`], the minimum going
/// [`Direction::Forward`]. The walk ends at the first sample that reverses by more than
/// `hysteresis` from the extremum so far, or at `bound`.
fn walk(v: &[f64], from: usize, bound: usize, direction: Direction, hysteresis: f64) -> usize {
    let (mut i, mut best) = (from, from);
    // Going back the maximum is sought (larger is better); going forward the minimum.
    let gain = |i: usize, best: usize| match direction {
        Direction::Back => v[i] - v[best],
        Direction::Forward => v[best] - v[i],
    };
    while i != bound {
        i = match direction {
            Direction::Back => i - 1,
            Direction::Forward => i + 1,
        };
        let g = gain(i, best);
        if g > 0.0 {
            best = i;
        } else if -g > hysteresis {
            break;
        }
    }
    best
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
