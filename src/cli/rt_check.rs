//! `catenary rt-check`: the machine's real-time readiness, with advice.

use anyhow::Result;
use std::process::ExitCode;

/// Prints the readiness report (or JSON). Exits 0: the check informs, it does not fail a run.
pub fn run(json: bool) -> Result<ExitCode> {
    let report = catenary_realtime::rt_check::check();
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{report}");
    }
    Ok(ExitCode::SUCCESS)
}
