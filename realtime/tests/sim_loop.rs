//! Deterministic tests of the fixed-rate loop on the simulated clock.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};

use catenary_realtime::{
    Clock, CycleInfo, FixedRateLoop, LoopConfig, RunUntil, SimClock, StopReason, bare_loop,
    bare_sleep_loop,
};

const PERIOD_NS: u64 = 1_000_000;

fn sim_loop(config: LoopConfig) -> (FixedRateLoop<SimClock>, SimClock) {
    let clock = SimClock::starting_at_ns(5_000);
    let handle = clock.clone();
    (
        FixedRateLoop::new(clock, config).expect("valid config"),
        handle,
    )
}

#[test]
fn deadlines_on_grid_with_zero_deviation() {
    let (mut rt, clock) = sim_loop(LoopConfig::with_period_ns(PERIOD_NS));
    let mut seen = Vec::new();
    let summary = rt.run(RunUntil::Cycles(20), |c| {
        clock.advance_ns(300_000);
        seen.push(*c);
        ControlFlow::Continue(())
    });
    assert_eq!(summary.cycles, 20);
    assert_eq!(summary.reason, StopReason::CycleLimit);
    let start = rt.start_ns().expect("started");
    assert_eq!(start, 5_000 + PERIOD_NS); // default start delay: one period
    for (k, c) in seen.iter().enumerate() {
        let k = k as u64;
        assert_eq!(c.index, k);
        assert_eq!(c.period_index, k);
        assert_eq!(c.deadline_ns, start + k * PERIOD_NS);
        assert_eq!(c.wake_ns, c.deadline_ns);
        assert_eq!(c.deviation_ns, 0);
        assert_eq!(c.skipped, 0);
    }
    let report = rt.stats().report();
    assert_eq!(report.cycles, 20);
    assert_eq!(report.deviation.max_ns, Some(0));
    assert_eq!(report.compute.min_ns, Some(300_000));
    assert_eq!(report.compute.max_ns, Some(300_000));
    assert_eq!(report.overruns, 0);
}

#[test]
fn overrun_of_three_and_a_half_periods_skips_exactly_three() {
    let (mut rt, clock) = sim_loop(LoopConfig::with_period_ns(PERIOD_NS));
    let mut seen: Vec<CycleInfo> = Vec::new();
    rt.run(RunUntil::Cycles(10), |c| {
        let compute = if c.index == 4 {
            3 * PERIOD_NS + PERIOD_NS / 2
        } else {
            100_000
        };
        clock.advance_ns(compute);
        seen.push(*c);
        ControlFlow::Continue(())
    });
    let start = rt.start_ns().expect("started");
    // Slots 0..=4, then 5, 6, 7 skipped, then 8.. on the grid.
    let slots: Vec<u64> = seen.iter().map(|c| c.period_index).collect();
    assert_eq!(slots, [0, 1, 2, 3, 4, 8, 9, 10, 11, 12]);
    let after = &seen[5];
    assert_eq!(after.skipped, 3);
    assert_eq!(after.total_skipped, 3);
    assert_eq!(after.deadline_ns, start + 8 * PERIOD_NS);
    assert_eq!(after.deviation_ns, 0, "resumes on the grid, not late");
    // No burst: consecutive wakes after the overrun are one period apart.
    for pair in seen[5..].windows(2) {
        assert_eq!(pair[1].wake_ns - pair[0].wake_ns, PERIOD_NS);
        assert_eq!(pair[1].skipped, 0);
    }
    let stats = rt.stats();
    assert_eq!(stats.overruns(), 1);
    assert_eq!(stats.skipped_periods(), 3);
    assert_eq!(stats.compute().max_ns(), Some(3_500_000));
}

#[test]
fn ending_exactly_on_the_next_deadline_is_not_an_overrun() {
    let (mut rt, clock) = sim_loop(LoopConfig::with_period_ns(PERIOD_NS));
    rt.run(RunUntil::Cycles(5), |_| {
        clock.advance_ns(PERIOD_NS);
        ControlFlow::Continue(())
    });
    assert_eq!(rt.stats().overruns(), 0);
    assert_eq!(rt.stats().deviation().max_ns(), Some(0));
}

