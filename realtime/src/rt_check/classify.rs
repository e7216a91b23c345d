//! Pure verdict functions of the readiness check (no I/O, unit-tested).

use super::report::{RtCheckItem, Verdict};

/// Preemption model from `/sys/kernel/realtime`, `uname -v`,
/// `/sys/kernel/debug/sched/preempt` and `/proc/cmdline`.
pub(crate) fn preemption(
    realtime_flag: Option<&str>,
    uname_version: Option<&str>,
    debug_preempt: Option<&str>,
    cmdline: Option<&str>,
) -> RtCheckItem {
    const NAME: &str = "preemption";
    let rt_advice = "use a PREEMPT_RT kernel for sub-100 µs jitter";
    if realtime_flag.map(str::trim) == Some("1")
        || uname_version.is_some_and(|v| v.contains("PREEMPT_RT"))
    {
        return RtCheckItem::new(NAME, "PREEMPT_RT", Verdict::Ok, "fully preemptible kernel");
    }
    // Current dynamic mode: "none voluntary (full) lazy" → "full".
    let dynamic_mode = debug_preempt.and_then(|s| {
        let start = s.find('(')?;
        let end = s[start..].find(')')? + start;
        Some(s[start + 1..end].to_owned())
    });
    let cmdline_mode = cmdline.and_then(|c| {
        c.split_whitespace()
            .find_map(|w| w.strip_prefix("preempt="))
            .map(str::to_owned)
    });
    let dynamic = uname_version.is_some_and(|v| v.contains("PREEMPT_DYNAMIC"));
    let mode = dynamic_mode.or(cmdline_mode);
    match (mode.as_deref(), dynamic) {
        (Some("full"), _) => RtCheckItem::new(NAME, "PREEMPT (full)", Verdict::Warn, rt_advice),
        (Some(m @ ("lazy" | "voluntary" | "none")), _) => RtCheckItem::new(
            NAME,
            format!("PREEMPT_DYNAMIC ({m})"),
            Verdict::Bad,
            "boot with preempt=full, or better a PREEMPT_RT kernel",
        ),
        (Some(m), _) => RtCheckItem::new(NAME, format!("preempt={m}"), Verdict::Warn, rt_advice),
        (None, true) => RtCheckItem::new(
            NAME,
            "PREEMPT_DYNAMIC (mode unknown)",
            Verdict::Warn,
            "boot with preempt=full (mode unreadable without debugfs), or use PREEMPT_RT",
        ),
        (None, false) => match uname_version {
            Some(v) if v.contains("PREEMPT") => {
                RtCheckItem::new(NAME, "PREEMPT", Verdict::Warn, rt_advice)
            }
            Some(_) => RtCheckItem::new(
                NAME,
                "no forced preemption",
                Verdict::Bad,
                "use a PREEMPT_RT (or at least PREEMPT) kernel",
            ),
            None => RtCheckItem::new(NAME, "unreadable", Verdict::Unknown, rt_advice),
        },
    }
}

/// Outcome of trying SCHED_FIFO on a short-lived thread.
pub(crate) fn sched_fifo(
    probe: Option<Result<(), String>>,
    rtprio_limit: Option<u64>,
) -> RtCheckItem {
    const NAME: &str = "sched_fifo";
    let limit = rtprio_limit.map_or_else(
        || "?".to_owned(),
        |l| {
            if l == libc::RLIM_INFINITY {
                "unlimited".to_owned()
            } else {
                l.to_string()
            }
        },
    );
    match probe {
        Some(Ok(())) => RtCheckItem::new(
            NAME,
            format!("permitted (RLIMIT_RTPRIO {limit})"),
            Verdict::Ok,
            "the loop thread can run under SCHED_FIFO",
        ),
        Some(Err(e)) => RtCheckItem::new(
            NAME,
            format!("refused: {e} (RLIMIT_RTPRIO {limit})"),
            Verdict::Bad,
            "run as root, grant CAP_SYS_NICE, or set rtprio in /etc/security/limits.conf",
        ),
        None => RtCheckItem::new(
            NAME,
            "probe failed",
            Verdict::Unknown,
            "could not spawn a probe thread",
        ),
    }
}

