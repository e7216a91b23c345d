//! The emulator in a simulated-clock loop over the loopback link: lifecycle, one test per
//! injected fault class (each must end in the safe or fault state within its configured number
//! of cycles, with every command inside the limits), and replay determinism.

use catenary::emulator::replay::replay;
use catenary::emulator::session::{SessionOptions, SessionOutcome, run_session};
use catenary::emulator::supervisor::SupervisorConfig;
use catenary::emulator::{Causality, CycleRecord, Reason, State};
use catenary_bridges::loopback::{self, FaultConfig, FaultSpec, RigEnd};
use catenary_bridges::{CommandMode, Link, RigCommand, RigMeasurement, StatusFlags};
use catenary_realtime::{FixedRateLoop, LoopConfig, SimClock};

#[path = "common/emulator_fixture.rs"]
mod fixture;
use fixture::{PERIOD_NS, emulator, limits, model};

/// A stand-in rig: echoes the commanded height as the actuator position and measures a force
/// that varies smoothly around the static force (a spring against the commanded motion).
struct EchoRig {
    end: RigEnd,
    seq: u64,
    last: Option<RigCommand>,
    status: StatusFlags,
    force_offset_n: f64,
    y0: Option<f64>,
}

impl EchoRig {
    fn cycle(&mut self, now_ns: u64) {
        if let Some(c) = self.end.poll_latest().message() {
            self.last = Some(c);
        }
        let c = self.last.unwrap_or_default();
        let y = c.cw_height_m;
        let y0 = *self.y0.get_or_insert(y);
        self.seq += 1;
        let m = RigMeasurement {
            seq: self.seq,
            timestamp_ns: now_ns,
            status: self.status,
            pantograph: 0,
            contact_force_n: 169.3 + self.force_offset_n - 2000.0 * (y - y0)
                + 20.0 * (now_ns as f64 * 1e-9 * 2.0 * std::f64::consts::PI * 3.0).sin(),
            head_displacement_m: if c.mode == CommandMode::ContactForce {
                0.001 * (now_ns as f64 * 1e-9 * 20.0).sin()
            } else {
                y - y0
            },
            actuator_position_m: y,
            ..RigMeasurement::default()
        };
        let _ = self.end.send(&m);
    }
}

/// An open loopback pair: the emulator's end and an [`EchoRig`] on the other.
fn echo_rig() -> (loopback::EmulatorEnd, EchoRig) {
    let (mut e, mut r) = loopback::pair(16, FaultConfig::NONE).unwrap();
    e.open().unwrap();
    r.open().unwrap();
    let rig = EchoRig {
        end: r,
        seq: 0,
        last: None,
        status: StatusFlags::VALID,
        force_offset_n: 0.0,
        y0: None,
    };
    (e, rig)
}

struct Outcome {
    session: SessionOutcome,
    records: Vec<CycleRecord>,
}

/// Runs a session; `fault_at` cycles after start, `inject` changes the rig or its link.
fn run(
    causality: Causality,
    supervisor: SupervisorConfig,
    cycles: u64,
    fault_at: u64,
    inject: impl Fn(&mut EchoRig),
) -> Outcome {
    let mut emu = emulator(causality, supervisor);
    let (e, mut rig) = echo_rig();
    let mut rt =
        FixedRateLoop::new(SimClock::new(), LoopConfig::with_period_ns(PERIOD_NS)).unwrap();
    let mut records = Vec::with_capacity(cycles as usize + 10);
    let mut k = 0u64;
    let mut links = [e];
    let session = run_session(
        &mut rt,
        &mut emu,
        &mut links,
        SessionOptions {
            arm_cycles: 20,
            safe_hold_cycles: 3000,
            max_cycles: cycles,
            start_timeout_cycles: cycles,
            operator_start: false,
        },
        |now| {
            if k == fault_at.saturating_add(20) {
                inject(&mut rig);
            }
            k += 1;
            rig.cycle(now);
        },
        |recs| records.extend_from_slice(recs),
    );
    Outcome { session, records }
}

