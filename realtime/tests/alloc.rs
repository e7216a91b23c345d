//! Proves the cycle path allocates nothing: a counting global allocator
//! counts allocations made by the measuring thread only.

use std::ops::ControlFlow;

use catenary_realtime::{FixedRateLoop, LoopConfig, RunUntil, SimClock, telemetry};

#[path = "../../tests/common/counting.rs"]
mod counting;

#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

/// Allocations made by `f` on this thread.
fn allocations_in<F: FnOnce()>(f: F) -> u64 {
    counting::allocations_in(f).0
}

const CYCLES: u64 = 100_000;

#[test]
fn counter_sees_allocations() {
    let n = allocations_in(|| {
        let v: Vec<u8> = Vec::with_capacity(16);
        std::hint::black_box(v);
    });
    assert_eq!(n, 1);
}

#[test]
fn loop_cycles_allocate_nothing() {
    let clock = SimClock::new();
    let work = clock.clone();
    let mut rt = FixedRateLoop::new(clock, LoopConfig::default()).expect("valid");
    let (tx, rx) = telemetry::channel::<u64>(256).expect("capacity");
    let n = allocations_in(|| {
        let summary = rt.run(RunUntil::Cycles(CYCLES), |c| {
            // Occasional overruns exercise the skip path too.
            work.advance_ns(if c.index % 1000 == 999 {
                2_500_000
            } else {
                10_000
            });
            tx.try_send(c.deadline_ns);
            if c.index % 64 == 0 {
                rx.drain(|v| {
                    std::hint::black_box(v);
                });
            }
            ControlFlow::Continue(())
        });
        std::hint::black_box(summary);
    });
    assert_eq!(n, 0, "allocations in {CYCLES} loop cycles");
    assert_eq!(rt.stats().cycles(), CYCLES);
    assert_eq!(rt.stats().overruns(), CYCLES / 1000);
}

#[test]
fn telemetry_try_send_allocates_nothing() {
    let (tx, rx) = telemetry::channel::<[u64; 4]>(1024).expect("capacity");
    let n = allocations_in(|| {
        for i in 0..CYCLES {
            tx.try_send([i; 4]); // fills, then drops
        }
        while rx.try_recv().is_some() {}
    });
    assert_eq!(n, 0, "allocations in {CYCLES} try_send");
    assert_eq!(tx.dropped(), CYCLES - 1024);
}