/// `RLIMIT_MEMLOCK` (soft) vs what `mlockall` needs.
pub(crate) fn memlock(soft_limit: Option<u64>, privileged: bool) -> RtCheckItem {
    const NAME: &str = "memlock";
    const ENOUGH_BYTES: u64 = 64 << 20;
    match soft_limit {
        None => RtCheckItem::new(NAME, "unreadable", Verdict::Unknown, "check `ulimit -l`"),
        Some(l) if l == libc::RLIM_INFINITY => {
            RtCheckItem::new(NAME, "unlimited", Verdict::Ok, "mlockall will succeed")
        }
        Some(l) if privileged => RtCheckItem::new(
            NAME,
            format!("{} KiB (privileged)", l / 1024),
            Verdict::Ok,
            "CAP_IPC_LOCK ignores the limit",
        ),
        Some(l) => RtCheckItem::new(
            NAME,
            format!("{} KiB", l / 1024),
            if l >= ENOUGH_BYTES {
                Verdict::Ok
            } else {
                Verdict::Warn
            },
            "raise memlock in /etc/security/limits.conf (or `ulimit -l unlimited`) so mlockall can lock the whole process",
        ),
    }
}

/// `/sys/devices/system/cpu/isolated`.
pub(crate) fn isolated(content: Option<&str>) -> RtCheckItem {
    const NAME: &str = "isolated_cpus";
    match content.map(str::trim) {
        None => RtCheckItem::new(
            NAME,
            "unreadable",
            Verdict::Unknown,
            "cannot read /sys/devices/system/cpu/isolated",
        ),
        Some("") => RtCheckItem::new(
            NAME,
            "none",
            Verdict::Warn,
            "boot with isolcpus=N (and pin the loop to that CPU) to keep other work off its CPU",
        ),
        Some(list) => RtCheckItem::new(NAME, list, Verdict::Ok, "pin the loop to one of these"),
    }
}

/// `/sys/devices/system/cpu/nohz_full`.
pub(crate) fn nohz_full(content: Option<&str>) -> RtCheckItem {
    const NAME: &str = "nohz_full";
    match content.map(str::trim) {
        None => RtCheckItem::new(
            NAME,
            "not available",
            Verdict::Unknown,
            "kernel without CONFIG_NO_HZ_FULL",
        ),
        Some("" | "(null)") => RtCheckItem::new(
            NAME,
            "none",
            Verdict::Warn,
            "boot with nohz_full=N on the isolated CPU to remove the scheduler tick",
        ),
        Some(list) => RtCheckItem::new(NAME, list, Verdict::Ok, "tickless on these CPUs"),
    }
}

/// Current clocksource.
pub(crate) fn clocksource(content: Option<&str>) -> RtCheckItem {
    const NAME: &str = "clocksource";
    match content.map(str::trim) {
        None => RtCheckItem::new(
            NAME,
            "unreadable",
            Verdict::Unknown,
            "cannot read the current clocksource",
        ),
        Some(c @ ("tsc" | "arch_sys_counter" | "riscv_clocksource")) => {
            RtCheckItem::new(NAME, c, Verdict::Ok, "fast vDSO clock reads")
        }
        Some(c @ "kvm-clock") => RtCheckItem::new(
            NAME,
            c,
            Verdict::Warn,
            "virtual machine clock; prefer bare metal with tsc",
        ),
        Some(c @ ("hpet" | "acpi_pm" | "jiffies")) => RtCheckItem::new(
            NAME,
            c,
            Verdict::Bad,
            "slow clock reads (syscall per read); fix the TSC (e.g. tsc=reliable) or use other hardware",
        ),
        Some(c) => RtCheckItem::new(
            NAME,
            c,
            Verdict::Warn,
            "unusual clocksource; check its read cost",
        ),
    }
}

/// RT throttling from `sched_rt_runtime_us` / `sched_rt_period_us`.
pub(crate) fn rt_throttling(runtime_us: Option<&str>, period_us: Option<&str>) -> RtCheckItem {
    const NAME: &str = "rt_throttling";
    let runtime = runtime_us.and_then(|s| s.trim().parse::<i64>().ok());
    let period = period_us.and_then(|s| s.trim().parse::<i64>().ok());
    match (runtime, period) {
        (Some(-1), _) => RtCheckItem::new(
            NAME,
            "off (runtime -1)",
            Verdict::Ok,
            "a runaway SCHED_FIFO thread can hog its CPU: keep a watchdog",
        ),
        (Some(r), Some(p)) if r >= p => RtCheckItem::new(
            NAME,
            format!("{r}/{p} µs"),
            Verdict::Ok,
            "RT tasks may use the whole period",
        ),
        (Some(r), Some(p)) => RtCheckItem::new(
            NAME,
            format!("{r}/{p} µs"),
            Verdict::Warn,
            format!(
                "RT tasks are stalled for {} ms each {} ms once they use more; keep the loop's CPU share below that, or write -1 to /proc/sys/kernel/sched_rt_runtime_us",
                (p - r) / 1000,
                p / 1000
            ),
        ),
        _ => RtCheckItem::new(
            NAME,
            "unreadable",
            Verdict::Unknown,
            "cannot read /proc/sys/kernel/sched_rt_*",
        ),
    }
}