#[test]
fn stop_flag_and_break() {
    let (mut rt, _clock) = sim_loop(LoopConfig::default());
    let stop = AtomicBool::new(false);
    let summary = rt.run(RunUntil::Stop(&stop), |c| {
        if c.index == 9 {
            stop.store(true, Ordering::Release);
        }
        ControlFlow::Continue(())
    });
    assert_eq!((summary.cycles, summary.reason), (10, StopReason::StopFlag));

    let summary = rt.run(RunUntil::CyclesOrStop(100, &AtomicBool::new(false)), |c| {
        if c.index == 14 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    assert_eq!((summary.cycles, summary.reason), (5, StopReason::Break));
    assert_eq!(rt.stats().cycles(), 15);

    let already = AtomicBool::new(true);
    let summary = rt.run(RunUntil::Stop(&already), |_| ControlFlow::Continue(()));
    assert_eq!(summary.cycles, 0);
}

#[test]
fn spin_margin_absorbs_wake_latency() {
    let config = LoopConfig {
        spin_margin_ns: 50_000,
        ..LoopConfig::with_period_ns(PERIOD_NS)
    };
    let (mut rt, clock) = sim_loop(config);
    clock.set_wake_latency_ns(30_000); // late by less than the margin
    rt.run(RunUntil::Cycles(10), |c| {
        assert_eq!(c.deviation_ns, 0);
        ControlFlow::Continue(())
    });
    assert_eq!(clock.spin_count(), 10);

    let (mut late, clock) = sim_loop(LoopConfig::with_period_ns(PERIOD_NS));
    clock.set_wake_latency_ns(30_000); // no margin: every wake is late
    late.run(RunUntil::Cycles(10), |_| ControlFlow::Continue(()));
    assert_eq!(late.stats().deviation().min_ns(), Some(30_000));
    assert_eq!(clock.spin_count(), 0);
}

#[test]
fn manual_next_cycle_style_and_restart() {
    let (mut rt, clock) = sim_loop(LoopConfig {
        start_delay_ns: Some(0),
        ..LoopConfig::with_period_ns(PERIOD_NS)
    });
    let first = rt.next_cycle();
    assert_eq!(first.deadline_ns, 5_000);
    clock.advance_ns(10_000);
    let second = rt.next_cycle(); // closes the first implicitly
    assert_eq!(second.deadline_ns, 5_000 + PERIOD_NS);
    rt.end_cycle();
    rt.end_cycle(); // idempotent
    assert_eq!(rt.stats().compute().count(), 2);
    clock.advance_ns(100 * PERIOD_NS); // deliberate pause
    rt.restart();
    let fresh = rt.next_cycle();
    assert_eq!(fresh.period_index, 0);
    assert_eq!(fresh.skipped, 0);
    assert_eq!(rt.stats().overruns(), 0);
}

#[test]
fn invalid_configs_are_rejected() {
    assert!(FixedRateLoop::new(SimClock::new(), LoopConfig::with_period_ns(0)).is_err());
    let margin = LoopConfig {
        spin_margin_ns: PERIOD_NS,
        ..LoopConfig::with_period_ns(PERIOD_NS)
    };
    assert!(FixedRateLoop::new(SimClock::new(), margin).is_err());
}

#[test]
fn bare_loop_on_sim_clock() {
    let clock = SimClock::new();
    let stats = bare_sleep_loop(&clock, PERIOD_NS, 100).expect("valid period");
    assert_eq!(stats.cycles(), 100);
    assert_eq!(stats.deviation().max_ns(), Some(0));
    assert_eq!(clock.now_ns(), 100 * PERIOD_NS);
    assert!(bare_sleep_loop(&clock, 0, 1).is_err());
}

#[test]
fn bare_loop_spins_the_margin_like_the_loop() {
    let clock = SimClock::new();
    // Every sleep wakes 30 µs late: without a spin margin that is the deviation; with a
    // 50 µs margin the sleep ends before the deadline and the spin lands on it exactly.
    clock.set_wake_latency_ns(30_000);
    let sleeping = bare_loop(&clock, &LoopConfig::with_period_ns(PERIOD_NS), 50).unwrap();
    assert_eq!(sleeping.deviation().max_ns(), Some(30_000));
    let spins_before = clock.spin_count();
    let config = LoopConfig {
        spin_margin_ns: 50_000,
        ..LoopConfig::with_period_ns(PERIOD_NS)
    };
    let spinning = bare_loop(&clock, &config, 50).unwrap();
    assert_eq!(spinning.cycles(), 50);
    assert_eq!(spinning.deviation().max_ns(), Some(0));
    assert_eq!(clock.spin_count() - spins_before, 50);
    let too_long = LoopConfig {
        spin_margin_ns: PERIOD_NS,
        ..LoopConfig::with_period_ns(PERIOD_NS)
    };
    assert!(bare_loop(&clock, &too_long, 1).is_err());
}

#[test]
fn report_serialises_and_displays() {
    let (mut rt, clock) = sim_loop(LoopConfig::default());
    rt.run(RunUntil::Cycles(10), |_| {
        clock.advance_ns(1_234);
        ControlFlow::Continue(())
    });
    let report = rt.stats().report();
    let json = serde_json::to_value(report).expect("serialise");
    assert_eq!(json["cycles"], 10);
    assert_eq!(json["compute"]["max_ns"], 1_234);
    let text = report.to_string();
    assert!(
        text.contains("deviation") && text.contains("p99.9"),
        "{text}"
    );
}