/// Every command inside the limits, and the command rate within the velocity limit.
fn assert_within_limits(records: &[CycleRecord]) {
    let l = limits();
    let dt = PERIOD_NS as f64 * 1e-9;
    for w in records.windows(2) {
        let (a, b) = (&w[0].command, &w[1].command);
        match b.mode {
            CommandMode::CwHeight => {
                assert!(
                    (l.cw_height_min_m..=l.cw_height_max_m).contains(&b.cw_height_m),
                    "cycle {}: {}",
                    w[1].cycle,
                    b.cw_height_m
                );
                assert!(b.cw_velocity_mps.abs() <= l.velocity_max_mps + 1e-9);
                assert!(((b.cw_height_m - a.cw_height_m) / dt).abs() <= l.velocity_max_mps + 1e-9);
            }
            CommandMode::ContactForce => {
                assert!((0.0..=l.force_max_n).contains(&b.contact_force_n));
            }
        }
    }
}

/// Cycles from the fault to the first record in the safe or fault state.
fn cycles_to_safe(o: &Outcome, fault_at: u64) -> u64 {
    let start = 20 + fault_at;
    let first = o
        .records
        .iter()
        .find(|r| r.state.is_safe_or_fault())
        .unwrap_or_else(|| panic!("never left running: {:?}", o.session));
    assert!(
        first.cycle >= start,
        "left running at cycle {}, before the fault at cycle {start}: {:?}",
        first.cycle,
        o.session
    );
    first.cycle - start
}

fn check_fault(
    name: &str,
    inject: impl Fn(&mut EchoRig),
    want: (State, Reason),
    max_cycles_to_safe: u64,
) {
    let sup = SupervisorConfig::default();
    let fault_at = 400;
    let o = run(Causality::ForceIn, sup, 4000, fault_at, inject);
    let (_, state, reason) = o.session.left_running.expect("left running");
    assert_eq!((state, reason), want, "{name}");
    // The session's stop after the safe hold keeps the reason the run ended for.
    assert_eq!(
        (o.session.state, o.session.reason),
        (State::Stopped, want.1),
        "{name}: final state"
    );
    let n = cycles_to_safe(&o, fault_at);
    println!("{name}: {state:?}/{reason:?} after {n} cycles (bound {max_cycles_to_safe})");
    assert!(n <= max_cycles_to_safe, "{name}: {n} cycles");
    assert_within_limits(&o.records);
    // The command ramps to the safe height (the static height at the contact point) and holds.
    let last = o.records.last().unwrap();
    let x = last.x_m;
    let target = model().static_cw_height_m(x);
    assert!(
        (last.command.cw_height_m - target).abs() < 1e-9,
        "{name}: final command {} vs safe {}",
        last.command.cw_height_m,
        target
    );
    assert!(last.command.status.contains(StatusFlags::NOT_READY));
}

fn set(spec: FaultSpec) -> impl Fn(&mut EchoRig) {
    move |rig: &mut EchoRig| rig.end.set_faults(spec).unwrap()
}

#[test]
fn no_fault_runs_to_the_end_of_the_duration() {
    let o = run(
        Causality::ForceIn,
        SupervisorConfig::default(),
        20_000,
        u64::MAX,
        |_| {},
    );
    assert_eq!(o.session.state, State::Stopped);
    assert_eq!(o.session.reason, Reason::EndOfRun);
    // 5 s running at 2 kHz, plus the armed cycles and the final one.
    let running = o
        .records
        .iter()
        .filter(|r| r.state == State::Running)
        .count();
    assert_eq!(running, 9999);
    assert_within_limits(&o.records);
    // The model moved the CW (the force varies) and the train advanced 20 m/s × 5 s.
    let x0 = o.records[0].x_m;
    assert!((o.records.last().unwrap().x_m - x0 - 100.0).abs() < 1e-6);
    let spread = o
        .records
        .iter()
        .map(|r| r.model_output)
        .fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(y), b.max(y)));
    assert!(spread.1 - spread.0 > 1e-3, "{spread:?}");
    assert_eq!(o.records[0].state, State::Armed);
}

#[test]
fn dropped_messages_end_in_the_safe_state() {
    let spec = FaultSpec {
        drop_probability: 1.0,
        ..FaultSpec::NONE
    };
    let n = SupervisorConfig::default().stale_after_cycles;
    check_fault("drop", set(spec), (State::Safe, Reason::Stale), n + 1);
}

#[test]
fn corrupted_frames_end_in_the_safe_state() {
    let spec = FaultSpec {
        corrupt_probability: 1.0,
        ..FaultSpec::NONE
    };
    let n = SupervisorConfig::default().stale_after_cycles;
    check_fault("corrupt", set(spec), (State::Safe, Reason::Stale), n + 1);
}

