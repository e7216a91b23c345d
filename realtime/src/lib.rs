//! Generic real-time runtime: clocks, a fixed-rate loop on absolute deadlines,
//! cycle timing statistics, OS real-time set-up, a readiness check of the
//! machine, lock-free telemetry and MCAP recording.
//!
//! * [`Clock`] with [`MonotonicClock`] (`CLOCK_MONOTONIC`, absolute
//!   `clock_nanosleep`) and [`SimClock`] (deterministic, for tests);
//! * [`FixedRateLoop`]: `deadline_k = start + k·period`, optional spin for
//!   the last [`LoopConfig::spin_margin_ns`]; a cycle that ends after the
//!   next deadline skips (and counts) the missed periods, it never bursts;
//! * [`CycleStats`] / [`TimingReport`]: deviation (wake − deadline) and
//!   compute time (end − wake) in pre-allocated log-linear histograms;
//! * [`bare_sleep_loop`] / [`bare_loop`]: the same grid with no work, as a reference;
//! * [`RtSetup`]: SCHED_FIFO, `mlockall`, CPU affinity, reported per step;
//! * [`rt_check::check`]: preemption model, limits, isolation, clocksource…;
//! * [`telemetry`]: bounded queue from the cycle to a [`telemetry::Recorder`];
//! * [`recording`]: MCAP files (JSON + JSON Schema) written by the recorder
//!   thread ([`recording::record_to_mcap`]) and read back bit-exactly
//!   ([`recording::McapReader`]) for replay; not cycle-safe.
//!
//! Functions document under `# Real-time` whether they may run in the cycle.
//!
//! # Example
//!
//! ```
//! use std::ops::ControlFlow;
//! use catenary_realtime::{FixedRateLoop, LoopConfig, RunUntil, SimClock, telemetry};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let clock = SimClock::new();
//! let work = clock.clone(); // shares the simulated timeline
//! let mut rt = FixedRateLoop::new(clock, LoopConfig::with_period_ns(1_000_000))?;
//! let (tx, rx) = telemetry::channel::<u64>(64)?;
//! let recorder = telemetry::Recorder::spawn(rx, Default::default(), |_deadline: &u64| {})?;
//!
//! let summary = rt.run(RunUntil::Cycles(100), |cycle| {
//!     work.advance_ns(if cycle.index == 50 { 3_500_000 } else { 200_000 });
//!     tx.try_send(cycle.deadline_ns);
//!     ControlFlow::Continue(())
//! });
//! drop(tx);
//!
//! let report = rt.stats().report();
//! assert_eq!(summary.cycles, 100);
//! assert_eq!((report.overruns, report.skipped_periods), (1, 3));
//! assert_eq!(report.deviation.max_ns, Some(0));
//! println!("{report}");
//! let counts = recorder.join()?; // the simulated loop outruns the recorder:
//! assert_eq!(counts.received + counts.dropped, 100); // full queue drops, counted
//! # Ok(())
//! # }
//! ```

#![warn(missing_docs)]

mod bare_loop;
mod clock;
mod cycle_info;
mod error;
mod fixed_rate_loop;
mod histogram;
mod loop_config;
mod monotonic_clock;
mod os_error;
pub mod recording;
mod report;
pub mod rt_check;
mod rt_setup;
mod sim_clock;
mod stats;
pub mod telemetry;

pub use bare_loop::{bare_loop, bare_sleep_loop};
pub use clock::Clock;
pub use cycle_info::CycleInfo;
pub use error::{ConfigError, TelemetryError};
pub use fixed_rate_loop::{FixedRateLoop, RunSummary, RunUntil, StopReason};
pub use histogram::{Histogram, HistogramConfig, MAX_SUB_BUCKET_BITS, MIN_SUB_BUCKET_BITS};
pub use loop_config::LoopConfig;
pub use monotonic_clock::MonotonicClock;
pub use report::{DistributionSummary, TimingReport};
pub use rt_setup::{
    NoSuchCpu, RtSetup, RtSetupError, RtSetupReport, StepOutcome, available_cpus, check_cpu,
    timer_slack_ns,
};
pub use sim_clock::SimClock;
pub use stats::{CycleStats, StatsConfig};
