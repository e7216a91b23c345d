//! Tests of the passage analysis on synthetic uplift histories with known answers.

use super::*;
use std::f64::consts::PI;

/// Train speed 350 km/h [m/s].
const SPEED_MPS: f64 = 350.0 / 3.6;
/// Span length \[m\].
const SPAN_M: f64 = 50.0;
/// Sampling rate \[Hz\], that of a simulation with a 0.1 ms step.
const FS_HZ: f64 = 10_000.0;
/// Record length \[s\].
const DURATION_S: f64 = 8.0;
/// Time the force passes the first observation point \[s\].
const T_PASS_S: f64 = 2.0;
/// Gaussian pulse width `s` [s]: the velocity extrema are at `t_pass ∓ s`.
const PULSE_WIDTH_S: f64 = 0.1;
/// Post-passage frequency \[Hz\].
const F_HZ: f64 = 3.0;

/// Deterministic xorshift64 generator, uniform in [-1, 1).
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

/// One synthetic observation point.
struct Synthetic {
    /// Time of passage (pulse centre) \[s\].
    pass_time_s: f64,
    /// Pulse amplitude `A` \[m\].
    pulse_m: f64,
    /// Post-passage oscillation amplitude \[m\].
    oscillation_m: f64,
    /// Its phase \[rad\].
    phase_rad: f64,
    /// Uniform noise amplitude as a fraction of `A` [-].
    noise_fraction: f64,
}

impl Synthetic {
    fn support() -> Self {
        Self {
            pass_time_s: T_PASS_S,
            pulse_m: 0.05,
            oscillation_m: 0.005,
            phase_rad: 0.0,
            noise_fraction: 0.0,
        }
    }

    /// A mid-span point, half a span later, with another amplitude and phase.
    fn mid_span() -> Self {
        Self {
            pass_time_s: T_PASS_S + 0.5 * SPAN_M / SPEED_MPS,
            pulse_m: 0.04,
            oscillation_m: 0.003,
            phase_rad: 1.9,
            noise_fraction: 0.0,
        }
    }

    fn noisy(self, noise_fraction: f64) -> Self {
        Self {
            noise_fraction,
            ..self
        }
    }

    /// Uplift `A·exp(−τ²/2s²)` (τ = t − t_pass) whose derivative
    /// `−A·τ/s²·exp(−τ²/2s²)` has its maximum at `t1 = t_pass − s` and its minimum at
    /// `t2 = t_pass + s` exactly, so `L_c = v·2s`; plus, switched on smoothly at
    /// `t_on = t2 + 0.3 s` (tanh ramp of 0.05 s, below 1e-5 at t2, so the extrema do not move),
    /// a sine of frequency `F_HZ` decaying at 0.5 1/s; plus uniform pseudo-noise.
    fn signal(&self) -> (Vec<f64>, Vec<f64>) {
        self.signal_seeded(0x2545_F491_4F6C_DD1D)
    }

    fn signal_seeded(&self, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let n = (DURATION_S * FS_HZ) as usize + 1;
        let s = PULSE_WIDTH_S;
        let t_on = self.pass_time_s + s + 0.3;
        let mut rng = XorShift(seed);
        let time: Vec<f64> = (0..n).map(|i| i as f64 / FS_HZ).collect();
        let uplift = time
            .iter()
            .map(|&t| {
                let tau = t - self.pass_time_s;
                let pulse = self.pulse_m * (-tau * tau / (2.0 * s * s)).exp();
                let ramp = 0.5 * (1.0 + ((t - t_on) / 0.05).tanh());
                let osc = self.oscillation_m
                    * ramp
                    * (-0.5 * (t - t_on)).exp()
                    * (2.0 * PI * F_HZ * (t - t_on) + self.phase_rad).sin();
                pulse + osc + self.noise_fraction * self.pulse_m * rng.next_unit()
            })
            .collect();
        (time, uplift)
    }

    fn analyse(&self, settings: &PassageSettings) -> Result<PassageReport, PassageError> {
        self.analyse_seeded(settings, 0x2545_F491_4F6C_DD1D)
    }

    fn analyse_seeded(
        &self,
        settings: &PassageSettings,
        seed: u64,
    ) -> Result<PassageReport, PassageError> {
        let (time, uplift) = self.signal_seeded(seed);
        analyse(
            &PassageRecord {
                time_s: &time,
                uplift_m: &uplift,
                pass_time_s: self.pass_time_s,
                speed_mps: SPEED_MPS,
                span_length_m: SPAN_M,
            },
            settings,
        )
    }
}

