//! Force in, with the simulated rig's actuator (2 ms delay, 40 Hz second order, ζ 0.7) in the
//! same loop on the simulated clock: the compensation's lag inversion (`invert_lag`) makes the
//! actuator tip follow the model's CW height where the delay prediction alone leaves it lagging,
//! and every set-point stays within the (here generous) command limits either way.

#[path = "common/emulator_fixture.rs"]
mod fixture;

use catenary::emulator::limits::CommandLimits;
use catenary::emulator::predictor::PredictorModel;
use catenary::emulator::record::CycleRecord;
use catenary::emulator::supervisor::SupervisorConfig;
use catenary::emulator::{Causality, Reason, State};
use catenary::rig::RigConfig;
use fixture::{PERIOD_NS, emulator_with, run_against_simulated_rig};

/// Generous limits: the test is about the lag, not about clipping.
fn limits() -> CommandLimits {
    CommandLimits {
        cw_height_min_m: 5.0,
        cw_height_max_m: 5.6,
        velocity_max_mps: 100.0,
        acceleration_max_mps2: 1e6,
        force_max_n: 500.0,
        force_rate_max_n_per_s: 2e5,
    }
}

/// Runs the emulator against a noiseless simulated rig; the running cycles' records.
fn run(invert_lag: bool) -> Vec<CycleRecord> {
    let dt = PERIOD_NS as f64 * 1e-9;
    let rig_config = RigConfig {
        load_cell_noise_std_n: 0.0,
        max_velocity_mps: 100.0,
        ..RigConfig::default()
    };
    let a = rig_config.actuator;
    let compensation = PredictorModel {
        delay_s: a.delay_s + dt,
        bandwidth_hz: a.bandwidth_hz,
        damping_ratio: a.damping_ratio,
        invert_lag,
    };
    let mut emu = emulator_with(
        Causality::ForceIn,
        SupervisorConfig::default(),
        Some(compensation),
        limits(),
    );
    let (outcome, records) = run_against_simulated_rig(&mut emu, &rig_config);
    assert_eq!(
        (outcome.state, outcome.reason),
        (State::Stopped, Reason::EndOfRun)
    );
    records
        .into_iter()
        .filter(|c| c.state == State::Running)
        .collect()
}

/// RMS over the run of the measured tip position minus the model's CW height of the same
/// cycle (the compensation aims the tip at that height), after the first 0.1 s.
fn tracking_error_m(records: &[CycleRecord]) -> f64 {
    let e: Vec<f64> = records[200..]
        .iter()
        .map(|r| r.measurement.actuator_position_m - r.model_output)
        .collect();
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

#[test]
fn the_inverted_lag_puts_the_tip_on_the_cw_height() {
    let plain = run(false);
    let inverted = run(true);
    let (e_plain, e_inv) = (tracking_error_m(&plain), tracking_error_m(&inverted));
    println!("tip − CW rms: plain {e_plain:.3e} m, lag inverted {e_inv:.3e} m");
    assert!(e_plain > 1e-5, "the CW must move: {e_plain:e}");
    assert!(e_inv < 0.1 * e_plain, "{e_inv:e} vs {e_plain:e}");
    // Every set-point inside the stroke, and its rate within the velocity limit.
    let l = limits();
    let dt = PERIOD_NS as f64 * 1e-9;
    for w in inverted.windows(2) {
        let (a, b) = (w[0].command.cw_height_m, w[1].command.cw_height_m);
        assert!((l.cw_height_min_m..=l.cw_height_max_m).contains(&b));
        assert!(((b - a) / dt).abs() <= l.velocity_max_mps + 1e-9);
    }
}
