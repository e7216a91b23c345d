//! Short run on the real monotonic clock. Prints the timing reports; asserts
//! no timing bound (the machines are shared and noisy).

use std::ops::ControlFlow;
use std::time::{Duration, Instant};

use catenary_realtime::{
    FixedRateLoop, LoopConfig, MonotonicClock, RtSetup, RunUntil, bare_sleep_loop, rt_check,
};

const PERIOD_NS: u64 = 1_000_000;
const CYCLES: u64 = 2_000;

#[test]
fn one_khz_for_two_thousand_cycles() {
    let check = rt_check::check();
    println!("rt_check:\n{check}\n");
    assert!(!check.items.is_empty());

    // Non-strict: on an unprivileged machine this only warns.
    let setup = RtSetup {
        fifo_priority: Some(10),
        ..RtSetup::default()
    };
    let outcome = setup.apply().expect("non-strict set-up never fails");
    println!("rt_setup:\n{outcome}\n");

    let config = LoopConfig {
        spin_margin_ns: 20_000,
        ..LoopConfig::with_period_ns(PERIOD_NS)
    };
    let mut rt = FixedRateLoop::new(MonotonicClock::new(), config).expect("valid");
    let mut acc = 0u64;
    let started = Instant::now();
    let summary = rt.run(RunUntil::Cycles(CYCLES), |c| {
        for i in 0..2_000u64 {
            acc = acc.wrapping_mul(31).wrapping_add(i ^ c.index);
        }
        ControlFlow::Continue(())
    });
    let loop_wall = started.elapsed();
    std::hint::black_box(acc);
    assert_eq!(summary.cycles, CYCLES);
    let report = rt.stats().report();
    println!("fixed-rate loop (spin margin 20 µs):\n{report}\n");

    let started = Instant::now();
    let bare = bare_sleep_loop(&MonotonicClock::new(), PERIOD_NS, CYCLES).expect("valid");
    let bare_wall = started.elapsed();
    println!("bare sleep loop:\n{}\n", bare.report());

    assert_eq!(report.cycles, CYCLES);
    assert_eq!(bare.cycles(), CYCLES);
    assert!(report.deviation.max_ns.is_some());
    // A lower bound only (no noise makes a loop early): both loops waited for their deadlines,
    // so CYCLES cycles on absolute deadlines span at least CYCLES − 1 periods. A loop that
    // did not sleep would take a fraction of that.
    let least = Duration::from_nanos((CYCLES - 1) * PERIOD_NS);
    println!("wall time: loop {loop_wall:?}, bare {bare_wall:?} (at least {least:?})");
    assert!(loop_wall >= least, "the loop ran {loop_wall:?}");
    assert!(bare_wall >= least, "the bare loop ran {bare_wall:?}");
}