/// Exact `L_c = v·2s = 97.2222·0.2 = 19.4444 m`.
fn exact_l_c_m() -> f64 {
    SPEED_MPS * 2.0 * PULSE_WIDTH_S
}

fn check(report: &PassageReport, pass_time_s: f64, l_c_tol: f64, f_c_tol_hz: f64) {
    let l_c = exact_l_c_m();
    assert!(
        ((report.l_c_m - l_c) / l_c).abs() < l_c_tol,
        "L_c = {} m, expected {l_c} m",
        report.l_c_m
    );
    assert!(
        (report.f_c_hz - F_HZ).abs() < f_c_tol_hz,
        "f_c = {} Hz",
        report.f_c_hz
    );
    let t_tol_s = l_c_tol * 2.0 * PULSE_WIDTH_S;
    assert!((report.t_max_s - (pass_time_s - PULSE_WIDTH_S)).abs() < t_tol_s);
    assert!((report.t_min_s - (pass_time_s + PULSE_WIDTH_S)).abs() < t_tol_s);
}

#[test]
fn clean_pulse_gives_exact_passing_length_and_frequency() {
    let report = Synthetic::support()
        .analyse(&PassageSettings::default())
        .expect("report");
    check(&report, T_PASS_S, 0.01, 0.05);
    // Stages tile the record.
    assert_eq!(report.pre_passage.start_s, 0.0);
    assert_eq!(report.pre_passage.end_s, report.passing.start_s);
    assert_eq!(report.passing.end_s, report.post_passage.start_s);
    assert!((report.post_passage.end_s - DURATION_S).abs() < 1e-9);
    assert!((report.passing.duration_s() - 2.0 * PULSE_WIDTH_S).abs() < 0.002);
    // Spectrum window starts one passing duration after t_min.
    assert!((report.spectrum_window.start_s - (T_PASS_S + 3.0 * PULSE_WIDTH_S)).abs() < 0.003);
    // Peak uplift A at t_pass; velocity extrema ±A·e^{-1/2}/s = ±0.30327 m/s.
    assert!(
        (report.peak_uplift_m - 0.05).abs() < 1e-4,
        "{}",
        report.peak_uplift_m
    );
    assert!((report.peak_uplift_time_s - T_PASS_S).abs() < 0.002);
    let v_peak = 0.05 * (-0.5_f64).exp() / PULSE_WIDTH_S;
    assert!((report.velocity_max_mps - v_peak).abs() < 1e-3 * v_peak);
    assert!((report.velocity_min_mps + v_peak).abs() < 1e-3 * v_peak);
    assert_eq!(report.velocity_mps.len(), (DURATION_S * FS_HZ) as usize + 1);
    assert!(report.diagnostics.is_empty(), "{:?}", report.diagnostics);
    assert_eq!(report.spectrum_signal, SpectrumSignal::Velocity);
}

/// Settings for noisy records: the cut-off lowered to 7.5 Hz ≈ 1.5/(t_min − t_max).
///
/// The extrema of a smooth velocity pulse are flat, so their times are sensitive to the noise
/// left inside the low-pass band. Measured on this signal with ±5 % uniform noise at 10 kHz
/// over 24 seeds: the 20 Hz default gives L_c errors of 6.3 % rms (up to 14.9 %), 14 Hz
/// 2.8 % rms (up to 6.3 %), 7.5 Hz 0.6 % rms (up to 1.1 %, with a bias of +0.2 % on the clean
/// pulse). (With the old global-extremum search and with `drop_hysteresis_fraction` 0.05:
/// 5.7 % rms, up to 12.5 %, at 20 Hz; the same at 14 and 7.5 Hz.) At 1 kHz sampling (ten
/// times the noise density) the old search gave 8.4 % rms at 20 Hz and 3.8 % at 10 Hz.
fn noisy_settings() -> PassageSettings {
    PassageSettings {
        lowpass_cutoff_hz: 7.5,
        ..PassageSettings::default()
    }
}

