//! Force in against the simulated rig on the simulated clock, with an actuator delay the
//! uncompensated coupling does not take: the interface creates energy, and the supervisor's
//! created-power check (`max_created_power_w`) takes the emulator to the safe state, with
//! every command within the limits. With the check off the same run goes on: it creates
//! several times the energy and loses contact in several times the cycles of the compensated
//! run. With the delay compensated the run ends normally, well below the limit.

#[path = "common/emulator_fixture.rs"]
mod fixture;

use catenary::emulator::predictor::PredictorModel;
use catenary::emulator::record::CycleRecord;
use catenary::emulator::session::SessionOutcome;
use catenary::emulator::supervisor::SupervisorConfig;
use catenary::emulator::{Causality, Reason, State};
use catenary::rig::{ActuatorDynamics, RigConfig};
use fixture::{PERIOD_NS, emulator_with, limits, run_against_simulated_rig};

/// What a run left: the session's outcome, every record, the largest created power [W].
struct Run {
    outcome: SessionOutcome,
    records: Vec<CycleRecord>,
    largest_w: Option<f64>,
}

/// Runs the emulator against the simulated rig whose actuator has `delay_s` of delay (the
/// reference rig otherwise), compensated or not, with the created-power limit `max_w`.
fn run(delay_s: f64, compensated: bool, max_w: f64) -> Run {
    let dt = PERIOD_NS as f64 * 1e-9;
    let rig_config = RigConfig {
        actuator: ActuatorDynamics {
            delay_s,
            ..RigConfig::default().actuator
        },
        ..RigConfig::default()
    };
    let a = rig_config.actuator;
    let compensation = compensated.then_some(PredictorModel {
        delay_s: a.delay_s + dt,
        bandwidth_hz: a.bandwidth_hz,
        damping_ratio: a.damping_ratio,
        invert_lag: false,
    });
    let supervisor = SupervisorConfig {
        max_created_power_w: max_w,
        ..SupervisorConfig::default()
    };
    let mut emu = emulator_with(Causality::ForceIn, supervisor, compensation, limits());
    let (outcome, records) = run_against_simulated_rig(&mut emu, &rig_config);
    let largest_w = emu.created_power(0).largest_w();
    Run {
        outcome,
        records,
        largest_w,
    }
}

/// Every command inside the stroke, and its rate within the velocity limit.
fn assert_within_limits(records: &[CycleRecord]) {
    let l = limits();
    let dt = PERIOD_NS as f64 * 1e-9;
    for w in records.windows(2) {
        let (a, b) = (w[0].command.cw_height_m, w[1].command.cw_height_m);
        assert!(
            (l.cw_height_min_m..=l.cw_height_max_m).contains(&b),
            "{b} m"
        );
        assert!(
            ((b - a) / dt).abs() <= l.velocity_max_mps + 1e-9,
            "{a} → {b} m"
        );
    }
}

/// The largest measured force before the emulator left `Running` [N].
fn largest_force_running_n(records: &[CycleRecord]) -> f64 {
    records
        .iter()
        .filter(|r| r.state == State::Running)
        .map(|r| r.measurement.contact_force_n)
        .fold(0.0, f64::max)
}

/// Of the running cycles: the share without contact (measured force ≤ 0) and the interface
/// energy balance (rig − model) at the last one [J].
fn loss_and_balance(records: &[CycleRecord]) -> (f64, f64) {
    let running: Vec<_> = records
        .iter()
        .filter(|r| r.state == State::Running)
        .collect();
    let lost = running
        .iter()
        .filter(|r| r.measurement.contact_force_n <= 0.0)
        .count();
    let last = running.last().expect("the emulator ran");
    (
        lost as f64 / running.len() as f64,
        last.rig_energy_j - last.model_energy_j,
    )
}

/// The cycle at which the emulator left `Running`.
fn left_running_at(records: &[CycleRecord]) -> u64 {
    let first = records.iter().position(|r| r.state == State::Running);
    let first = first.expect("the emulator ran");
    records[first..]
        .iter()
        .find(|r| r.state != State::Running)
        .map_or(u64::MAX, |r| r.cycle)
}

const DELAY_S: f64 = 0.006;

#[test]
fn an_active_interface_ends_in_the_safe_state() {
    let limit_w = SupervisorConfig::default().max_created_power_w;
    let watched = run(DELAY_S, false, limit_w);
    let unwatched = run(DELAY_S, false, 0.0);
    let (at_w, at_u) = (
        left_running_at(&watched.records),
        left_running_at(&unwatched.records),
    );
    let (f_w, f_u) = (
        largest_force_running_n(&watched.records),
        largest_force_running_n(&unwatched.records),
    );
    let (loss_u, balance_u) = loss_and_balance(&unwatched.records);
    let reference = run(0.002, true, limit_w);
    let (loss_r, balance_r) = loss_and_balance(&reference.records);
    println!(
        "without the check: contact lost in {:.1} % of the running cycles, balance {balance_u:.1} J; \
         2 ms compensated: {:.2} %, {balance_r:.1} J",
        100.0 * loss_u,
        100.0 * loss_r
    );
    println!(
        "{:.0} ms uncompensated: with the check {:?} at cycle {at_w}, largest force {f_w:.0} N, \
         largest created power {:?} W; without it {:?} at cycle {at_u}, largest force {f_u:.0} N",
        DELAY_S * 1e3,
        watched.outcome.left_running,
        watched.largest_w,
        unwatched.outcome.left_running,
    );
    let left = watched.outcome.left_running.expect("left running");
    assert_eq!((left.1, left.2), (State::Safe, Reason::ActiveInterface));
    assert!(watched.largest_w.unwrap() > limit_w);
    // Without the check the coupling goes on creating energy and bouncing: far more energy
    // created and far more contact lost than with the delay compensated.
    assert!(
        unwatched
            .outcome
            .left_running
            .is_none_or(|l| l.2 != Reason::ActiveInterface)
    );
    assert!(at_w < at_u, "{at_w} vs {at_u}");
    assert!(
        balance_r < 0.0 && balance_u < 3.0 * balance_r,
        "{balance_u} vs {balance_r} J"
    );
    assert!(loss_u > 2.0 * loss_r, "{loss_u} vs {loss_r}");
    assert_within_limits(&unwatched.records);
    // The safe state ramps the command; nothing left the limits on the way.
    assert_within_limits(&watched.records);
    let last = watched.records.last().unwrap();
    assert!(last.state.is_safe_or_fault() || last.state == State::Stopped);
}

#[test]
fn a_compensated_delay_runs_to_the_end_well_below_the_limit() {
    let limit_w = SupervisorConfig::default().max_created_power_w;
    let r = run(0.002, true, limit_w);
    println!(
        "2 ms compensated: largest created power {:?} W",
        r.largest_w
    );
    assert_eq!(
        (r.outcome.state, r.outcome.reason),
        (State::Stopped, Reason::EndOfRun)
    );
    assert!(r.largest_w.unwrap() < 0.5 * limit_w, "{:?}", r.largest_w);
    assert_within_limits(&r.records);
}
