//! The emulator and a rig in loops of their own, on the monotonic clock in two threads, as
//! `catenary emulate --link …` and `catenary rig --link …` run in two processes (here over the
//! loopback link; the transports' tests do the same across processes). The emulator waits,
//! armed, for a rig that starts late; the rig waits for the emulator's first command; each
//! ends on its own when the other is gone. A rig stopped by its operator reports an emergency
//! stop; a rig at another rate than the emulator's is told by the rate each side sees.

#[path = "common/emulator_fixture.rs"]
mod fixture;

use catenary::emulator::rig_session::{
    RigSessionEnd, RigSessionOptions, RigSessionOutcome, run_rig_session, run_rig_session_until,
};
use catenary::emulator::session::{SessionOptions, SessionOutcome, run_session};
use catenary::emulator::supervisor::SupervisorConfig;
use catenary::emulator::{Causality, Reason, State};
use catenary::reference::en50318;
use catenary::rig::{self, RigConfig, SimulatedRig};
use catenary_bridges::Link;
use catenary_bridges::PeerRate;
use catenary_bridges::loopback::{self, EmulatorEnd, FaultConfig, RigEnd};
use catenary_realtime::{FixedRateLoop, LoopConfig, MonotonicClock};
use fixture::{PERIOD_NS, emulator};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

const RATE_HZ: u64 = 1_000_000_000 / PERIOD_NS;

fn rig_options(connect_timeout_cycles: u64) -> RigSessionOptions {
    RigSessionOptions {
        connect_timeout_cycles,
        idle_stop_cycles: RATE_HZ / 5,
        max_cycles: 20 * RATE_HZ,
        estop_cycles: 20,
    }
}

fn make_rig(i: usize, first: &catenary_bridges::RigCommand) -> Result<SimulatedRig, String> {
    make_rig_at(PERIOD_NS, i, first)
}

/// The rig of channel `i`, stepped every `period_ns`.
fn make_rig_at(
    period_ns: u64,
    i: usize,
    first: &catenary_bridges::RigCommand,
) -> Result<SimulatedRig, String> {
    let panto = en50318::case("single_320").unwrap().pantographs[0]
        .0
        .clone();
    // The rig's stroke around the commanded height.
    let config = RigConfig {
        stroke_min_m: first.cw_height_m - 0.3,
        stroke_max_m: first.cw_height_m + 0.3,
        ..RigConfig::default()
    };
    SimulatedRig::new(
        &panto,
        20.0,
        period_ns as f64 * 1e-9,
        &config,
        rig::Causality::ForceInDisplacementOut,
        first.cw_height_m,
    )
    .map(|r| r.with_pantograph_index(i as u32))
    .map_err(|e| e.to_string())
}

fn run_emulator(mut link: EmulatorEnd, options: SessionOptions) -> SessionOutcome {
    // This test is about the sessions, not the timing of this shared machine: the supervisor
    // tolerates a 200 ms stall of either thread (the defaults trip after a few ms).
    let tolerant = SupervisorConfig {
        stale_after_cycles: 400,
        max_input_age_cycles: 400,
        anomaly_window_cycles: 400,
        max_anomalies_per_window: 400.0,
        ..SupervisorConfig::default()
    };
    let mut emu = emulator(Causality::ForceIn, tolerant);
    let mut rt = FixedRateLoop::new(MonotonicClock, LoopConfig::with_period_ns(PERIOD_NS)).unwrap();
    link.open().unwrap();
    let mut links = [link];
    run_session(&mut rt, &mut emu, &mut links, options, |_| {}, |_| {})
}

fn run_rig(mut link: RigEnd, options: RigSessionOptions) -> RigSessionOutcome {
    let mut rt = FixedRateLoop::new(MonotonicClock, LoopConfig::with_period_ns(PERIOD_NS)).unwrap();
    link.open().unwrap();
    let mut links = [link];
    run_rig_session(&mut rt, &mut links, options, make_rig).unwrap()
}

/// As [`run_rig`], at `period_ns`, ending with an emergency stop when `stop` is set.
fn run_rig_until(
    mut link: RigEnd,
    options: RigSessionOptions,
    period_ns: u64,
    stop: &AtomicBool,
) -> RigSessionOutcome {
    let mut rt = FixedRateLoop::new(MonotonicClock, LoopConfig::with_period_ns(period_ns)).unwrap();
    link.open().unwrap();
    let mut links = [link];
    run_rig_session_until(&mut rt, &mut links, options, stop, |i, c| {
        make_rig_at(period_ns, i, c)
    })
    .unwrap()
}

