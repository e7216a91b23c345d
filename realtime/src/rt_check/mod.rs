//! Real-time readiness of the machine: [`check`] reads kernel settings and
//! limits and gives each a [`Verdict`] with one line of advice.
//!
//! Never panics: a missing file or refused call yields `Verdict::Unknown`.
//!
//! The advice names kernel settings and what to do with the loop (run it under SCHED_FIFO,
//! pin it, lock memory), not how a program exposes that: a caller appends its own options
//! (the `catenary` program: `--fifo-priority`, `--cpu`, `--lock-memory`, `--spin-us`).

mod classify;
mod probes;
mod report;

pub use report::{RtCheckItem, RtCheckReport, Verdict};

use crate::monotonic_clock::MonotonicClock;

/// Read the machine's real-time readiness.
///
/// Items (in order): `preemption`, `sched_fifo`, `memlock`, `isolated_cpus`,
/// `nohz_full`, `clocksource`, `rt_throttling`, `cpu_governor`, `hrtimers`.
/// The SCHED_FIFO probe runs on a short-lived thread and restores its policy.
///
/// # Real-time
/// Not real-time safe (file I/O, a thread, allocation); run at start-up.
pub fn check() -> RtCheckReport {
    let cmdline = probes::read("/proc/cmdline");
    let items = vec![
        classify::preemption(
            probes::read("/sys/kernel/realtime").as_deref(),
            probes::uname_version().as_deref(),
            probes::read("/sys/kernel/debug/sched/preempt").as_deref(),
            cmdline.as_deref(),
        ),
        classify::sched_fifo(
            probes::try_sched_fifo(),
            probes::rlimit_soft(libc::RLIMIT_RTPRIO),
        ),
        classify::memlock(
            probes::rlimit_soft(libc::RLIMIT_MEMLOCK),
            probes::has_ipc_lock(),
        ),
        classify::isolated(probes::read("/sys/devices/system/cpu/isolated").as_deref()),
        classify::nohz_full(probes::read("/sys/devices/system/cpu/nohz_full").as_deref()),
        classify::clocksource(
            probes::read("/sys/devices/system/clocksource/clocksource0/current_clocksource")
                .as_deref(),
        ),
        classify::rt_throttling(
            probes::read("/proc/sys/kernel/sched_rt_runtime_us").as_deref(),
            probes::read("/proc/sys/kernel/sched_rt_period_us").as_deref(),
        ),
        classify::governor(&probes::governors()),
        classify::hrtimers(MonotonicClock::resolution_ns()),
    ];
    RtCheckReport { items }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_returns_all_items() {
        let report = check();
        assert_eq!(report.items.len(), 9);
        assert!(report.item("clocksource").is_some());
        let mut names: Vec<&str> = report.items.iter().map(|i| i.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 9, "item names are not distinct: {names:?}");
        let text = report.to_string();
        for item in &report.items {
            assert!(text.contains(item.name), "`{}` not in:\n{text}", item.name);
        }
        // The worst verdict is one of the items'.
        let worst = report.worst();
        assert!(report.items.iter().any(|i| i.verdict == worst));
    }

    #[test]
    fn the_worst_verdict_ranks_bad_over_warn_over_unknown_over_ok() {
        let report = |verdicts: &[Verdict]| RtCheckReport {
            items: verdicts
                .iter()
                .map(|&v| RtCheckItem::new("item", "", v, ""))
                .collect(),
        };
        use Verdict::{Bad, Ok, Unknown, Warn};
        assert_eq!(report(&[Ok, Ok]).worst(), Ok);
        assert_eq!(report(&[Ok, Unknown, Ok]).worst(), Unknown);
        assert_eq!(report(&[Unknown, Warn, Ok]).worst(), Warn);
        assert_eq!(report(&[Warn, Bad, Unknown]).worst(), Bad);
        assert_eq!(report(&[]).worst(), Unknown);
    }
}
