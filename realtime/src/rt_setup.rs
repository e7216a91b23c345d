//! [`RtSetup`]: SCHED_FIFO priority, memory locking, CPU affinity and timer slack.
//!
//! Each step reports an [`StepOutcome`]; a refused step is a warning unless
//! [`RtSetup::strict`] asks for a hard failure.

use std::fmt;

use serde::Serialize;
use thiserror::Error;

use crate::os_error::{errno_text, last_errno};

/// What to apply to the calling thread / process.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct RtSetup {
    /// `sched_setscheduler(SCHED_FIFO, priority)` on the calling thread.
    /// `None` (default) leaves the policy alone.
    pub fifo_priority: Option<i32>,
    /// `mlockall(MCL_CURRENT | MCL_FUTURE)` for the whole process. Default off.
    pub lock_memory: bool,
    /// Pin the calling thread to this CPU with `sched_setaffinity`. Default none.
    pub cpu: Option<usize>,
    /// `prctl(PR_SET_TIMERSLACK, ns)` on the calling thread: how late the kernel may wake a
    /// sleep to batch timers. Linux gives normal threads 50 µs, which every cycle's wake-up
    /// then pays; 1 ns asks for the deadline itself (SCHED_FIFO threads get 0 anyway). Needs
    /// no privilege. `None` (default) leaves it alone.
    pub timer_slack_ns: Option<u64>,
    /// Turn any step that was requested but not applied into an error.
    /// Default false (warnings only).
    pub strict: bool,
}

/// Outcome of one set-up step.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum StepOutcome {
    /// Not requested.
    Skipped,
    /// Applied.
    Applied,
    /// Refused for lack of privilege (`EPERM`/`EACCES`, or `ENOMEM` from a
    /// too small `RLIMIT_MEMLOCK`).
    NotPermitted {
        /// OS error number.
        errno: i32,
        /// OS error text.
        message: String,
    },
    /// Failed for another reason (bad priority, absent CPU, …).
    Failed {
        /// OS error number.
        errno: i32,
        /// OS error text.
        message: String,
    },
}

impl StepOutcome {
    fn from_errno(errno: i32, permission_errnos: &[i32]) -> Self {
        let message = errno_text(errno);
        if permission_errnos.contains(&errno) {
            Self::NotPermitted { errno, message }
        } else {
            Self::Failed { errno, message }
        }
    }

    /// True for `NotPermitted` and `Failed`.
    pub fn is_problem(&self) -> bool {
        matches!(self, Self::NotPermitted { .. } | Self::Failed { .. })
    }
}

impl fmt::Display for StepOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Skipped => f.write_str("skipped"),
            Self::Applied => f.write_str("applied"),
            Self::NotPermitted { errno, message } => {
                write!(f, "not permitted (errno {errno}: {message})")
            }
            Self::Failed { errno, message } => write!(f, "failed (errno {errno}: {message})"),
        }
    }
}

/// Outcomes of [`RtSetup::apply`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RtSetupReport {
    /// SCHED_FIFO step.
    pub fifo: StepOutcome,
    /// mlockall step.
    pub lock_memory: StepOutcome,
    /// CPU affinity step.
    pub affinity: StepOutcome,
    /// Timer-slack step.
    pub timer_slack: StepOutcome,
}

impl RtSetupReport {
    /// `(step name, outcome)` of every step.
    pub fn steps(&self) -> [(&'static str, &StepOutcome); 4] {
        [
            ("sched_fifo", &self.fifo),
            ("mlockall", &self.lock_memory),
            ("cpu_affinity", &self.affinity),
            ("timer_slack", &self.timer_slack),
        ]
    }

    /// One warning line per step that was requested but not applied.
    pub fn warnings(&self) -> Vec<String> {
        self.steps()
            .iter()
            .filter(|(_, o)| o.is_problem())
            .map(|(name, o)| format!("real-time set-up: {name} {o}"))
            .collect()
    }
}

impl fmt::Display for RtSetupReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (name, outcome)) in self.steps().iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{name:<13} {outcome}")?;
        }
        Ok(())
    }
}

/// A strict [`RtSetup`] had a step not applied.
#[derive(Debug, Error)]
#[error("real-time set-up step `{step}` {outcome}")]
pub struct RtSetupError {
    /// Name of the first failing step.
    pub step: &'static str,
    /// Its outcome.
    pub outcome: StepOutcome,
    /// All outcomes (other steps may have been applied).
    pub report: Box<RtSetupReport>,
}