#[test]
fn non_finite_values_end_in_the_fault_state() {
    let spec = FaultSpec {
        non_finite_probability: 1.0,
        ..FaultSpec::NONE
    };
    check_fault(
        "non-finite",
        set(spec),
        (State::Fault, Reason::NonFiniteInput),
        2,
    );
}

#[test]
fn duplicated_messages_end_in_the_safe_state() {
    let spec = FaultSpec {
        duplicate_probability: 1.0,
        ..FaultSpec::NONE
    };
    let s = SupervisorConfig::default();
    check_fault(
        "duplicate",
        set(spec),
        (State::Safe, Reason::LinkDegraded),
        2 * s.max_anomalies_per_window as u64 + 2,
    );
}

#[test]
fn reordered_messages_end_in_the_safe_state() {
    let spec = FaultSpec {
        reorder_probability: 1.0,
        ..FaultSpec::NONE
    };
    let s = SupervisorConfig::default();
    check_fault(
        "reorder",
        set(spec),
        (State::Safe, Reason::LinkDegraded),
        4 * s.max_anomalies_per_window as u64 + 4,
    );
}

#[test]
fn delayed_messages_end_in_the_safe_state() {
    let spec = FaultSpec {
        delay_messages: 30,
        ..FaultSpec::NONE
    };
    let s = SupervisorConfig::default();
    // The delay line first withholds every frame (stale), then delivers old ones (late).
    check_fault(
        "delay",
        set(spec),
        (State::Safe, Reason::Stale),
        s.stale_after_cycles + 1,
    );
}

#[test]
fn old_but_arriving_data_end_in_the_safe_state() {
    let spec = FaultSpec {
        delay_messages: 25,
        ..FaultSpec::NONE
    };
    let s = SupervisorConfig {
        stale_after_cycles: 40,
        ..SupervisorConfig::default()
    };
    let o = run(Causality::ForceIn, s, 4000, 400, set(spec));
    let (_, state, reason) = o.session.left_running.unwrap();
    assert_eq!((state, reason), (State::Safe, Reason::Late));
    let n = cycles_to_safe(&o, 400);
    assert!(n <= 25 + 2, "{n}");
    assert_within_limits(&o.records);
}

#[test]
fn rig_fault_flags_end_in_the_fault_state() {
    check_fault(
        "estop",
        |rig: &mut EchoRig| rig.status = StatusFlags::VALID | StatusFlags::ESTOP,
        (State::Fault, Reason::RigFault),
        2,
    );
}

#[test]
fn implausible_forces_end_in_the_fault_state() {
    check_fault(
        "implausible",
        |rig: &mut EchoRig| rig.force_offset_n = 5000.0,
        (State::Fault, Reason::ImplausibleInput),
        2,
    );
}

#[test]
fn model_divergence_ends_in_the_fault_state() {
    let s = SupervisorConfig {
        divergence_limit_m: 1e-4,
        ..SupervisorConfig::default()
    };
    let o = run(Causality::ForceIn, s, 4000, u64::MAX, |_| {});
    let (_, state, reason) = o.session.left_running.unwrap();
    assert_eq!((state, reason), (State::Fault, Reason::ModelDivergence));
    assert_within_limits(&o.records);
}

#[test]
fn displacement_in_causality_commands_forces_within_limits() {
    let o = run(
        Causality::DisplacementIn,
        SupervisorConfig::default(),
        6000,
        u64::MAX,
        |_| {},
    );
    assert_within_limits(&o.records);
    let running: Vec<_> = o
        .records
        .iter()
        .filter(|r| r.state == State::Running)
        .collect();
    assert!(running.len() > 5000);
    assert!(
        running
            .iter()
            .all(|r| r.command.mode == CommandMode::ContactForce)
    );
    let mean = running
        .iter()
        .map(|r| r.command.contact_force_n)
        .sum::<f64>()
        / running.len() as f64;
    // The stand-in rig's head does not follow the CW (a real pantograph would: the simulated
    // rig's fidelity is measured in docs/hil.md), so the head presses on or leaves the wire as
    // the static shape passes: a positive mean force below the static force.
    assert!(mean > 10.0 && mean < 169.3, "{mean}");
    // Then a drop: the force ramps to the safe force.
    let spec = FaultSpec {
        drop_probability: 1.0,
        ..FaultSpec::NONE
    };
    let o = run(
        Causality::DisplacementIn,
        SupervisorConfig::default(),
        4000,
        400,
        set(spec),
    );
    assert_eq!(o.session.left_running.unwrap().2, Reason::Stale);
    assert_eq!(o.records.last().unwrap().command.contact_force_n, 50.0);
    assert_within_limits(&o.records);
}