fn session_options() -> SessionOptions {
    SessionOptions {
        arm_cycles: 100,
        safe_hold_cycles: RATE_HZ / 10,
        max_cycles: 20 * RATE_HZ,
        start_timeout_cycles: 10 * RATE_HZ,
        operator_start: false,
    }
}

/// The rig's operator stops it in the middle of the run (Ctrl-C on `catenary rig`): the rig
/// reports an emergency stop, and the emulator leaves running for the fault state on it
/// (`rig_fault`) before the rig goes silent, not some cycles later on staleness.
#[test]
fn a_rig_stopped_by_its_operator_reports_an_emergency_stop() {
    let (e, r) = loopback::pair(1024, FaultConfig::NONE).unwrap();
    fixture::model();
    let stop = Arc::new(AtomicBool::new(false));
    let rig_stop = Arc::clone(&stop);
    let emulator = std::thread::spawn(move || run_emulator(e, session_options()));
    let rig = std::thread::spawn(move || {
        run_rig_until(r, rig_options(10 * RATE_HZ), PERIOD_NS, &rig_stop)
    });
    std::thread::sleep(Duration::from_secs(1));
    stop.store(true, Ordering::Release);
    let emu = emulator.join().unwrap();
    let rig = rig.join().unwrap();
    println!(
        "emulator: {} cycles, left running {:?}; rig: {} cycles, {:?}",
        emu.cycles, emu.left_running, rig.cycles, rig.end
    );
    assert_eq!(rig.end, RigSessionEnd::Interrupted);
    let (_, state, reason) = emu.left_running.expect("the emulator left running");
    assert_eq!((state, reason), (State::Fault, Reason::RigFault));
    assert_eq!(emu.state, State::Stopped);
    // The rig stopped well before the fixture's 5 s run would have ended.
    assert!(emu.cycles < 4 * RATE_HZ, "{} cycles", emu.cycles);
}

/// A rig at half the emulator's rate runs (the emulator holds every other measurement), and
/// each side sees the other's rate: the emulator 500 measurements per second, the rig 1 000
/// commands per second.
#[test]
fn a_rig_at_another_rate_is_told_by_both_sides() {
    let (e, r) = loopback::pair(1024, FaultConfig::NONE).unwrap();
    fixture::model();
    let never = AtomicBool::new(false);
    let emulator = std::thread::spawn(move || run_emulator(e, session_options()));
    let rig = run_rig_until(r, rig_options(10 * RATE_HZ), 2 * PERIOD_NS, &never);
    let emu = emulator.join().unwrap();
    let seen_by_emulator = emu.rig_messages_per_s[0].expect("long enough a run");
    let seen_by_rig = rig.emulator_messages_per_s[0].expect("long enough a run");
    let (emulator_hz, rig_hz) = (RATE_HZ as f64, RATE_HZ as f64 / 2.0);
    println!(
        "emulator {:?}/{:?}: the rig's {seen_by_emulator:.1} measurements/s; the rig: the \
         emulator's {seen_by_rig:.1} commands/s",
        emu.state, emu.reason
    );
    // Overruns of this shared machine's loops lower the figures by some per cent (8 % seen
    // with two builds running); the rates are a factor 2 apart.
    assert!(
        (seen_by_emulator / rig_hz - 1.0).abs() < 0.25,
        "{seen_by_emulator}"
    );
    assert!(
        (seen_by_rig / emulator_hz - 1.0).abs() < 0.25,
        "{seen_by_rig}"
    );
    let tol = PeerRate::DEFAULT_TOLERANCE;
    assert!(PeerRate::mismatch(seen_by_emulator, emulator_hz, tol));
    assert!(PeerRate::mismatch(seen_by_rig, rig_hz, tol));
}