/// A CPU that this process cannot run on: it does not exist on this machine, is offline, or
/// is outside the process's affinity (cpuset, `taskset`). Bad input, not a missing
/// permission: [`RtSetup::apply`] refuses it even when not strict.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error(
    "no CPU {cpu} to run on: this process may use CPU(s) {}",
    cpu_list(available)
)]
pub struct NoSuchCpu {
    /// The CPU asked for.
    pub cpu: usize,
    /// The CPUs the process may run on, ascending.
    pub available: Vec<usize>,
}

/// `0-3,6`: CPU numbers as ranges.
fn cpu_list(cpus: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < cpus.len() {
        let mut j = i;
        while j + 1 < cpus.len() && cpus[j + 1] == cpus[j] + 1 {
            j += 1;
        }
        parts.push(if j > i {
            format!("{}-{}", cpus[i], cpus[j])
        } else {
            cpus[i].to_string()
        });
        i = j + 1;
    }
    if parts.is_empty() {
        "(none known)".to_owned()
    } else {
        parts.join(",")
    }
}

/// The CPUs the calling thread may run on (`sched_getaffinity`), ascending; `None` when the
/// kernel does not say.
pub fn available_cpus() -> Option<Vec<usize>> {
    // SAFETY: cpu_set_t is plain data; pid 0 is the calling thread; the size is the set's.
    let set = unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
            return None;
        }
        set
    };
    let setsize = 8 * std::mem::size_of::<libc::cpu_set_t>();
    // SAFETY: every index is below the set's size.
    Some(
        (0..setsize)
            .filter(|&c| unsafe { libc::CPU_ISSET(c, &set) })
            .collect(),
    )
}

/// Checks that the process may run on `cpu` (see [`NoSuchCpu`]). When the kernel does not
/// say which CPUs the process may use, any `cpu` passes (pinning then reports its own
/// outcome).
///
/// # Errors
/// [`NoSuchCpu`] with the CPUs available.
pub fn check_cpu(cpu: usize) -> Result<(), NoSuchCpu> {
    match available_cpus() {
        Some(available) if !available.contains(&cpu) => Err(NoSuchCpu { cpu, available }),
        _ => Ok(()),
    }
}

impl RtSetup {
    /// Apply the requested steps in order: memory lock, affinity, SCHED_FIFO, timer slack.
    /// Priority, affinity and timer slack apply to the calling thread; the memory lock to
    /// the process. A [`cpu`](Self::cpu) the process cannot run on ([`check_cpu`]) is an
    /// error before any step, strict or not: it is bad input, not a refusal.
    ///
    /// # Real-time
    /// Not real-time safe (syscalls, may allocate error text); call once
    /// before the loop, from the thread that will run it.
    pub fn apply(&self) -> Result<RtSetupReport, RtSetupError> {
        if let Some(Err(e)) = self.cpu.map(check_cpu) {
            let outcome = StepOutcome::Failed {
                errno: libc::EINVAL,
                message: e.to_string(),
            };
            return Err(RtSetupError {
                step: "cpu_affinity",
                outcome: outcome.clone(),
                report: Box::new(RtSetupReport {
                    fifo: StepOutcome::Skipped,
                    lock_memory: StepOutcome::Skipped,
                    affinity: outcome,
                    timer_slack: StepOutcome::Skipped,
                }),
            });
        }
        let report = RtSetupReport {
            lock_memory: if self.lock_memory {
                lock_memory()
            } else {
                StepOutcome::Skipped
            },
            affinity: self.cpu.map_or(StepOutcome::Skipped, pin_to_cpu),
            fifo: self.fifo_priority.map_or(StepOutcome::Skipped, set_fifo),
            timer_slack: self
                .timer_slack_ns
                .map_or(StepOutcome::Skipped, set_timer_slack),
        };
        if self.strict {
            let failed = report
                .steps()
                .iter()
                .find(|(_, o)| o.is_problem())
                .map(|(name, o)| (*name, (*o).clone()));
            if let Some((step, outcome)) = failed {
                return Err(RtSetupError {
                    step,
                    outcome,
                    report: Box::new(report),
                });
            }
        }
        Ok(report)
    }
}

fn lock_memory() -> StepOutcome {
    // SAFETY: plain syscall with flag arguments.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
    if rc == 0 {
        StepOutcome::Applied
    } else {
        StepOutcome::from_errno(last_errno(), &[libc::EPERM, libc::ENOMEM])
    }
}

fn pin_to_cpu(cpu: usize) -> StepOutcome {
    let setsize = 8 * std::mem::size_of::<libc::cpu_set_t>();
    if cpu >= setsize {
        return StepOutcome::from_errno(libc::EINVAL, &[]);
    }
    // SAFETY: cpu_set_t is plain data; zeroed is the empty set; `cpu` is
    // within the set's size; pid 0 is the calling thread.
    let rc = unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_ZERO(&mut set);
        libc::CPU_SET(cpu, &mut set);
        libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set)
    };
    if rc == 0 {
        StepOutcome::Applied
    } else {
        StepOutcome::from_errno(last_errno(), &[libc::EPERM])
    }
}