#[test]
fn replay_reproduces_every_output_bit_exactly() {
    let spec = FaultSpec {
        drop_probability: 0.02,
        duplicate_probability: 0.01,
        ..FaultSpec::NONE
    };
    let o = run(
        Causality::ForceIn,
        SupervisorConfig::default(),
        3000,
        100,
        set(spec),
    );
    let mut fresh = emulator(Causality::ForceIn, SupervisorConfig::default());
    let s = replay(&mut fresh, &o.records).unwrap();
    assert_eq!(s.records, o.records.len() as u64);
    assert_eq!(s.mismatches, 0, "{s:?}");
    // A changed input is noticed.
    let mut changed = o.records.clone();
    let k = changed
        .iter()
        .position(|r| r.cycle > 500 && r.measurement.seq > 0)
        .unwrap();
    changed[k].measurement.contact_force_n += 1.0;
    let mut fresh = emulator(Causality::ForceIn, SupervisorConfig::default());
    let s = replay(&mut fresh, &changed).unwrap();
    assert!(s.mismatches > 0);
    assert_eq!(s.first_mismatch_cycle, Some(changed[k].cycle));
}

/// Operator control on the simulated clock: with `operator_start` the session stays armed (far
/// beyond its start timeout and its cycle limit) until a start request; an early start (before
/// the arm time) and a second start are refused, a stop is accepted, and each answer comes with
/// the state it caused.
#[test]
fn an_operator_starts_and_stops_the_session() {
    use catenary::emulator::session::run_session_with_operator;
    use catenary_bridges::{OperatorPanel, OperatorRequest};
    let mut emu = emulator(Causality::ForceIn, SupervisorConfig::default());
    let (e, mut rig) = echo_rig();
    let panel = OperatorPanel::new(State::NAMES, Reason::NAMES);
    let desk = panel.clone();
    let mut rt =
        FixedRateLoop::new(SimClock::new(), LoopConfig::with_period_ns(PERIOD_NS)).unwrap();
    let mut links = [e];
    // (cycle of the request, request, expected answer, state named in the status after it)
    let script = [
        (5, OperatorRequest::Start, false, "armed"), // before the arm time
        (3000, OperatorRequest::Start, true, "running"), // long after the limits below
        (3100, OperatorRequest::Start, false, "running"),
        (3500, OperatorRequest::Stop, true, "stopped"),
    ];
    let mut pending = None;
    let mut answers = Vec::new();
    let mut k = 0u64;
    let session = run_session_with_operator(
        &mut rt,
        &mut emu,
        &mut links,
        SessionOptions {
            arm_cycles: 20,
            safe_hold_cycles: 3000,
            max_cycles: 1000,
            start_timeout_cycles: 100,
            operator_start: true,
        },
        Some(&panel),
        |now| {
            // The peer runs after the cycle answered: collect, then submit the next request.
            if let Some((ticket, want, state)) = pending {
                let got = desk
                    .answer_of(ticket)
                    .expect("answered in the cycle that took it");
                answers.push((got, want, desk.status().state.1, state));
                pending = None;
            }
            if let Some(&(_, req, want, state)) = script.iter().find(|s| s.0 == k) {
                pending = Some((desk.submit(req).unwrap(), want, state));
            }
            k += 1;
            rig.cycle(now);
        },
        |_| {},
    );
    assert_eq!(session.state, State::Stopped);
    assert_eq!(session.reason, Reason::Operator);
    assert_eq!(session.started_at, Some(3001));
    // Stopped in the cycle that took the stop (3501), the last one.
    assert_eq!(session.cycles, 3502);
    assert_eq!(answers.len(), script.len());
    for (got, want, state, want_state) in answers {
        assert_eq!((got, state), (want, want_state));
    }
    let s = desk.status();
    assert_eq!((s.state.1, s.reason.1), ("stopped", "operator"));
}
