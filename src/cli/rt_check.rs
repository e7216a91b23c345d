//! `catenary rt-check`: the machine's real-time readiness, with advice.

use anyhow::Result;
use catenary_realtime::rt_check::{RtCheckReport, Verdict};
use std::process::ExitCode;

/// The options of `catenary emulate` and `catenary rig` that act on a readiness item, as the
/// advice names them (the realtime crate's advice says what to do, not which option does it).
const OPTION_HINTS: &[(&str, &str)] = &[
    (
        "sched_fifo",
        "catenary emulate, rig: --fifo-priority P, 1 to 99",
    ),
    ("memlock", "catenary emulate: --lock-memory"),
    ("isolated_cpus", "catenary emulate, rig: --cpu N"),
    (
        "cpu_governor",
        "catenary emulate: --spin-us S keeps the loop's core awake before each deadline",
    ),
];

/// The report with each item's advice followed by the command-line options that act on it,
/// where one does: not for a refused SCHED_FIFO (the privilege comes first), nor for a CPU
/// frequency that is not scaled.
fn with_option_hints(mut report: RtCheckReport) -> RtCheckReport {
    for item in &mut report.items {
        let applies = match item.name {
            "sched_fifo" => item.verdict != Verdict::Bad,
            "cpu_governor" => item.verdict == Verdict::Warn,
            _ => true,
        };
        if let Some((_, hint)) = OPTION_HINTS.iter().find(|(name, _)| *name == item.name)
            && applies
        {
            item.advice = format!("{} [{hint}]", item.advice);
        }
    }
    report
}

/// Prints the readiness report (or JSON). Exits 0: the check informs, it does not fail a run.
pub fn run(json: bool) -> Result<ExitCode> {
    let report = with_option_hints(catenary_realtime::rt_check::check());
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        let text = report.to_string();
        // The report's lines are separated, not terminated: end the last one too.
        if text.ends_with('\n') {
            print!("{text}");
        } else {
            println!("{text}");
        }
    }
    Ok(ExitCode::SUCCESS)
}
