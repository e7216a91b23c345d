//! The emulator and a rig in loops of their own, on the monotonic clock in two threads, as
//! `catenary emulate --link …` and `catenary rig --link …` run in two processes (here over the
//! loopback link; the transports' tests do the same across processes). The emulator waits,
//! armed, for a rig that starts late; the rig waits for the emulator's first command; each
//! ends on its own when the other is gone.

#[path = "common/emulator_fixture.rs"]
mod fixture;

use catenary::emulator::rig_session::{
    RigSessionEnd, RigSessionOptions, RigSessionOutcome, run_rig_session,
};
use catenary::emulator::session::{SessionOptions, SessionOutcome, run_session};
use catenary::emulator::supervisor::SupervisorConfig;
use catenary::emulator::{Causality, Reason, State};
use catenary::reference::en50318;
use catenary::rig::{self, RigConfig, SimulatedRig};
use catenary_bridges::Link;
use catenary_bridges::loopback::{self, EmulatorEnd, FaultConfig, RigEnd};
use catenary_realtime::{FixedRateLoop, LoopConfig, MonotonicClock};
use fixture::{PERIOD_NS, emulator};
use std::time::Duration;

const RATE_HZ: u64 = 1_000_000_000 / PERIOD_NS;

fn rig_options(connect_timeout_cycles: u64) -> RigSessionOptions {
    RigSessionOptions {
        connect_timeout_cycles,
        idle_stop_cycles: RATE_HZ / 5,
        max_cycles: 20 * RATE_HZ,
    }
}

fn make_rig(i: usize, first: &catenary_bridges::RigCommand) -> Result<SimulatedRig, String> {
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
        PERIOD_NS as f64 * 1e-9,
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