/// CPU frequency governors of all CPUs.
pub(crate) fn governor(governors: &[String]) -> RtCheckItem {
    const NAME: &str = "cpu_governor";
    if governors.is_empty() {
        return RtCheckItem::new(
            NAME,
            "no cpufreq",
            Verdict::Unknown,
            "no frequency scaling exposed (typical of VMs); check the BIOS/host",
        );
    }
    let mut distinct: Vec<&str> = governors.iter().map(|g| g.trim()).collect();
    distinct.sort_unstable();
    distinct.dedup();
    let value = distinct.join(",");
    if distinct == ["performance"] {
        RtCheckItem::new(NAME, value, Verdict::Ok, "fixed high frequency")
    } else {
        RtCheckItem::new(
            NAME,
            value,
            Verdict::Warn,
            "set the `performance` governor (cpupower frequency-set -g performance)",
        )
    }
}

/// High-resolution timers from the `CLOCK_MONOTONIC` resolution.
pub(crate) fn hrtimers(resolution_ns: Option<u64>) -> RtCheckItem {
    const NAME: &str = "hrtimers";
    match resolution_ns {
        Some(r) if r <= 1_000 => RtCheckItem::new(
            NAME,
            format!("{r} ns resolution"),
            Verdict::Ok,
            "high-resolution timers active",
        ),
        Some(r) => RtCheckItem::new(
            NAME,
            format!("{r} ns resolution"),
            Verdict::Bad,
            "enable CONFIG_HIGH_RES_TIMERS: sleeps are rounded to the tick",
        ),
        None => RtCheckItem::new(NAME, "unreadable", Verdict::Unknown, "clock_getres failed"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preemption_models() {
        assert_eq!(
            preemption(Some("1\n"), None, None, None).verdict,
            Verdict::Ok
        );
        assert_eq!(
            preemption(None, Some("#1 SMP PREEMPT_RT"), None, None).verdict,
            Verdict::Ok
        );
        let full = preemption(
            None,
            Some("#1 SMP PREEMPT_DYNAMIC"),
            Some("none voluntary (full) lazy\n"),
            None,
        );
        assert_eq!(
            (full.verdict, full.value.as_str()),
            (Verdict::Warn, "PREEMPT (full)")
        );
        let vol = preemption(
            None,
            Some("#1 SMP PREEMPT_DYNAMIC"),
            None,
            Some("quiet preempt=voluntary"),
        );
        assert_eq!(vol.verdict, Verdict::Bad);
        let unknown = preemption(None, Some("#1 SMP PREEMPT_DYNAMIC"), None, Some("quiet"));
        assert_eq!(unknown.verdict, Verdict::Warn);
        assert_eq!(
            preemption(None, Some("#1 SMP"), None, None).verdict,
            Verdict::Bad
        );
        assert_eq!(preemption(None, None, None, None).verdict, Verdict::Unknown);
    }

    #[test]
    fn file_items() {
        assert_eq!(isolated(Some("\n")).verdict, Verdict::Warn);
        assert_eq!(isolated(Some("2-3\n")).verdict, Verdict::Ok);
        assert_eq!(isolated(None).verdict, Verdict::Unknown);
        assert_eq!(nohz_full(Some("(null)\n")).verdict, Verdict::Warn);
        assert_eq!(nohz_full(None).verdict, Verdict::Unknown);
        assert_eq!(clocksource(Some("tsc\n")).verdict, Verdict::Ok);
        assert_eq!(clocksource(Some("hpet")).verdict, Verdict::Bad);
        assert_eq!(
            rt_throttling(Some("950000"), Some("1000000")).verdict,
            Verdict::Warn
        );
        assert_eq!(rt_throttling(Some("-1"), None).verdict, Verdict::Ok);
        assert_eq!(
            rt_throttling(Some("garbage"), None).verdict,
            Verdict::Unknown
        );
        assert_eq!(governor(&[]).verdict, Verdict::Unknown);
        assert_eq!(
            governor(&["performance\n".into(), "performance".into()]).verdict,
            Verdict::Ok
        );
        assert_eq!(
            governor(&["powersave".into(), "performance".into()]).verdict,
            Verdict::Warn
        );
        assert_eq!(memlock(Some(8 << 20), false).verdict, Verdict::Warn);
        assert_eq!(memlock(Some(8 << 20), true).verdict, Verdict::Ok);
        assert_eq!(
            sched_fifo(Some(Err("Operation not permitted".into())), Some(0)).verdict,
            Verdict::Bad
        );
        assert_eq!(hrtimers(Some(1)).verdict, Verdict::Ok);
    }
}