#[test]
fn noisy_pulse_stays_within_two_percent() {
    let noisy = Synthetic::support().noisy(0.05);
    let report = noisy.analyse(&noisy_settings()).expect("report");
    check(&report, T_PASS_S, 0.02, 0.1);
    // Not a lucky seed: several noise realisations stay inside the tolerance.
    for seed in 1..=8_u64 {
        let report = noisy
            .analyse_seeded(&noisy_settings(), seed.wrapping_mul(0x9E37_79B9_7F4A_7C15))
            .expect("report");
        check(&report, T_PASS_S, 0.02, 0.1);
    }
    // The clean pulse through the lower cut-off: the filter bias stays well under 1 %.
    let clean = Synthetic::support()
        .analyse(&noisy_settings())
        .expect("report");
    check(&clean, T_PASS_S, 0.01, 0.05);
}

#[test]
fn mid_span_point_gives_the_same_values_and_combines() {
    let settings = PassageSettings::default();
    let support = Synthetic::support().analyse(&settings).expect("support");
    let mid = Synthetic::mid_span().analyse(&settings).expect("mid");
    check(&mid, Synthetic::mid_span().pass_time_s, 0.01, 0.05);
    let noisy_mid = Synthetic::mid_span()
        .noisy(0.05)
        .analyse(&noisy_settings())
        .expect("noisy mid");
    check(&noisy_mid, Synthetic::mid_span().pass_time_s, 0.02, 0.1);

    let combined = combine(&[support.clone(), mid.clone()]).expect("combined");
    assert_eq!(combined.points.len(), 2);
    assert_eq!(combined.points[0].l_c_m, support.l_c_m);
    assert_eq!(combined.points[1].f_c_hz, mid.f_c_hz);
    let mean = 0.5 * (support.l_c_m + mid.l_c_m);
    assert!((combined.l_c_m.mean - mean).abs() < 1e-12);
    assert_eq!(combined.l_c_m.median, combined.l_c_m.mean);
    assert!((combined.l_c_m.spread - (support.l_c_m - mid.l_c_m).abs()).abs() < 1e-12);
    assert!(combined.l_c_m.relative_spread < 0.01);
    assert!((combined.f_c_hz.median - F_HZ).abs() < 0.05);
    assert!(combined.f_c_hz.min <= combined.f_c_hz.max);
    assert_eq!(combine(&[]), Err(PassageError::NothingToCombine));
    let json = serde_json::to_string(&combined).expect("json");
    assert!(json.contains("\"l_c_m\":{\"mean\""), "{json}");
}

#[test]
fn uplift_spectrum_gives_the_same_frequency() {
    let settings = PassageSettings {
        spectrum_signal: SpectrumSignal::Uplift,
        ..PassageSettings::default()
    };
    let report = Synthetic::support().analyse(&settings).expect("report");
    assert!((report.f_c_hz - F_HZ).abs() < 0.05, "{}", report.f_c_hz);
    // The uplift amplitude near the window start is about 5 mm·e^{-0.5·0.1}; the Hann-windowed
    // amplitude of a decaying sine is lower, but in the millimetre range.
    assert!(report.f_c_amplitude > 1e-4 && report.f_c_amplitude < 5e-3);
}

#[test]
fn narrow_windows_are_diagnosed_not_rejected() {
    // W = 0.05·50/97.22 = 0.0257 s < s: both extrema fall outside and land on the window edges.
    let settings = PassageSettings {
        search_half_width_spans: 0.05,
        ..PassageSettings::default()
    };
    let report = Synthetic::support().analyse(&settings).expect("report");
    let d = &report.diagnostics;
    assert!(
        matches!(d[0], PassageDiagnostic::MaxAtWindowEdge { .. }),
        "{d:?}"
    );
    assert!(
        matches!(d[1], PassageDiagnostic::MinAtWindowEdge { .. }),
        "{d:?}"
    );
    assert!(report.l_c_m < exact_l_c_m());
}

#[test]
fn post_max_duration_limits_the_spectrum_window() {
    let settings = PassageSettings {
        post_max_duration_s: Some(3.0),
        ..PassageSettings::default()
    };
    let report = Synthetic::support().analyse(&settings).expect("report");
    assert!((report.spectrum_window.duration_s() - 3.0).abs() < 0.002);
    assert!((report.f_c_hz - F_HZ).abs() < 0.05, "{}", report.f_c_hz);
}

fn record<'a>(time: &'a [f64], uplift: &'a [f64], pass_time_s: f64) -> PassageRecord<'a> {
    PassageRecord {
        time_s: time,
        uplift_m: uplift,
        pass_time_s,
        speed_mps: SPEED_MPS,
        span_length_m: SPAN_M,
    }
}

