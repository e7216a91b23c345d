//! Proves the emulator's cycle allocates nothing: 10⁵ cycles of the loop (poll, model step,
//! supervisor, compensation, limits, send) with the simulated rig over loopback, under a
//! counting global allocator that counts this thread's allocations only.

use catenary::emulator::config::EmulateSpec;
use catenary::emulator::session::{SessionOptions, run_session};
use catenary::emulator::{CycleRecord, setup};
use catenary::modal::reduce;
use catenary_bridges::Link;
use catenary_bridges::loopback::{self, FaultConfig};
use catenary_realtime::{FixedRateLoop, LoopConfig, SimClock};
use std::path::Path;

#[path = "common/counting.rs"]
mod counting;

#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

/// Runs a session of `cycles` cycles; returns (allocations during the session, cycles run,
/// cycles running, final position).
fn session_allocations(cycles: u64) -> (u64, u64, u64, f64) {
    // The EN 50318 line shortened to 8 spans, at 20 km/h so 10⁵ cycles stay on the line.
    let spec = EmulateSpec {
        rate_hz: 2000.0,
        duration_s: Some(60.0),
        max_hz: 30.0,
        arm_cycles: 100,
        speed_profile: vec![catenary::emulator::speed::SpeedPoint {
            time_s: 0.0,
            speed_kmh: 20.0,
        }],
        ..EmulateSpec::default()
    };
    let mut e = spec.resolve(Path::new("<test>")).unwrap();
    e.run.line.span_lengths_m.truncate(8);
    e.run.line.element_length_m = 1.0;
    e.run.trailing_start_m = 10.0;
    let model = reduce(&e.run.line, e.spec.max_hz).unwrap();
    let mut emu = setup::emulator(&e, &model).unwrap();
    let mut rigs = setup::rigs(&e, &emu).unwrap();
    let (mut a, mut b) = loopback::pair(16, FaultConfig::NONE).unwrap();
    a.open().unwrap();
    b.open().unwrap();
    let mut links = [a];
    let mut rt =
        FixedRateLoop::new(SimClock::new(), LoopConfig::with_period_ns(e.period_ns())).unwrap();
    let mut last = CycleRecord::default();
    let mut running = 0u64;
    let (allocations, outcome) = counting::allocations_in(|| {
        run_session(
            &mut rt,
            &mut emu,
            &mut links,
            SessionOptions {
                arm_cycles: 100,
                safe_hold_cycles: 1000,
                max_cycles: cycles,
                start_timeout_cycles: cycles,
                operator_start: false,
            },
            |now| {
                let cmd = b.poll_latest().message();
                let mut m = rigs[0].step(cmd.as_ref());
                m.timestamp_ns = now;
                let _ = b.send(&m);
            },
            |records| {
                last = records[0];
                if records[0].state == catenary::emulator::State::Running {
                    running += 1;
                }
            },
        )
    });
    println!(
        "{} cycles ({running} running), final {:?}/{:?}, {allocations} allocations",
        outcome.cycles, outcome.state, outcome.reason
    );
    (allocations, outcome.cycles, running, last.x_m)
}

#[test]
fn emulator_cycles_allocate_nothing() {
    // The session allocates a fixed few buffers before its first cycle and its outcome after
    // the last: the same count for 10³ and 10⁵ cycles means none per cycle.
    let (short, _, _, _) = session_allocations(1_000);
    let (long, cycles, running, x) = session_allocations(100_000);
    assert!(cycles >= 100_000);
    assert!(running > 99_000, "{running}");
    assert!(x > 250.0, "the train moved: {x}");
    assert_eq!(long, short, "allocations grow with the cycle count");
    // Before the first cycle: the inputs, commands, records, answered flags and rig-rate
    // estimates; after the last: the outcome's link counters and rig rates.
    assert!(long <= 7, "{long}");
}
