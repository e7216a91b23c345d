//! `catenary emulate --link iceoryx2:…` end to end: against the PyPI `iceoryx2` Python client
//! playing the rig (a real peer nobody here wrote), and against `catenary rig --link
//! iceoryx2:…` as a second process. Each checks the JSON report: a normal stop, ≥ 10⁴ cycles,
//! and link counters without gaps, duplicates, reorderings or rejections.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

fn catenary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_catenary"))
}

fn python() -> Option<std::ffi::OsString> {
    match std::env::var_os("CATENARY_PYTHON") {
        Some(p) => Some(p),
        None if std::env::var_os("CI").is_some() => {
            panic!("CATENARY_PYTHON is unset under CI: run the suite through tools/test.sh")
        }
        None => {
            eprintln!("skipped the Python peer: CATENARY_PYTHON is unset (tools/test.sh sets it)");
            None
        }
    }
}

/// A service prefix of this test alone (parallel tests and re-runs never share services).
fn prefix(what: &str) -> String {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    format!("catenary-test/cli-{what}-{}-{nanos}", std::process::id())
}

const RATE_HZ: f64 = 1000.0;
const DURATION_S: f64 = 11.0;

/// The small two-pantograph run at 100 km/h (the 400 m line lasts longer than `DURATION_S`),
/// at `RATE_HZ`. The supervisor tolerates 200 silent cycles and does not check input ages:
/// this shared 2-core VM deschedules a process for up to ~18 ms (measured: the emulator's own
/// cycle deviation reached 17.7 ms), which would trip the default 10-cycle staleness with any
/// remote rig; the test checks the transport, not the machine's real-time ability.
fn config(dir: &Path) -> PathBuf {
    let run = common::small_run(dir);
    let text = std::fs::read_to_string(&run).unwrap();
    std::fs::write(&run, text.replace("speed_kmh = 350.0", "speed_kmh = 100.0")).unwrap();
    let rig = common::transport_rig(dir);
    let text = format!(
        "schema_version = 1\nrun = \"run.toml\"\nrig = \"{}\"\nrate_hz = {RATE_HZ}\nduration_s = {DURATION_S}\nmax_hz = 30.0\narm_cycles = 50\n[supervisor]\nstale_after_cycles = 200\nmax_input_age_cycles = 0\n",
        rig.display()
    );
    let path = dir.join("emulate.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Kills a peer left running by a failed test.
struct Peer(Option<Child>);

impl Drop for Peer {
    fn drop(&mut self) {
        if let Some(mut c) = self.0.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// `catenary rig CONFIG --link iceoryx2:PREFIX EXTRA…`, waiting long for the emulator (which
/// builds its model first: tens of seconds on a loaded VM), stdout and stderr piped.
fn rig_process(cfg: &Path, prefix: &str, extra: &[&str]) -> Peer {
    let rig = catenary()
        .args(["rig", cfg.to_str().unwrap()])
        .args(["--link", &format!("iceoryx2:{prefix}")])
        .args(["--duration-s", "300", "--connect-timeout-s", "240"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start catenary rig");
    Peer(Some(rig))
}

fn emulate(cfg: &Path, prefix: &str) -> serde_json::Value {
    let out = catenary()
        .args(["emulate", cfg.to_str().unwrap()])
        .args(["--link", &format!("iceoryx2:{prefix}")])
        .args([
            "--json",
            "--no-offline",
            "--duration-s",
            &DURATION_S.to_string(),
        ])
        .stderr(Stdio::inherit())
        .output()
        .unwrap();
    // The report is printed even when the run ends in the safe or fault state: show it.
    assert!(
        out.status.success(),
        "catenary emulate failed: {:?}; its report:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout)
    );
    serde_json::from_slice(&out.stdout).expect("JSON report")
}

/// A normal stop after ≥ 10⁴ cycles, and clean counters on both channels.
/// `answers_each_command`: the rig sends one measurement per command (the Python rig), so the
/// emulator cannot receive more measurements than it sent commands; a rig on its own clock
/// (`catenary rig`) sends at its own rate, and the bound does not apply.
fn check_report(report: &serde_json::Value, answers_each_command: bool) {
    assert_eq!(report["final_reason"], "end_of_run", "{report}");
    assert_eq!(report["final_state"], "stopped", "{report}");
    let cycles = report["cycles"].as_u64().unwrap();
    assert!(cycles >= 10_000, "{cycles} cycles");
    let links = report["links"].as_array().unwrap();
    assert_eq!(links.len(), 2);
    for (i, l) in links.iter().enumerate() {
        for key in [
            "gaps",
            "dropped",
            "duplicates",
            "out_of_order",
            "back_pressure",
        ] {
            assert_eq!(l[key], 0, "links[{i}].{key}: {l}");
        }
        let rejected: u64 = l["rejected"]
            .as_object()
            .unwrap()
            .values()
            .map(|v| v.as_u64().unwrap())
            .sum();
        assert_eq!(rejected, 0, "links[{i}].rejected: {l}");
        // Every cycle sent a command; nearly every one was answered (the first ones go
        // out before the rig has subscribed).
        let (sent, received) = (l["sent"].as_u64().unwrap(), l["received"].as_u64().unwrap());
        let superseded = l["superseded"].as_u64().unwrap();
        assert!(received + superseded >= 10_000, "links[{i}]: {l}");
        if answers_each_command {
            assert!(received + superseded <= sent, "links[{i}]: {l}");
        }
    }
}

#[test]
fn emulate_against_the_python_rig() {
    let Some(python) = python() else { return };
    let _serial = common::one_pair_at_a_time();
    let dir = common::scratch("iceoryx2-python");
    let cfg = config(&dir);
    let prefix = prefix("python");
    let client = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/iceoryx2_client.py");
    let rig = Command::new(python)
        .arg(client)
        .args(["rig", "--prefix", &prefix, "--pantographs", "2", "--json"])
        .args(["--idle-s", "1", "--duration-s", "120"])
        .stdout(Stdio::piped())
        .spawn()
        .expect("start the Python client");
    let mut rig = Peer(Some(rig));
    let report = emulate(&cfg, &prefix);
    let out = rig.0.take().unwrap().wait_with_output().unwrap();
    assert!(out.status.success(), "Python client failed");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    println!("emulator links: {}\nPython rig: {summary}", report["links"]);
    check_report(&report, true);
    for (i, p) in summary["pantographs"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        assert_eq!(p["commands"]["missing"], 0, "pantograph {i}: {summary}");
        assert_eq!(
            p["commands"]["duplicates_or_late"], 0,
            "pantograph {i}: {summary}"
        );
        assert_eq!(p["rejected"], 0, "pantograph {i}: {summary}");
        // Every measurement the rig sent while the emulator listened reached it (fresh or
        // superseded); "unheard" ones were answers after the emulator had closed.
        let l = &report["links"][i];
        let delivered = l["received"].as_u64().unwrap() + l["superseded"].as_u64().unwrap();
        // The answer to the last command may land after the emulator's last poll.
        let sent = p["measurements_sent"].as_u64().unwrap() - p["unheard"].as_u64().unwrap();
        assert!(sent - delivered <= 1, "pantograph {i}: {summary} {l}");
        // Every command the emulator sent reached the rig.
        assert_eq!(
            p["commands"]["messages"], l["sent"],
            "pantograph {i}: {summary} {l}"
        );
    }
}

#[test]
fn emulate_against_catenary_rig_in_another_process() {
    let _serial = common::one_pair_at_a_time();
    let dir = common::scratch("iceoryx2-rig");
    let cfg = config(&dir);
    let prefix = prefix("rig");
    let mut rig = rig_process(&cfg, &prefix, &[]);
    let report = emulate(&cfg, &prefix);
    let out = rig.0.take().unwrap().wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "catenary rig failed: {:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    println!("emulator links: {}", report["links"]);
    check_report(&report, false);
}

/// A rig started with the other causality refuses the emulator's commands: it reports an
/// actuator fault, the emulator ends in the fault state (`rig_fault`) instead of a normal end,
/// and both exit non-zero naming the cause.
#[test]
fn a_rig_of_the_other_causality_is_a_rig_fault_not_a_normal_run() {
    let _serial = common::one_pair_at_a_time();
    let dir = common::scratch("iceoryx2-causality");
    let cfg = config(&dir);
    let prefix = prefix("causality");
    let mut rig = rig_process(&cfg, &prefix, &["--causality", "displacement-in"]);
    let out = catenary()
        .args(["emulate", cfg.to_str().unwrap()])
        .args(["--link", &format!("iceoryx2:{prefix}")])
        .args(["--json", "--no-offline", "--duration-s", "2"])
        .output()
        .unwrap();
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON report");
    assert!(!out.status.success(), "{report}");
    assert_eq!(report["final_state"], "stopped", "{report}");
    assert_eq!(report["final_reason"], "rig_fault", "{report}");
    let rig_out = rig.0.take().unwrap().wait_with_output().unwrap();
    let rig_err = String::from_utf8_lossy(&rig_out.stderr);
    assert!(!rig_out.status.success(), "{rig_err}");
    assert!(
        rig_err.contains("command(s) refused") && rig_err.contains("--causality"),
        "{rig_err}"
    );
}

/// Ctrl-C on `catenary rig` in the middle of a run is its operator's stop: the rig reports an
/// emergency stop, prints its report and exits with 130; the emulator leaves running for the
/// fault state on it (`rig_fault`), not for a silent rig some cycles later, and fails.
#[test]
fn sigint_on_the_rig_is_an_emergency_stop_the_emulator_hears() {
    let _serial = common::one_pair_at_a_time();
    let dir = common::scratch("iceoryx2-rig-sigint");
    let cfg = config(&dir);
    let prefix = prefix("rig-sigint");
    let mcap = dir.join("run.mcap");
    let mut rig = rig_process(&cfg, &prefix, &["--json"]);
    let emulator = catenary()
        .args(["emulate", cfg.to_str().unwrap(), "--json", "--no-offline"])
        .args(["--link", &format!("iceoryx2:{prefix}")])
        .args(["--duration-s", "8", "--record", mcap.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start catenary emulate");
    let mut emulator = Peer(Some(emulator));
    // The recording is created when the emulator's loop starts; then let it run a while.
    common::wait_for_file(&mcap);
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let rig = rig.0.take().unwrap();
    // SAFETY: sending a signal to our own child process.
    assert_eq!(unsafe { libc::kill(rig.id() as i32, libc::SIGINT) }, 0);
    let rig_out = rig.wait_with_output().unwrap();
    let rig_err = String::from_utf8_lossy(&rig_out.stderr);
    assert_eq!(rig_out.status.code(), Some(130), "{rig_err}");
    assert!(rig_err.contains("SIGINT: stopping"), "{rig_err}");
    let rig_report: serde_json::Value = serde_json::from_slice(&rig_out.stdout).expect("JSON");
    assert_eq!(rig_report["end"], "interrupted", "{rig_report}");
    let out = emulator.0.take().unwrap().wait_with_output().unwrap();
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON report");
    assert!(!out.status.success(), "{report}");
    assert_eq!(report["left_running"][1], "fault", "{report}");
    assert_eq!(report["left_running"][2], "rig_fault", "{report}");
    // Stopped well before the 8 s of the run.
    let running = report["running_cycles"].as_u64().unwrap();
    assert!(running < 6 * RATE_HZ as u64, "{running} running cycles");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A rig started at half the emulator's rate (`--rate-hz`) is not refused (the messages carry
/// no rate), but each side reports the other's rate as it saw it and warns.
#[test]
fn a_rig_at_another_rate_is_reported_by_both_sides() {
    let _serial = common::one_pair_at_a_time();
    let dir = common::scratch("iceoryx2-rig-rate");
    let cfg = config(&dir);
    let prefix = prefix("rig-rate");
    let rig_hz = RATE_HZ / 2.0;
    let mut rig = rig_process(&cfg, &prefix, &["--json", "--rate-hz", &rig_hz.to_string()]);
    let out = catenary()
        .args(["emulate", cfg.to_str().unwrap(), "--json", "--no-offline"])
        .args(["--link", &format!("iceoryx2:{prefix}")])
        .args(["--duration-s", "3"])
        .output()
        .unwrap();
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON report");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let rig_out = rig.0.take().unwrap().wait_with_output().unwrap();
    let rig_report: serde_json::Value = serde_json::from_slice(&rig_out.stdout).expect("JSON");
    println!(
        "emulator: {} {}\nrig: {} {}",
        report["rig_rate_hz"],
        report["rate_warnings"],
        rig_report["emulator_rate_hz"],
        rig_report["rate_warnings"]
    );
    // Overruns of this shared machine lower the figures by some per cent; the rates are a
    // factor 2 apart.
    for (i, hz) in report["rig_rate_hz"].as_array().unwrap().iter().enumerate() {
        let hz = hz.as_f64().expect("a rate");
        assert!((hz / rig_hz - 1.0).abs() < 0.25, "channel {i}: {hz}");
    }
    for (i, hz) in rig_report["emulator_rate_hz"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let hz = hz.as_f64().expect("a rate");
        assert!((hz / RATE_HZ - 1.0).abs() < 0.25, "channel {i}: {hz}");
    }
    let warnings = report["rate_warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 2, "{report}");
    assert!(
        warnings[0]
            .as_str()
            .unwrap()
            .contains("this emulator runs at 1000 Hz"),
        "{warnings:?}"
    );
    assert!(
        stderr.contains("warning: channel 0: the rig sent"),
        "{stderr}"
    );
    let rig_warnings = rig_report["rate_warnings"].to_string();
    assert!(
        rig_warnings.contains("this rig runs at 500 Hz"),
        "{rig_warnings}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A rig that never connects: the report says the run never started because the rig never
/// answered within the connect timeout, naming the link and channels (not `Stopped
/// (Operator)`: nobody stopped it), the JSON says so in `never_started` with the final reason
/// `no_rig`, and the exit status is non-zero.
#[test]
fn a_rig_that_never_answers_is_reported_as_such() {
    let dir = common::scratch("iceoryx2-no-rig");
    let cfg = config(&dir);
    let prefix = prefix("no-rig");
    let link = format!("iceoryx2:{prefix}");
    let run = |json: bool| {
        let mut c = catenary();
        c.current_dir(&dir)
            .args(["emulate", cfg.to_str().unwrap(), "--no-offline"])
            .args(["--link", &link, "--connect-timeout-s", "0.5"]);
        if json {
            c.arg("--json");
        }
        c.output().unwrap()
    };
    let out = run(false);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert_eq!(out.status.code(), Some(2), "{stdout}\n{stderr}");
    let expected = format!(
        "--link {link}: the rig never answered: no measurement on channel(s) 0, 1 within the \
         connect timeout of 0.5 s (--connect-timeout-s)"
    );
    assert!(
        stdout.contains(&format!("the run never started: {expected}")),
        "{stdout}"
    );
    assert!(
        !stdout.contains("Operator") && !stdout.contains("section"),
        "{stdout}"
    );
    assert!(stderr.contains(&expected), "{stderr}");
    let out = run(true);
    assert_eq!(out.status.code(), Some(2));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["never_started"].as_str(), Some(expected.as_str()), "{v}");
    assert_eq!(v["final_reason"], "no_rig", "{v}");
    assert!(v["started_at_cycle"].is_null());
    let _ = std::fs::remove_dir_all(&dir);
}