fn set_timer_slack(ns: u64) -> StepOutcome {
    if ns == 0 {
        // 0 means "back to the thread's default slack" to the kernel, not "none".
        return StepOutcome::from_errno(libc::EINVAL, &[]);
    }
    let ns = libc::c_ulong::try_from(ns).unwrap_or(libc::c_ulong::MAX);
    // SAFETY: plain syscall with integer arguments.
    let rc = unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, ns, 0, 0, 0) };
    if rc == 0 {
        StepOutcome::Applied
    } else {
        StepOutcome::from_errno(last_errno(), &[libc::EPERM])
    }
}

/// The calling thread's timer slack \[ns\] (`prctl(PR_GET_TIMERSLACK)`).
pub fn timer_slack_ns() -> Option<u64> {
    // SAFETY: plain syscall with integer arguments.
    let rc = unsafe { libc::prctl(libc::PR_GET_TIMERSLACK, 0, 0, 0, 0) };
    u64::try_from(rc).ok()
}

/// Set SCHED_FIFO at `priority` on the calling thread (pid 0).
pub(crate) fn set_fifo(priority: i32) -> StepOutcome {
    // SAFETY: plain syscalls; `param` is a valid sched_param.
    let rc = unsafe {
        let min = libc::sched_get_priority_min(libc::SCHED_FIFO);
        let max = libc::sched_get_priority_max(libc::SCHED_FIFO);
        if priority < min || priority > max {
            return StepOutcome::from_errno(libc::EINVAL, &[]);
        }
        let param = libc::sched_param {
            sched_priority: priority,
        };
        libc::sched_setscheduler(0, libc::SCHED_FIFO, &param)
    };
    if rc == 0 {
        StepOutcome::Applied
    } else {
        StepOutcome::from_errno(last_errno(), &[libc::EPERM, libc::EACCES])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_requested_is_all_skipped() {
        let report = RtSetup::default().apply().expect("non-strict");
        assert!(
            report
                .steps()
                .iter()
                .all(|(_, o)| **o == StepOutcome::Skipped)
        );
        assert!(report.warnings().is_empty());
    }

    #[test]
    fn timer_slack_is_set_on_the_calling_thread() {
        std::thread::spawn(|| {
            let before = timer_slack_ns().expect("PR_GET_TIMERSLACK");
            let report = RtSetup {
                timer_slack_ns: Some(1_000),
                ..RtSetup::default()
            }
            .apply()
            .unwrap();
            assert_eq!(report.timer_slack, StepOutcome::Applied);
            assert_eq!(timer_slack_ns(), Some(1_000), "was {before}");
            let zero = RtSetup {
                timer_slack_ns: Some(0),
                ..RtSetup::default()
            }
            .apply()
            .unwrap();
            assert!(zero.timer_slack.is_problem());
        })
        .join()
        .unwrap();
    }

    #[test]
    fn a_cpu_the_process_cannot_run_on_is_an_error_even_when_not_strict() {
        let available = available_cpus().expect("sched_getaffinity");
        assert!(!available.is_empty());
        let absent = available.last().copied().unwrap_or(0) + 1;
        for cpu in [absent, 1 << 20] {
            let err = RtSetup {
                cpu: Some(cpu),
                ..RtSetup::default()
            }
            .apply()
            .expect_err("absent CPU refused");
            assert_eq!(err.step, "cpu_affinity");
            let text = err.to_string();
            assert!(
                text.contains(&format!("no CPU {cpu} to run on"))
                    && text.contains(&cpu_list(&available)),
                "{text}"
            );
        }
        // An available one passes the check (pinning may still be refused).
        assert!(check_cpu(available[0]).is_ok());
        assert_eq!(cpu_list(&[0, 1, 2, 3, 6, 8, 9]), "0-3,6,8-9");
        assert_eq!(cpu_list(&[1]), "1");
    }

    #[test]
    fn bad_priority_is_a_failure_and_a_strict_error() {
        let setup = RtSetup {
            fifo_priority: Some(10_000),
            ..RtSetup::default()
        };
        let report = setup.apply().expect("non-strict never errors");
        assert!(matches!(report.fifo, StepOutcome::Failed { errno, .. } if errno == libc::EINVAL));
        assert_eq!(report.warnings().len(), 1);
        let strict = RtSetup {
            strict: true,
            ..setup
        };
        let err = strict.apply().expect_err("strict");
        assert_eq!(err.step, "sched_fifo");
        assert!(!err.to_string().is_empty());
    }
}