#[test]
fn invalid_records_are_rejected() {
    let s = PassageSettings::default();
    let (time, uplift) = Synthetic::support().signal();
    assert!(matches!(
        analyse(&record(&time[..10], &uplift[..10], 0.005), &s),
        Err(PassageError::TooShort { len: 10, .. })
    ));
    assert!(matches!(
        analyse(&record(&time, &uplift[1..], T_PASS_S), &s),
        Err(PassageError::LengthMismatch { .. })
    ));
    let mut bad_time = time.clone();
    bad_time[100] += 0.5e-3;
    assert!(matches!(
        analyse(&record(&bad_time, &uplift, T_PASS_S), &s),
        Err(PassageError::NonUniformTime { index: 100, .. })
    ));
    let reversed: Vec<f64> = time.iter().rev().copied().collect();
    assert!(matches!(
        analyse(&record(&reversed, &uplift, T_PASS_S), &s),
        Err(PassageError::NonUniformTime { .. })
    ));
    let mut bad_uplift = uplift.clone();
    bad_uplift[7] = f64::NAN;
    assert_eq!(
        analyse(&record(&time, &bad_uplift, T_PASS_S), &s),
        Err(PassageError::NonFinite {
            signal: "uplift_m",
            index: 7
        })
    );
    assert!(matches!(
        analyse(&record(&time, &uplift, DURATION_S + 1.0), &s),
        Err(PassageError::PassOutsideRecord { .. })
    ));
    let mut slow = record(&time, &uplift, T_PASS_S);
    slow.speed_mps = 0.0;
    assert!(matches!(
        analyse(&slow, &s),
        Err(PassageError::InvalidValue {
            name: "speed_mps",
            ..
        })
    ));
}

#[test]
fn records_without_a_visible_passage_are_rejected() {
    let s = PassageSettings::default();
    let (time, uplift) = Synthetic::support().signal();
    // Flat record: zero velocity everywhere.
    let flat = vec![0.01; time.len()];
    assert!(matches!(
        analyse(&record(&time, &flat, T_PASS_S), &s),
        Err(PassageError::NoPassage { .. })
    ));
    // A force that pulls down instead of up: the velocity first drops, then rises after the
    // passage.
    let inverted: Vec<f64> = uplift.iter().map(|u| -u).collect();
    assert!(matches!(
        analyse(&record(&time, &inverted, T_PASS_S), &s),
        Err(PassageError::NoDropAtPass { .. })
    ));
    // Passage at the very end of the record: the uplift there is the decaying oscillation.
    let end = *time.last().expect("time");
    let at_end = analyse(&record(&time, &uplift, end), &s);
    assert!(
        matches!(at_end, Err(PassageError::PostPassageTooShort { .. })),
        "{at_end:?}"
    );
    // A search window narrower than a sample.
    let tiny = PassageSettings {
        search_half_width_spans: 1e-6,
        ..s
    };
    assert!(matches!(
        analyse(&record(&time, &uplift, T_PASS_S), &tiny),
        Err(PassageError::SearchWindowTooShort { stage: "drop", .. })
    ));
    // Record cut 1 s after the passage: less than 1/0.5 Hz = 2 s after t_min + margin.
    let cut = (T_PASS_S + 1.0) as usize * FS_HZ as usize;
    assert!(matches!(
        analyse(&record(&time[..cut], &uplift[..cut], T_PASS_S), &s),
        Err(PassageError::PostPassageTooShort { .. })
    ));
}