#[test]
fn emulator_waits_for_a_late_rig_and_both_end_on_their_own() {
    // Room for a 100 ms stall of this shared machine in either loop.
    let (e, r) = loopback::pair(1024, FaultConfig::NONE).unwrap();
    let delay_cycles = RATE_HZ / 4;
    let options = SessionOptions {
        arm_cycles: 100,
        safe_hold_cycles: RATE_HZ,
        max_cycles: 20 * RATE_HZ,
        start_timeout_cycles: 10 * RATE_HZ,
        operator_start: false,
    };
    fixture::model(); // built before the clocks start
    let emulator = std::thread::spawn(move || run_emulator(e, options));
    std::thread::sleep(Duration::from_nanos(delay_cycles * PERIOD_NS));
    let rig = std::thread::spawn(move || run_rig(r, rig_options(10 * RATE_HZ)));
    let emu = emulator.join().unwrap();
    let rig = rig.join().unwrap();
    println!(
        "emulator: {} cycles, started at {:?}, {:?}/{:?}, left running {:?}, link {:?}",
        emu.cycles, emu.started_at, emu.state, emu.reason, emu.left_running, emu.links[0]
    );
    println!(
        "rig: {} cycles, {:?}, stepped {:?}, link {:?}",
        rig.cycles, rig.end, rig.stepped_cycles, rig.links[0]
    );
    // The emulator started only after the rig answered (not at the end of its arm time), and
    // ran the fixture's 5 s to the end. Cycles, not periods: a loaded machine makes the loop
    // skip periods, so the start cycle can be well below the rig's 500-period delay (249 seen
    // with two builds running); past the arm time is what a waiting emulator shows.
    let started = emu.started_at.expect("the rig answered");
    assert!(started > options.arm_cycles, "started at {started}");
    assert_eq!((emu.state, emu.reason), (State::Stopped, Reason::EndOfRun));
    assert_eq!(emu.left_running.map(|l| l.1), Some(State::Stopped));
    // No measurement lost, duplicated or rejected; the rig heard the emulator.
    let l = emu.links[0];
    assert_eq!(
        (l.gaps, l.dropped, l.duplicates, l.out_of_order),
        (0, 0, 0, 0)
    );
    assert_eq!(l.rejected.total(), 0);
    // Every measurement the rig sent while the emulator ran arrived (the newest of a cycle
    // delivered, the older ones superseded, none lost).
    assert!(
        l.received + l.superseded > 5 * RATE_HZ - RATE_HZ / 10,
        "{l:?}"
    );
    assert_eq!(rig.end, RigSessionEnd::EmulatorStopped);
    // Each side sees the other at its own rate (a loaded machine's overruns lower the figures
    // by some per cent; a rig at another rate is a factor off, the next tests).
    let rate_hz = RATE_HZ as f64;
    for seen in [emu.rig_messages_per_s[0], rig.emulator_messages_per_s[0]] {
        let seen = seen.expect("long enough a run");
        assert!((seen / rate_hz - 1.0).abs() < 0.5, "{seen} per s");
    }
    // Sends fail only once the emulator has stopped reading (the queue fills while the rig
    // waits out its idle time).
    assert!(
        rig.send_failures[0] <= rig_options(0).idle_stop_cycles,
        "{rig:?}"
    );
    assert_eq!(rig.rejected_commands, vec![0]);
    assert_eq!(rig.links[0].rejected.total(), 0);
    assert!(rig.stepped_cycles[0] >= l.received, "{rig:?}");
}

#[test]
fn an_emulator_without_a_rig_gives_up_without_running() {
    let (e, _r) = loopback::pair(16, FaultConfig::NONE).unwrap();
    let options = SessionOptions {
        arm_cycles: 100,
        safe_hold_cycles: RATE_HZ,
        max_cycles: 20 * RATE_HZ,
        start_timeout_cycles: RATE_HZ / 10,
        operator_start: false,
    };
    let emu = run_emulator(e, options);
    assert_eq!(emu.started_at, None);
    assert_eq!(emu.state, State::Stopped);
    // Nobody stopped it: the session gave up on the rig.
    assert_eq!(emu.reason, Reason::NoRig);
    assert!(emu.cycles <= RATE_HZ / 10 + 2, "{}", emu.cycles);
    assert_eq!(emu.links[0].received, 0);
}

#[test]
fn a_rig_without_an_emulator_never_steps_nor_sends() {
    let (_e, r) = loopback::pair(16, FaultConfig::NONE).unwrap();
    let rig = run_rig(r, rig_options(RATE_HZ / 10));
    assert_eq!(rig.end, RigSessionEnd::NeverConnected);
    assert_eq!(rig.stepped_cycles, vec![0]);
    assert_eq!(rig.links[0].sent, 0);
}
