//! Readers of the machine's state for the readiness check. Every reader
//! returns `None` instead of failing when a file or call is unavailable.

use std::fs;

use crate::os_error::{errno_text, last_errno};

/// Read a text file, `None` when missing or unreadable.
pub(crate) fn read(path: &str) -> Option<String> {
    fs::read_to_string(path).ok()
}

/// `uname -v` (the kernel version string, which names PREEMPT_* options).
pub(crate) fn uname_version() -> Option<String> {
    // SAFETY: utsname is plain data; zeroed is valid; uname fills it.
    let mut uts: libc::utsname = unsafe { std::mem::zeroed() };
    // SAFETY: `uts` is a valid, writable utsname.
    if unsafe { libc::uname(&mut uts) } != 0 {
        return None;
    }
    let bytes: Vec<u8> = uts
        .version
        .iter()
        .take_while(|&&c| c != 0)
        .map(|&c| c as u8)
        .collect();
    Some(String::from_utf8_lossy(&bytes).into_owned())
}

/// Soft limit of a resource, `None` on error.
pub(crate) fn rlimit_soft(resource: libc::__rlimit_resource_t) -> Option<u64> {
    let mut lim = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: `lim` is a valid, writable rlimit.
    let rc = unsafe { libc::getrlimit(resource, &mut lim) };
    (rc == 0).then_some(lim.rlim_cur)
}

/// Whether the process holds CAP_IPC_LOCK (bit 14 of CapEff), falling back
/// to "effective uid is root" when /proc/self/status is unreadable.
pub(crate) fn has_ipc_lock() -> bool {
    const CAP_IPC_LOCK: u32 = 14;
    let from_status = read("/proc/self/status").and_then(|s| {
        let hex = s
            .lines()
            .find_map(|l| l.strip_prefix("CapEff:"))?
            .trim()
            .to_owned();
        u64::from_str_radix(&hex, 16).ok()
    });
    match from_status {
        Some(caps) => caps & (1 << CAP_IPC_LOCK) != 0,
        // SAFETY: geteuid has no failure mode.
        None => (unsafe { libc::geteuid() }) == 0,
    }
}

/// Try SCHED_FIFO (lowest priority) on a short-lived thread, restoring its
/// previous policy before it exits. `None` if the thread cannot be spawned.
pub(crate) fn try_sched_fifo() -> Option<Result<(), String>> {
    let handle = std::thread::Builder::new()
        .name("rt-check-fifo".to_owned())
        .spawn(|| {
            // SAFETY: plain syscalls on the calling thread (pid 0) with valid
            // sched_param values.
            unsafe {
                let old_policy = libc::sched_getscheduler(0);
                let mut old = libc::sched_param { sched_priority: 0 };
                libc::sched_getparam(0, &mut old);
                let param = libc::sched_param {
                    sched_priority: libc::sched_get_priority_min(libc::SCHED_FIFO),
                };
                if libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) != 0 {
                    return Err(errno_text(last_errno()));
                }
                if old_policy >= 0 {
                    libc::sched_setscheduler(0, old_policy, &old);
                }
                Ok(())
            }
        })
        .ok()?;
    handle.join().ok()
}

/// Scaling governors of all CPUs that expose cpufreq.
pub(crate) fn governors() -> Vec<String> {
    let Ok(dir) = fs::read_dir("/sys/devices/system/cpu") else {
        return Vec::new();
    };
    let mut cpus: Vec<String> = dir
        .filter_map(Result::ok)
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| {
            n.strip_prefix("cpu")
                .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
        })
        .collect();
    cpus.sort();
    cpus.iter()
        .filter_map(|c| {
            read(&format!(
                "/sys/devices/system/cpu/{c}/cpufreq/scaling_governor"
            ))
        })
        .collect()
}