#[test]
fn sampling_and_settings_are_checked() {
    // 30 Hz sampling: the 20 Hz cut-off is above Nyquist.
    let time: Vec<f64> = (0..300).map(|i| i as f64 / 30.0).collect();
    let uplift: Vec<f64> = time
        .iter()
        .map(|t| (-(t - 4.0) * (t - 4.0)).exp())
        .collect();
    let s = PassageSettings::default();
    assert!(matches!(
        analyse(&record(&time, &uplift, 4.0), &s),
        Err(PassageError::CutoffAboveNyquist { .. })
    ));
    // 100 Hz sampling and a band above its Nyquist frequency: no spectral peak.
    let time: Vec<f64> = (0..2000).map(|i| i as f64 / 100.0).collect();
    let uplift: Vec<f64> = time
        .iter()
        .map(|t| 0.05 * (-(t - 5.0) * (t - 5.0) / 0.18).exp())
        .collect();
    let high = PassageSettings {
        band_min_hz: 60.0,
        band_max_hz: 70.0,
        ..s
    };
    assert!(matches!(
        analyse(&record(&time, &uplift, 5.0), &high),
        Err(PassageError::NoDominantFrequency { .. })
    ));
    let (time, uplift) = Synthetic::support().signal();
    for (bad, name) in [
        (
            PassageSettings {
                lowpass_order: 0,
                ..s
            },
            "lowpass_order",
        ),
        (
            PassageSettings {
                lowpass_cutoff_hz: -1.0,
                ..s
            },
            "lowpass_cutoff_hz",
        ),
        (
            PassageSettings {
                band_max_hz: 0.1,
                ..s
            },
            "band_max_hz",
        ),
        (
            PassageSettings {
                settling_fraction: f64::NAN,
                ..s
            },
            "settling_fraction",
        ),
        (
            PassageSettings {
                post_max_duration_s: Some(0.0),
                ..s
            },
            "post_max_duration_s",
        ),
    ] {
        match analyse(&record(&time, &uplift, T_PASS_S), &bad) {
            Err(PassageError::InvalidValue { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn report_serialises_with_unit_suffixed_fields() {
    let report = Synthetic::support()
        .analyse(&PassageSettings::default())
        .expect("report");
    let json = serde_json::to_string(&report).expect("json");
    for key in [
        "\"l_c_m\"",
        "\"f_c_hz\"",
        "\"passing\":{\"start_s\"",
        "\"velocity_mps\":[",
    ] {
        assert!(json.contains(key), "{key}");
    }
}

#[test]
fn step_drop_passing_length_is_set_by_the_cutoff() {
    // Uplift tent 0.05·max(0, 1 − |t − 2|/0.5): the velocity jumps from +0.1 to −0.1 m/s at
    // t_pass = 2 s. The smoothed step's overshoot and undershoot are 1/f_cut apart
    // (measured 0.992/f_cut for this filter), so L_c ≈ v/f_cut comes from the smoothing alone.
    let time: Vec<f64> = (0..80_001).map(|i| i as f64 / FS_HZ).collect();
    let uplift: Vec<f64> = time
        .iter()
        .map(|&t| {
            let tent = 0.05 * (1.0 - (t - 2.0).abs() / 0.5).max(0.0);
            let ramp = 1.0 - (-(t - 2.6).max(0.0) * 20.0).exp();
            tent + 0.003 * ramp * (2.0 * PI * F_HZ * (t - 2.6)).sin()
        })
        .collect();
    for cutoff_hz in [20.0, 10.0] {
        let settings = PassageSettings {
            lowpass_cutoff_hz: cutoff_hz,
            ..PassageSettings::default()
        };
        let r = analyse(&record(&time, &uplift, 2.0), &settings).expect("report");
        let duration_s = r.passing.duration_s();
        assert!(
            (duration_s * cutoff_hz - 0.99).abs() < 0.02,
            "{cutoff_hz} Hz: {duration_s} s"
        );
        assert!((r.l_c_m - SPEED_MPS * duration_s).abs() < 1e-9);
        // Symmetric about the passage: zero-phase smoothing.
        assert!((r.t_max_s + r.t_min_s - 4.0).abs() < 1e-4);
    }
}

/// A tent passage (velocity step at `t_pass`) with a dropper-passing ripple of period
/// `RIPPLE_S` before and after it whose peaks are as high as the approach maximum: the stage is
/// the drop through the passage, whatever the ripple's phase, and the same at 1 and 10 kHz.
#[test]
fn ripple_peaks_as_high_as_the_approach_do_not_move_the_stage() {
    const RIPPLE_S: f64 = 0.1;
    let signal = |fs_hz: f64, phase: f64| -> (Vec<f64>, Vec<f64>) {
        let n = (DURATION_S * fs_hz) as usize + 1;
        let time: Vec<f64> = (0..n).map(|i| i as f64 / fs_hz).collect();
        let uplift = time
            .iter()
            .map(|&t| {
                let tent = 0.03 * (1.0 - (t - T_PASS_S).abs() / 0.5).max(0.0);
                // ±0.05 m/s of velocity ripple over the ±0.06 m/s of the tent's slopes, for
                // 1 s either side of the passage; velocity peaks up to 0.11 m/s, the same
                // before and at the passage.
                let envelope = (1.0 - (t - T_PASS_S).abs()).max(0.0);
                let w = 2.0 * PI / RIPPLE_S;
                let ripple = 0.03 / w * envelope * (w * (t - T_PASS_S) + phase).sin();
                let ramp = 1.0 - (-(t - 2.6).max(0.0) * 20.0).exp();
                tent + ripple + 0.003 * ramp * (2.0 * PI * F_HZ * (t - 2.6)).sin()
            })
            .collect();
        (time, uplift)
    };
    let settings = PassageSettings::default();
    for k in 0..8 {
        let phase = k as f64 * PI / 4.0;
        let mut stages = Vec::new();
        for fs_hz in [1_000.0, 10_000.0] {
            let (time, uplift) = signal(fs_hz, phase);
            let r = analyse(&record(&time, &uplift, T_PASS_S), &settings).expect("report");
            // The stage is the one monotone fall through the passage: the smoothed step (one
            // smoothing width, 0.05 s at 20 Hz) stretched by the ripple's flank where the two
            // fall together, at most by one ripple period. It never runs over a ripple
            // reversal to the next peak (the old global-extremum search did: 0.1 s and more).
            let (t_max, t_min) = (r.t_max_s, r.t_min_s);
            assert!(
                t_max > T_PASS_S - RIPPLE_S && t_max < T_PASS_S,
                "{fs_hz} Hz, phase {phase}: stage {:?}",
                r.passing
            );
            assert!(
                t_min > T_PASS_S && t_min < T_PASS_S + RIPPLE_S,
                "{fs_hz} Hz, phase {phase}: stage {:?}",
                r.passing
            );
            assert!(
                (0.045..RIPPLE_S + 0.055).contains(&r.passing.duration_s()),
                "{fs_hz} Hz, phase {phase}: stage {:?}",
                r.passing
            );
            // No reversal inside the stage (5 % of the drop allowed for round-off). The old
            // search (global extrema of one-span windows) failed this at four of the eight
            // phases (measured): it started the stage at the previous ripple peak at phase 0,
            // ended it at the next trough at phase π (rises of 27 % of the drop inside the
            // stage), and 12.5 % at 5π/4 and 7π/4.
            let (i0, i1) = ((t_max * fs_hz).ceil() as usize, (t_min * fs_hz) as usize);
            let v = &r.velocity_mps[i0..=i1];
            let drop = r.velocity_max_mps - r.velocity_min_mps;
            let mut lowest = f64::INFINITY;
            for &x in v {
                lowest = lowest.min(x);
                assert!(
                    x - lowest <= 0.05 * drop,
                    "{fs_hz} Hz, phase {phase}: a reversal of {} m/s inside {:?}",
                    x - lowest,
                    r.passing
                );
            }
            stages.push((t_max, t_min));
        }
        // The sampling rate (as a mesh or a time step would) does not move the stage.
        let ((a0, b0), (a1, b1)) = (stages[0], stages[1]);
        assert!(
            (a0 - a1).abs() < 2e-3 && (b0 - b1).abs() < 2e-3,
            "phase {phase}: {stages:?}"
        );
    }
}

/// The hysteresis walks through small reversals and leaves a clean stage as it is; its range
/// is checked.
#[test]
fn drop_hysteresis_is_applied_and_checked() {
    let with = |h: f64| PassageSettings {
        drop_hysteresis_fraction: h,
        ..PassageSettings::default()
    };
    let clean = Synthetic::support().analyse(&with(0.05)).expect("report");
    check(&clean, T_PASS_S, 0.01, 0.05);
    // The walks on a hand-made velocity: a drop through index 6, a small reversal on each
    // side (0.02 before, 0.05 after) and a larger one beyond.
    let v = [0.1, 1.0, 0.95, 0.97, 0.9, 0.5, 0.0, -0.5, -0.45, -0.6, -0.2];
    assert_eq!(walk(&v, 6, 0, Direction::Back, 0.0), 3);
    assert_eq!(walk(&v, 6, 0, Direction::Back, 0.03), 1);
    assert_eq!(walk(&v, 6, 10, Direction::Forward, 0.0), 7);
    assert_eq!(walk(&v, 6, 10, Direction::Forward, 0.1), 9);
    // Bounds are inclusive, and a walk still rising there ends on them.
    assert_eq!(walk(&v, 6, 4, Direction::Back, 0.0), 4);
    assert_eq!(walk(&v, 6, 6, Direction::Forward, 0.0), 6);
    for bad in [1.0, -0.1, f64::NAN] {
        assert!(matches!(
            with(bad).validate(),
            Err(PassageError::InvalidValue {
                name: "drop_hysteresis_fraction",
                ..
            })
        ));
    }
}
