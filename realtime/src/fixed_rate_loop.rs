//! [`FixedRateLoop`]: a fixed-rate loop on absolute deadlines that skips (and
//! counts) the periods it misses instead of catching up in bursts.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::clock::Clock;
use crate::cycle_info::CycleInfo;
use crate::error::ConfigError;
use crate::loop_config::LoopConfig;
use crate::stats::CycleStats;

/// When [`FixedRateLoop::run`] returns (the body can also return
/// `ControlFlow::Break`).
#[derive(Debug, Clone, Copy)]
pub enum RunUntil<'a> {
    /// Run this many cycles.
    Cycles(u64),
    /// Run until the flag reads `true` (checked before each cycle).
    Stop(&'a AtomicBool),
    /// Whichever comes first.
    CyclesOrStop(u64, &'a AtomicBool),
    /// Until the body breaks.
    Forever,
}

/// Why [`FixedRateLoop::run`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The cycle count was reached.
    CycleLimit,
    /// The stop flag was set.
    StopFlag,
    /// The body returned `ControlFlow::Break`.
    Break,
}

/// Result of one [`FixedRateLoop::run`] call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunSummary {
    /// Cycles executed by this call.
    pub cycles: u64,
    /// Why it returned.
    pub reason: StopReason,
}

#[derive(Debug, Clone, Copy)]
struct OpenCycle {
    period_index: u64,
    wake_ns: u64,
}

/// Fixed-rate loop: `deadline_k = start_ns + k · period_ns`.
///
/// Each cycle sleeps until `deadline − spin_margin_ns`, then spins to the
/// deadline (when the margin is non-zero). When a cycle ends after the next
/// deadline, it is an overrun: every deadline already past is skipped and
/// counted, and the loop resumes on the first future grid slot.
///
/// Two styles: [`FixedRateLoop::run`] with a closure, or
/// [`FixedRateLoop::next_cycle`] / [`FixedRateLoop::end_cycle`] by hand.
#[derive(Debug)]
pub struct FixedRateLoop<C: Clock> {
    clock: C,
    config: LoopConfig,
    stats: CycleStats,
    start_ns: Option<u64>,
    open: Option<OpenCycle>,
    next_period_index: u64,
    pending_skipped: u64,
    executed: u64,
    total_skipped: u64,
}

impl<C: Clock> FixedRateLoop<C> {
    /// Build a loop on `clock`; allocates its statistics.
    ///
    /// # Real-time
    /// Not real-time safe (allocates); call at set-up.
    pub fn new(clock: C, config: LoopConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let stats = CycleStats::new(config.period_ns, &config.stats)?;
        Ok(Self {
            clock,
            config,
            stats,
            start_ns: None,
            open: None,
            next_period_index: 0,
            pending_skipped: 0,
            executed: 0,
            total_skipped: 0,
        })
    }

    /// The clock.
    pub fn clock(&self) -> &C {
        &self.clock
    }

    /// The configuration.
    pub fn config(&self) -> &LoopConfig {
        &self.config
    }

    /// Statistics so far.
    pub fn stats(&self) -> &CycleStats {
        &self.stats
    }

    /// Mutable statistics (e.g. to `clear` after a warm-up).
    pub fn stats_mut(&mut self) -> &mut CycleStats {
        &mut self.stats
    }

    /// Grid origin (`deadline_0`), once the first cycle has started.
    pub fn start_ns(&self) -> Option<u64> {
        self.start_ns
    }

