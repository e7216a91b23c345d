//! [`MonotonicClock`]: the OS `CLOCK_MONOTONIC` with absolute `clock_nanosleep`.

use crate::clock::Clock;

const NS_PER_S: u64 = 1_000_000_000;

/// The machine's `CLOCK_MONOTONIC`, read with `clock_gettime` and slept on
/// with `clock_nanosleep(TIMER_ABSTIME)` (absolute deadlines do not drift).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MonotonicClock;

impl MonotonicClock {
    /// Create the clock (zero-sized).
    ///
    /// # Real-time
    /// Real-time safe.
    pub const fn new() -> Self {
        Self
    }

    /// Resolution reported by `clock_getres(CLOCK_MONOTONIC)` in ns, if any.
    ///
    /// # Real-time
    /// Real-time safe (one syscall), but meant for set-up and checks.
    pub fn resolution_ns() -> Option<u64> {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `ts` is a valid, writable timespec.
        let rc = unsafe { libc::clock_getres(libc::CLOCK_MONOTONIC, &mut ts) };
        (rc == 0).then(|| timespec_to_ns(&ts))
    }
}

fn timespec_to_ns(ts: &libc::timespec) -> u64 {
    let sec = u64::try_from(ts.tv_sec).unwrap_or(0);
    let nsec = u64::try_from(ts.tv_nsec).unwrap_or(0);
    sec.saturating_mul(NS_PER_S).saturating_add(nsec)
}

fn ns_to_timespec(ns: u64) -> libc::timespec {
    libc::timespec {
        tv_sec: libc::time_t::try_from(ns / NS_PER_S).unwrap_or(libc::time_t::MAX),
        // Always < 1e9, fits every `c_long`.
        tv_nsec: (ns % NS_PER_S) as libc::c_long,
    }
}

impl Clock for MonotonicClock {
    /// # Real-time
    /// Real-time safe: `clock_gettime` is served by the vDSO on Linux.
    fn now_ns(&self) -> u64 {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always
        // exists on Linux, so the call cannot fail with valid arguments.
        unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
        timespec_to_ns(&ts)
    }

    /// Sleeps with `clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME)`, retrying
    /// on `EINTR`. Any other error returns at once (the loop then spins).
    ///
    /// # Real-time
    /// Real-time safe.
    fn sleep_until_ns(&self, deadline_ns: u64) {
        let ts = ns_to_timespec(deadline_ns);
        loop {
            // SAFETY: `ts` is a valid timespec; the remainder pointer may be
            // null for absolute sleeps.
            let rc = unsafe {
                libc::clock_nanosleep(
                    libc::CLOCK_MONOTONIC,
                    libc::TIMER_ABSTIME,
                    &ts,
                    core::ptr::null_mut(),
                )
            };
            if rc != libc::EINTR {
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timespec_round_trip() {
        let ns = 12 * NS_PER_S + 345_678_901;
        assert_eq!(timespec_to_ns(&ns_to_timespec(ns)), ns);
    }

    #[test]
    fn monotonic_advances_and_sleeps() {
        let clock = MonotonicClock::new();
        let t0 = clock.now_ns();
        clock.sleep_until_ns(t0 + 200_000);
        assert!(clock.now_ns() >= t0 + 200_000);
        clock.spin_until_ns(t0 + 300_000);
        assert!(clock.now_ns() >= t0 + 300_000);
        assert!(MonotonicClock::resolution_ns().is_some());
    }
}
