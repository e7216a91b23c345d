//! A small emulator shared by the emulator integration tests: the EN 50318 line shortened to
//! six 55 m spans, 1 m elements, modes below 50 Hz, one pantograph at 20 m/s, 2 kHz.
#![allow(dead_code)]

use catenary::dynamics::Newmark;
use catenary::emulator::limits::CommandLimits;
use catenary::emulator::predictor::PredictorModel;
use catenary::emulator::record::CycleRecord;
use catenary::emulator::session::{SessionOptions, SessionOutcome, run_session};
use catenary::emulator::speed::SpeedProfile;
use catenary::emulator::supervisor::SupervisorConfig;
use catenary::emulator::{Causality, Emulator, EmulatorSettings};
use catenary::modal::ReducedModel;
use catenary::modal::line_modes::line_modes;
use catenary::modal::step::{ModalSettings, ModalStepper};
use catenary::reference::en50318;
use catenary::rig::{self, RigConfig, SimulatedRig};
use catenary::statics::prepare;
use catenary_bridges::Link;
use catenary_bridges::loopback::{self, FaultConfig};
use catenary_realtime::{FixedRateLoop, LoopConfig, SimClock};
use std::sync::OnceLock;

/// The loop period \[ns\] (2 kHz).
pub const PERIOD_NS: u64 = 500_000;

/// The reduced model (built once per test binary).
pub fn model() -> &'static ReducedModel {
    static M: OnceLock<ReducedModel> = OnceLock::new();
    M.get_or_init(|| {
        let mut line = en50318::line().unwrap();
        line.span_lengths_m = vec![55.0; 6];
        line.element_length_m = 1.0;
        let p = prepare(&line).unwrap();
        let modes = line_modes(&p.structure, 50.0).unwrap();
        ReducedModel::new(&line, &p.structure, &modes, 50.0).unwrap()
    })
}

/// The command limits.
pub fn limits() -> CommandLimits {
    CommandLimits {
        cw_height_min_m: 5.0,
        cw_height_max_m: 5.6,
        velocity_max_mps: 1.0,
        acceleration_max_mps2: 200.0,
        force_max_n: 500.0,
        force_rate_max_n_per_s: 2e5,
    }
}

/// The emulator of one pantograph at 40 m, running 5 s.
pub fn emulator(causality: Causality, supervisor: SupervisorConfig) -> Emulator<'static> {
    emulator_with(
        causality,
        supervisor,
        Some(PredictorModel {
            delay_s: 2.5e-3,
            bandwidth_hz: 40.0,
            damping_ratio: 0.7,
            invert_lag: false,
        }),
        limits(),
    )
}

/// [`emulator`] with the given compensation and command limits.
pub fn emulator_with(
    causality: Causality,
    supervisor: SupervisorConfig,
    compensation: Option<PredictorModel>,
    limits: CommandLimits,
) -> Emulator<'static> {
    let dt = PERIOD_NS as f64 * 1e-9;
    let speed = 20.0;
    let panto = en50318::case("single_320").unwrap().pantographs[0]
        .0
        .clone();
    let settings = ModalSettings::for_run(speed, dt, 55.0, Newmark::average_acceleration(dt));
    let stepper = ModalStepper::with_couplings(
        model(),
        &[(panto, 40.0, causality.coupling())],
        &[],
        settings,
    )
    .unwrap();
    Emulator::new(
        stepper,
        EmulatorSettings {
            period_ns: PERIOD_NS,
            causality,
            limits,
            supervisor,
            compensation,
            duration_s: 5.0,
            safe_cw_height_m: None,
            safe_force_n: 50.0,
        },
        SpeedProfile::constant(speed),
    )
    .unwrap()
}

/// Runs `emu` (force in) against the simulated rig of `rig_config` carrying the EN 50318
/// pantograph at the fixture's 20 m/s, over the loopback link on the simulated clock (at most
/// 20 000 cycles); the session's outcome and every record.
pub fn run_against_simulated_rig(
    emu: &mut Emulator<'_>,
    rig_config: &RigConfig,
) -> (SessionOutcome, Vec<CycleRecord>) {
    let dt = PERIOD_NS as f64 * 1e-9;
    let (mut e, mut r) = loopback::pair(16, FaultConfig::NONE).unwrap();
    e.open().unwrap();
    r.open().unwrap();
    let panto = en50318::case("single_320").unwrap().pantographs[0]
        .0
        .clone();
    let mut rig: Option<SimulatedRig> = None;
    let mut rt =
        FixedRateLoop::new(SimClock::new(), LoopConfig::with_period_ns(PERIOD_NS)).unwrap();
    let mut records = Vec::new();
    let options = SessionOptions {
        arm_cycles: 50,
        safe_hold_cycles: 10,
        max_cycles: 20_000,
        start_timeout_cycles: 1_000,
        operator_start: false,
    };
    let mut links = [e];
    let outcome = run_session(
        &mut rt,
        emu,
        &mut links,
        options,
        |now| {
            let command = r.poll_latest().message();
            if rig.is_none()
                && let Some(c) = &command
            {
                rig = Some(
                    SimulatedRig::new(
                        &panto,
                        20.0,
                        dt,
                        rig_config,
                        rig::Causality::ForceInDisplacementOut,
                        c.cw_height_m,
                    )
                    .unwrap(),
                );
            }
            if let Some(rig) = rig.as_mut() {
                let mut m = rig.step(command.as_ref());
                m.timestamp_ns = now;
                r.send(&m).unwrap();
            }
        },
        |recs| records.extend_from_slice(recs),
    );
    (outcome, records)
}