    /// Deadline of grid slot `period_index`, once started.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn deadline_of(&self, period_index: u64) -> Option<u64> {
        self.start_ns
            .map(|s| s.saturating_add(period_index.saturating_mul(self.config.period_ns)))
    }

    /// Forget the timeline (keeps statistics): the next cycle starts a new
    /// grid after the start delay. Use after a deliberate pause, which would
    /// otherwise count as an overrun.
    ///
    /// # Real-time
    /// Real-time safe.
    pub fn restart(&mut self) {
        self.start_ns = None;
        self.open = None;
        self.next_period_index = 0;
        self.pending_skipped = 0;
    }

    /// Close the open cycle at the current time: records its compute time and,
    /// if it ended after the next deadline, the overrun and skipped periods.
    /// Idempotent; [`FixedRateLoop::next_cycle`] calls it if needed.
    ///
    /// # Real-time
    /// Real-time safe: no allocation, no lock, no syscall besides the clock.
    pub fn end_cycle(&mut self) {
        let Some(open) = self.open.take() else {
            return;
        };
        let end_ns = self.clock.now_ns();
        self.stats
            .record_compute_ns(end_ns.saturating_sub(open.wake_ns));
        let next = open.period_index + 1;
        let start = self.start_ns.unwrap_or(0);
        let next_deadline = start.saturating_add(next.saturating_mul(self.config.period_ns));
        if end_ns > next_deadline {
            // First grid slot whose deadline is at or after end_ns.
            let slot = (end_ns - start).div_ceil(self.config.period_ns);
            let skipped = slot - next;
            self.stats.record_overrun(skipped);
            self.total_skipped += skipped;
            self.pending_skipped = skipped;
            self.next_period_index = slot;
        } else {
            self.pending_skipped = 0;
            self.next_period_index = next;
        }
    }

    /// Wait for the next deadline and open a cycle.
    ///
    /// # Real-time
    /// Real-time safe: sleeps/spins on the clock, records two O(1) samples.
    pub fn next_cycle(&mut self) -> CycleInfo {
        self.end_cycle();
        let start = match self.start_ns {
            Some(s) => s,
            None => {
                let delay = self.config.start_delay_ns.unwrap_or(self.config.period_ns);
                let s = self.clock.now_ns().saturating_add(delay);
                self.start_ns = Some(s);
                s
            }
        };
        let period_index = self.next_period_index;
        let deadline_ns = start.saturating_add(period_index.saturating_mul(self.config.period_ns));
        let margin = self.config.spin_margin_ns;
        if margin == 0 {
            self.clock.sleep_until_ns(deadline_ns);
        } else {
            self.clock
                .sleep_until_ns(deadline_ns.saturating_sub(margin));
        }
        let mut wake_ns = self.clock.now_ns();
        if wake_ns < deadline_ns {
            // Spin margin, or a sleep that returned early.
            self.clock.spin_until_ns(deadline_ns);
            wake_ns = self.clock.now_ns();
        }
        let deviation_ns = wake_ns.saturating_sub(deadline_ns);
        self.stats.record_deviation_ns(deviation_ns);
        self.open = Some(OpenCycle {
            period_index,
            wake_ns,
        });
        let info = CycleInfo {
            index: self.executed,
            period_index,
            deadline_ns,
            wake_ns,
            deviation_ns,
            skipped: self.pending_skipped,
            total_skipped: self.total_skipped,
        };
        self.executed += 1;
        info
    }

    /// Run cycles, calling `body` once per cycle, until `until` or a
    /// `ControlFlow::Break`. The timeline continues across calls.
    ///
    /// # Real-time
    /// Real-time safe as long as `body` is.
    pub fn run<F>(&mut self, until: RunUntil<'_>, mut body: F) -> RunSummary
    where
        F: FnMut(&CycleInfo) -> ControlFlow<()>,
    {
        let (limit, stop) = match until {
            RunUntil::Cycles(n) => (Some(n), None),
            RunUntil::Stop(flag) => (None, Some(flag)),
            RunUntil::CyclesOrStop(n, flag) => (Some(n), Some(flag)),
            RunUntil::Forever => (None, None),
        };
        let mut cycles = 0u64;
        loop {
            if limit.is_some_and(|n| cycles >= n) {
                return RunSummary {
                    cycles,
                    reason: StopReason::CycleLimit,
                };
            }
            if stop.is_some_and(|flag| flag.load(Ordering::Acquire)) {
                return RunSummary {
                    cycles,
                    reason: StopReason::StopFlag,
                };
            }
            let info = self.next_cycle();
            let flow = body(&info);
            self.end_cycle();
            cycles += 1;
            if flow.is_break() {
                return RunSummary {
                    cycles,
                    reason: StopReason::Break,
                };
            }
        }
    }
}
