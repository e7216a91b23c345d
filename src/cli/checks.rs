//! Checks of command-line values shared by several commands, each naming the option and what
//! it expects, so that a bad value is refused before any work.

use anyhow::{Result, bail};
use catenary::model::Line;
use catenary::spec::plausible::{self, Plausible, readable};

/// A modal cut-off: finite, above 0 and at most the emulator's largest
/// ([`catenary::emulator::config::MAX_CUT_OFF_HZ`]; above it the eigensolver would look for
/// modes the mesh cannot carry, for as long as it takes).
///
/// # Errors
/// Naming `option` and the range.
pub fn cut_off_hz(option: &str, hz: f64) -> Result<f64> {
    use catenary::emulator::config::MAX_CUT_OFF_HZ;
    if !(hz.is_finite() && hz > 0.0 && hz <= MAX_CUT_OFF_HZ) {
        bail!(
            "{option} {}: expected a cut-off above 0 and at most {MAX_CUT_OFF_HZ} Hz",
            readable(hz)
        );
    }
    Ok(hz)
}

/// A value within a plausible range ([`catenary::spec::plausible`]), as the configs check it.
///
/// # Errors
/// Naming `option` and the range.
pub fn plausible(option: &str, value: f64, range: &Plausible) -> Result<f64> {
    if !range.contains(value) {
        bail!(
            "{option} {}: expected {}",
            readable(value),
            range.expectation()
        );
    }
    Ok(value)
}

/// An element length for `line`: plausible, and at most the shortest span (a run file's
/// `simulation.element_length_m` is checked the same way).
///
/// # Errors
/// Naming `option` and what was expected.
pub fn element_length_m(option: &str, h: f64, line: &Line) -> Result<f64> {
    plausible(option, h, &plausible::ELEMENT_LENGTH_M)?;
    let shortest = line.shortest_span_m();
    if h > shortest {
        bail!(
            "{option} {}: expected at most the shortest span ({} m)",
            readable(h),
            readable(shortest)
        );
    }
    Ok(h)
}

/// Largest SCHED_FIFO priority Linux grants (`sched_get_priority_max(SCHED_FIFO)`).
const MAX_FIFO_PRIORITY: i32 = 99;

/// A SCHED_FIFO priority, 1–99: out of range, the set-up would only warn that the kernel
/// refused it, and the run would go on without the priority asked for.
///
/// # Errors
/// Naming the option and the range.
pub fn fifo_priority(priority: Option<i32>) -> Result<()> {
    match priority {
        Some(p) if !(1..=MAX_FIFO_PRIORITY).contains(&p) => {
            bail!(
                "--fifo-priority {p}: expected a SCHED_FIFO priority from 1 to {MAX_FIFO_PRIORITY}"
            )
        }
        _ => Ok(()),
    }
}

/// A timer slack of at least 1 ns (0 would reset the thread to the default slack of 50 µs)
/// and shorter than the loop period (a sleep could then wake up a whole period late).
///
/// # Errors
/// Naming the option and the range.
pub fn timer_slack_ns(slack_ns: Option<u64>, period_ns: u64) -> Result<()> {
    match slack_ns {
        Some(s) if s == 0 || s >= period_ns => bail!(
            "--timer-slack-ns {s}: expected 1 ns or more and less than the loop period \
             ({period_ns} ns)"
        ),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_out_of_range_are_refused_naming_the_option() {
        assert_eq!(cut_off_hz("--max-hz", 80.0).unwrap(), 80.0);
        for bad in [0.0, -5.0, f64::NAN, f64::INFINITY, 1e9] {
            let e = cut_off_hz("--max-hz", bad).unwrap_err().to_string();
            assert!(
                e.starts_with("--max-hz ") && e.contains("at most 1000 Hz"),
                "{e}"
            );
        }
        assert!(fifo_priority(None).is_ok() && fifo_priority(Some(80)).is_ok());
        for bad in [0, -3, 100, 1000] {
            let e = fifo_priority(Some(bad)).unwrap_err().to_string();
            assert!(e.contains("from 1 to 99"), "{e}");
        }
        assert!(timer_slack_ns(None, 500_000).is_ok() && timer_slack_ns(Some(1), 500_000).is_ok());
        for bad in [0, 500_000, 99_999_999_999_999] {
            let e = timer_slack_ns(Some(bad), 500_000).unwrap_err().to_string();
            assert!(e.contains("less than the loop period (500000 ns)"), "{e}");
        }
        let e = plausible("--span-m", 1e300, &plausible::SPAN_LENGTH_M)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("--span-m 1e300: expected"), "{e}");
    }
}
