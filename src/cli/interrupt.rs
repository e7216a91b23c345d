//! Ctrl-C (SIGINT) and SIGTERM during a loop: the operator's stop.
//!
//! - `catenary emulate` ([`StopOnSignal::install`]): the run ends as a stop from the
//!   operator's desk does (state `stopped`, reason `operator`, the last command held), the
//!   report is printed and the recording is finished.
//! - `catenary rig` ([`StopOnSignal::install_flag`]): the rig reports an emergency stop to
//!   the emulator for a few cycles, then its report is printed.
//!
//! A second signal, or a signal once the loop has ended (the offline references, the report),
//! ends the process at once.

use anyhow::{Context, Result};
use catenary_bridges::{OperatorPanel, OperatorRequest};
use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::time::Duration;

/// The signal that stopped the run (0: none).
static RECEIVED: AtomicI32 = AtomicI32::new(0);

/// The signal that stopped the run, if one did: the command then exits with 128 + it, as a
/// shell reports a process ended by it, after its report.
pub fn received() -> Option<i32> {
    match RECEIVED.load(Ordering::Acquire) {
        0 => None,
        s => Some(s),
    }
}

/// A thread that turns the first SIGINT or SIGTERM into a stop request on a panel.
pub struct StopOnSignal {
    loop_over: Arc<AtomicBool>,
}

impl StopOnSignal {
    /// Installs the handlers; the loop must take requests from `panel`.
    ///
    /// # Errors
    /// When the handlers cannot be registered.
    pub fn install(panel: OperatorPanel) -> Result<Self> {
        Self::install_with(
            "the rig's command holds its last value; the report and the recording are finished",
            " (the recording is not finished)",
            move || {
                // An operator's request may be pending for a cycle: retry until taken.
                for _ in 0..1000 {
                    if panel.submit(OperatorRequest::Stop).is_ok() {
                        break;
                    }
                    std::thread::sleep(Duration::from_millis(1));
                }
            },
        )
    }

    /// Installs the handlers; the first signal sets `stop`, which the loop must watch.
    ///
    /// # Errors
    /// When the handlers cannot be registered.
    pub fn install_flag(stop: Arc<AtomicBool>, what_happens: &'static str) -> Result<Self> {
        Self::install_with(what_happens, "", move || {
            stop.store(true, Ordering::Release)
        })
    }

    /// Installs the handlers: the first signal runs `on_stop` (once) after saying
    /// `what_happens`; a second one ends the process, saying `lost` besides.
    fn install_with(
        what_happens: &'static str,
        lost: &'static str,
        on_stop: impl Fn() + Send + 'static,
    ) -> Result<Self> {
        let mut signals =
            Signals::new([SIGINT, SIGTERM]).context("registering SIGINT and SIGTERM")?;
        let loop_over = Arc::new(AtomicBool::new(false));
        let over = Arc::clone(&loop_over);
        std::thread::Builder::new()
            .name("stop-on-signal".into())
            .spawn(move || {
                let mut seen = 0;
                for signal in signals.forever() {
                    seen += 1;
                    let name = if signal == SIGINT {
                        "SIGINT"
                    } else {
                        "SIGTERM"
                    };
                    if over.load(Ordering::Acquire) {
                        eprintln!("{name}: ending");
                        std::process::exit(128 + signal);
                    }
                    if seen > 1 {
                        eprintln!("{name} again: ending at once{lost}");
                        std::process::exit(128 + signal);
                    }
                    RECEIVED.store(signal, Ordering::Release);
                    eprintln!("{name}: stopping ({what_happens}); {name} again ends at once");
                    on_stop();
                }
            })
            .context("starting the signal thread")?;
        Ok(Self { loop_over })
    }

    /// The loop has ended: a signal from now on ends the process at once.
    pub fn loop_ended(&self) {
        self.loop_over.store(true, Ordering::Release);
    }
}
