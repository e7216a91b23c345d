//! `catenary emulate` and `catenary replay` end to end on a small line: the simulated rig over
//! loopback, the MCAP recording read back by the PyPI `mcap` package (the real peer), a
//! bit-exact replay of the recording, and a short wall-clock run that reports its timing.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn catenary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_catenary"))
}

/// A small emulation: the 8-span run of the common helpers at 1 kHz for 2.5 s, 30 Hz modes,
/// against the reference rig.
fn config(dir: &Path) -> PathBuf {
    config_with_rig(dir, &reference_rig())
}

/// `configs/rigs/reference-rig.toml`.
fn reference_rig() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/rigs/reference-rig.toml")
}

/// [`config`] against the rig config `rig`.
fn config_with_rig(dir: &Path, rig: &Path) -> PathBuf {
    common::small_run(dir);
    let text = format!(
        "schema_version = 1\nrun = \"run.toml\"\nrig = \"{}\"\nrate_hz = 1000.0\nduration_s = 2.5\nmax_hz = 30.0\narm_cycles = 50\n",
        rig.display()
    );
    let path = dir.join("emulate.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn python_peer() -> Option<std::ffi::OsString> {
    match std::env::var_os("CATENARY_PYTHON") {
        Some(p) => Some(p),
        None if std::env::var_os("CI").is_some() => {
            panic!("CATENARY_PYTHON is unset under CI: run the suite through tools/test.sh")
        }
        None => {
            eprintln!("skipped the Python check: CATENARY_PYTHON is unset (tools/test.sh sets it)");
            None
        }
    }
}

#[test]
fn emulate_records_mcap_that_python_reads_and_replay_reproduces() {
    let dir = common::scratch("emulate-cli");
    let cfg = config(&dir);
    let mcap = dir.join("run.mcap");
    let out = catenary()
        .current_dir(&dir)
        .args([
            "emulate",
            cfg.to_str().unwrap(),
            "--sim-clock",
            "--json",
            "--record",
        ])
        .arg(&mcap)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["final_state"], "stopped");
    assert_eq!(report["final_reason"], "end_of_run");
    assert_eq!(report["running_cycles"], 2500);
    let cycles = report["cycles"].as_u64().unwrap();
    // Two pantographs: one record each per cycle.
    assert_eq!(report["recording"]["written"].as_u64(), Some(2 * cycles));
    assert_eq!(report["recording"]["dropped"].as_u64(), Some(0));
    // Both pantographs, each over its own part of the section, emulated and offline, 0–20 Hz
    // and unfiltered.
    // The model's counters: one step per running cycle, at least one iteration each.
    let mc = &report["model_counters"];
    assert_eq!(mc["steps"], report["running_cycles"], "{mc}");
    assert!(mc["iterations"].as_u64() >= mc["steps"].as_u64(), "{mc}");
    let limit_w = report["created_power_limit_w"].as_f64().unwrap();
    assert_eq!(limit_w, 150.0);
    assert_eq!(report["created_power_window_s"].as_f64(), Some(0.25));
    let pantographs = report["pantographs"]
        .as_array()
        .expect("per-pantograph forces");
    assert_eq!(pantographs.len(), 2);
    for (i, p) in pantographs.iter().enumerate() {
        for side in ["hil", "offline", "full"] {
            let std = p[side]["std_n"].as_f64().expect("0–20 Hz σ");
            let raw = &p[format!("{side}_raw")];
            let raw_std = raw["std_n"].as_f64().expect("raw σ");
            let above = raw["std_above_lowpass_n"].as_f64().expect("σ above 20 Hz");
            assert!(
                std > 1.0 && raw_std > above && above > 0.0,
                "pantograph {i} {side}: {p}"
            );
        }
        // The full FEM ran the same case: its σ is that of the same pantograph over the same
        // section, within what the 30 Hz model's truncation moves it (measured: offline
        // +14 % and +27 % against the full FEM).
        let (off, full) = (
            p["offline"]["std_n"].as_f64().unwrap(),
            p["full"]["std_n"].as_f64().unwrap(),
        );
        println!("pantograph {i}: σ offline {off:.2} N, full FEM {full:.2} N");
        assert!((off - full).abs() < 0.4 * full, "pantograph {i}: {p}");
        let running = report["running_cycles"].as_u64().unwrap();
        for limit in ["range", "rate", "acceleration"] {
            let n = p["command_clipped"][limit]
                .as_u64()
                .expect("clipped cycles");
            assert!(n <= running, "pantograph {i} {limit}: {p}");
        }
        let (a, b) = (
            p["section_m"][0].as_f64().unwrap(),
            p["section_m"][1].as_f64().unwrap(),
        );
        assert!(a >= 150.0 && b > a, "pantograph {i}: {p}");
        // The interface's energy balance and the largest power it created, per pantograph:
        // a run that ended normally stayed below the supervisor's limit.
        assert!(p["interface_energy_j"].as_f64().unwrap().is_finite(), "{p}");
        let largest = p["largest_created_power_w"]
            .as_f64()
            .expect("a whole window");
        assert!(largest < limit_w, "pantograph {i}: {largest} W");
    }

    if let Some(python) = python_peer() {
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/read_mcap.py");
        let p = Command::new(python)
            .arg(script)
            .arg(&mcap)
            .arg("/emulator/pantograph1/cycle")
            .arg(cycles.to_string())
            .output()
            .unwrap();
        println!("{}", String::from_utf8_lossy(&p.stdout));
        assert!(p.status.success(), "{}", String::from_utf8_lossy(&p.stderr));
    }

    assert_replay_reproduces(&dir, &mcap);
}

/// `catenary replay` of `mcap` (run in `dir`, where the model cache is) reproduces every
/// recorded output.
/// `catenary emulate CFG --sim-clock --no-offline --duration-s 0.5 --record MCAP` in `dir`,
/// which must succeed.
fn record_short_run(dir: &Path, cfg: &Path, mcap: &Path) {
    let out = catenary()
        .current_dir(dir)
        .args([
            "emulate",
            cfg.to_str().unwrap(),
            "--sim-clock",
            "--no-offline",
        ])
        .args(["--duration-s", "0.5", "--record", mcap.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn assert_replay_reproduces(dir: &Path, mcap: &Path) {
    let r = catenary()
        .current_dir(dir)
        .args(["replay", mcap.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&r.stdout);
    println!("{text}");
    assert!(
        r.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(text.contains(" 0 differ"), "{text}");
}

#[test]
fn short_wall_clock_run_reports_its_timing() {
    let dir = common::scratch("emulate-wall");
    let cfg = config(&dir);
    let out = catenary()
        .current_dir(&dir)
        .args([
            "emulate",
            cfg.to_str().unwrap(),
            "--duration-s",
            "0.5",
            "--no-offline",
            "--spin-us",
            "100",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    // Timing is reported, never asserted (shared machine): only that the report is there.
    assert!(
        stdout.contains("emulator loop (spinning the last 100 µs of each period):"),
        "{stdout}"
    );
    assert!(stdout.contains("bare sleep loop"), "{stdout}");
    assert!(stdout.contains("deviation"), "{stdout}");
}

/// Runs `catenary ARGS`: its exit status and its standard error.
fn status_and_stderr(args: &[&str]) -> (std::process::ExitStatus, String) {
    let out = catenary().args(args).output().unwrap();
    (
        out.status,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_configs_and_links_are_refused_with_clear_errors() {
    let dir = common::scratch("emulate-bad");
    let cfg = dir.join("bad.toml");
    std::fs::write(&cfg, "schema_version = 1\nrate_hz = 2\n").unwrap();
    let (status, err) = status_and_stderr(&["emulate", cfg.to_str().unwrap()]);
    assert!(!status.success());
    assert!(err.contains("bad.toml") && err.contains("rate_hz"), "{err}");
    std::fs::write(&cfg, "schema_version = 1\nrate_hzz = 2000\n").unwrap();
    let (_, err) = status_and_stderr(&["emulate", cfg.to_str().unwrap()]);
    assert!(err.contains("rate_hzz"), "{err}");
    // A command-line override is blamed on its option, not on the config file.
    let good = config(&dir);
    for (args, expected) in [
        (
            &["--rate-hz", "0"][..],
            "--rate-hz 0: expected 10–100000 Hz",
        ),
        (
            &["--duration-s", "1e6"][..],
            "--duration-s 1000000: expected at most 20000000 cycles (20000 s at 1000 Hz)",
        ),
        (
            &["--max-hz", "0"][..],
            "--max-hz 0: expected a cut-off above 0",
        ),
        (
            &["--connect-timeout-s", "1e12"][..],
            "--connect-timeout-s: expected a number of seconds above 0 and at most 3600",
        ),
        // A CPU that does not exist is bad input, not a refused permission: an error naming
        // the option and the CPUs there are, not a warning.
        (
            &["--cpu", "100000", "--sim-clock"][..],
            "--cpu 100000: no CPU 100000 to run on: this process may use CPU(s) 0",
        ),
        // Out of the kernel's range the set-up would only warn, and the run go on without.
        (
            &["--fifo-priority", "0", "--sim-clock"][..],
            "--fifo-priority 0: expected a SCHED_FIFO priority from 1 to 99",
        ),
        (
            &["--timer-slack-ns", "99999999999999"][..],
            "--timer-slack-ns 99999999999999: expected 1 ns or more and less than the loop period (1000000 ns)",
        ),
        (
            &["--causality", "displacement-in", "--invert-lag"][..],
            "--invert-lag: needs the force-in causality",
        ),
        // Longer than the line: the run would stop at its end, short of the time asked for.
        (
            &["--duration-s", "600", "--sim-clock"][..],
            "--duration-s 600: expected at most",
        ),
        (
            &["--record", "no-such-directory/run.mcap", "--sim-clock"][..],
            "--record no-such-directory/run.mcap: its directory no-such-directory does not exist",
        ),
    ] {
        let (status, err) =
            status_and_stderr(&[&["emulate", good.to_str().unwrap()][..], args].concat());
        assert!(!status.success(), "{args:?}");
        assert!(
            err.contains(expected) && !err.contains("emulate.toml"),
            "{args:?}: {err}"
        );
    }
    // `catenary rig` refuses the same CPU, naming its option, before it opens its link.
    let (status, err) = status_and_stderr(&[
        "rig",
        good.to_str().unwrap(),
        "--link",
        "iceoryx2:catenary-test/no-such-cpu",
        "--cpu",
        "100000",
    ]);
    assert!(!status.success());
    assert!(
        err.contains("--cpu 100000: no CPU 100000 to run on"),
        "{err}"
    );
    // And a running time whose cycles could not be counted (they used to wrap the limit).
    let (status, err) = status_and_stderr(&[
        "rig",
        good.to_str().unwrap(),
        "--link",
        "iceoryx2:catenary-test/huge-duration",
        "--duration-s",
        "1e16",
    ]);
    assert!(!status.success());
    assert!(
        err.contains("--duration-s 10000000000000000: expected at most 20000000 cycles"),
        "{err}"
    );
    // A recording never replaces a config, nor an existing file without --overwrite.
    let existing = dir.join("earlier.mcap");
    std::fs::write(&existing, b"an earlier measurement").unwrap();
    for (record, expected) in [
        (good.clone(), "that is the input"),
        (dir.join("run.toml"), "that is the input"),
        (existing.clone(), "the file exists; pass --overwrite"),
        (dir.clone(), "is a directory"),
    ] {
        let (status, err) = status_and_stderr(&[
            "emulate",
            good.to_str().unwrap(),
            "--record",
            record.to_str().unwrap(),
        ]);
        assert!(!status.success(), "--record {}", record.display());
        assert!(
            err.contains(expected),
            "--record {}: {err}",
            record.display()
        );
    }
    assert_eq!(std::fs::read(&existing).unwrap(), b"an earlier measurement");
    // A spin margin as long as the period (0.5 ms at 2 kHz), refused before the model is built.
    let (status, err) = status_and_stderr(&["emulate", "--spin-us", "500"]);
    assert!(!status.success());
    assert!(
        err.contains("--spin-us 500") && err.contains("[0, 500) µs"),
        "{err}"
    );
    // An unknown transport, and a CAN bus that cannot carry the loop (refused before the model
    // is built or any link opened).
    let (status, err) = status_and_stderr(&["emulate", "--link", "udp:9000"]);
    assert!(!status.success());
    assert!(
        err.contains("udp:9000") && err.contains("expected one of"),
        "{err}"
    );
    let (status, err) = status_and_stderr(&[
        "emulate",
        "--link",
        "can:vcan0,bitrate=500000",
        "--rate-hz",
        "1000",
    ]);
    assert_eq!(status.code(), Some(2), "{err}");
    assert!(
        err.contains("can:vcan0,bitrate=500000")
            && err.contains("500 kbit/s")
            && err.contains("81.0 %")
            && err.contains("lower the loop rate"),
        "{err}"
    );
}

/// `augment_droppers = true` gives the emulator a model with one pseudo-mode per dropper (its
/// own cache file), and a recording of such a run replays bit-exactly.
#[test]
fn emulate_with_dropper_pseudo_modes_records_and_replays() {
    let dir = common::scratch("emulate-cli-mta");
    let cfg = config(&dir);
    let text = std::fs::read_to_string(&cfg).unwrap() + "augment_droppers = true\n";
    let aug_cfg = dir.join("emulate-mta.toml");
    std::fs::write(&aug_cfg, text).unwrap();
    let run = |cfg: &Path, record: Option<&Path>| -> serde_json::Value {
        let mut c = catenary();
        c.current_dir(&dir)
            .args(["emulate", cfg.to_str().unwrap(), "--sim-clock", "--json"]);
        if let Some(r) = record {
            c.arg("--record").arg(r);
        }
        let out = c.output().unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{stdout}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_str(&stdout).unwrap()
    };
    let mcap = dir.join("mta.mcap");
    let plain = run(&cfg, None);
    let aug = run(&aug_cfg, Some(&mcap));
    let modes = |r: &serde_json::Value| r["modes"].as_u64().unwrap();
    // 8 spans of 5 droppers (configs/lines/beijing-tianjin.toml).
    assert_eq!(
        modes(&aug),
        modes(&plain) + 40,
        "one pseudo-mode per dropper"
    );
    assert_eq!(aug["final_reason"], "end_of_run");
    let cache: Vec<String> = std::fs::read_dir(dir.join("out/cache"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        cache.iter().any(|n| n.ends_with("hz-mta.modal")),
        "{cache:?}"
    );
    assert!(cache.iter().any(|n| n.ends_with("hz.modal")), "{cache:?}");
    assert_replay_reproduces(&dir, &mcap);
}

/// A rig whose actuator delay (5 ms) the uncompensated coupling does not take: the run ends
/// in the safe state on the created-power check, exits 1 and says why (with `--json` too).
#[test]
fn an_active_coupling_ends_in_the_safe_state_and_says_why() {
    let dir = common::scratch("emulate-active");
    let rig = std::fs::read_to_string(reference_rig())
        .unwrap()
        .replace("delay_s = 0.002 ", "delay_s = 0.005 ");
    assert!(
        rig.contains("delay_s = 0.005 "),
        "the reference rig's delay key moved"
    );
    let slow = dir.join("slow-rig.toml");
    std::fs::write(&slow, rig).unwrap();
    let cfg = config_with_rig(&dir, &slow);
    let out = catenary()
        .current_dir(&dir)
        .args([
            "emulate",
            cfg.to_str().unwrap(),
            "--sim-clock",
            "--no-offline",
            "--no-full-reference",
            "--no-compensation",
            "--json",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON report");
    assert_eq!(report["left_running"][1], "safe", "{report}");
    assert_eq!(report["left_running"][2], "active_interface", "{report}");
    assert!(
        err.contains("created more than 150 W over 0.25 s") && err.contains("max_created_power_w"),
        "{err}"
    );
}

/// Ctrl-C during a run is the operator's stop: the run ends `Stopped (Operator)`, the report is
/// printed, the recording is finished and replays bit for bit, and the exit status is the
/// shell's 130.
#[test]
fn sigint_stops_the_run_and_finishes_the_report_and_the_recording() {
    let dir = common::scratch("emulate-sigint");
    let cfg = config(&dir);
    let mcap = dir.join("interrupted.mcap");
    let child = catenary()
        .current_dir(&dir)
        .args([
            "emulate",
            cfg.to_str().unwrap(),
            "--no-offline",
            "--no-full-reference",
            "--record",
            mcap.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The recording is created when the loop starts (after the model and the bare loop).
    common::wait_for_file(&mcap);
    std::thread::sleep(std::time::Duration::from_millis(500));
    // SAFETY: sending a signal to our own child process.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGINT) }, 0);
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{stdout}\n{stderr}");
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("SIGINT: stopping"), "{stderr}");
    assert!(
        stdout.contains("final state Stopped (Operator)"),
        "{stdout}"
    );
    // Stopped before the end: fewer running cycles than the 2.5 s of the config.
    let running: u64 = stdout
        .split(" running)")
        .next()
        .and_then(|s| s.rsplit('(').next())
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or_else(|| panic!("no running-cycle count in:\n{stdout}"));
    assert!(running < 2_500, "{running} running cycles");
    assert_replay_reproduces(&dir, &mcap);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `catenary rig --connect-timeout-s` bounds how long a socketcand rig retries the emulator's
/// server (it was a fixed 30 s whatever the option said).
#[test]
fn a_socketcand_rig_gives_up_after_its_connect_timeout() {
    let started = std::time::Instant::now();
    let (status, err) = status_and_stderr(&[
        "rig",
        "--link",
        "socketcand:127.0.0.1:1",
        "--connect-timeout-s",
        "1",
    ]);
    let waited = started.elapsed();
    assert!(!status.success());
    assert!(
        err.contains("no socketcand server answered at 127.0.0.1:1 within 1s"),
        "{err}"
    );
    // It retried for the timeout, and not for the old 30 s (a bound far above any noise).
    assert!(
        waited >= std::time::Duration::from_millis(900)
            && waited < std::time::Duration::from_secs(20),
        "gave up after {waited:?}"
    );
}

/// A recording that fails during the run (here a file-size limit, as a full disk would) keeps
/// the run's report and names the first cause, not the later failure to finish the file.
#[test]
fn a_failed_recording_keeps_the_report_and_names_its_first_cause() {
    let dir = common::scratch("emulate-record-fails");
    let cfg = config(&dir);
    let mcap = dir.join("limited.mcap");
    // The model cache first (its file is larger than the limit below).
    let warm = catenary()
        .current_dir(&dir)
        .args([
            "emulate",
            cfg.to_str().unwrap(),
            "--sim-clock",
            "--no-offline",
        ])
        .args(["--duration-s", "0.1"])
        .output()
        .unwrap();
    assert!(
        warm.status.success(),
        "{}",
        String::from_utf8_lossy(&warm.stderr)
    );
    // 64 KiB: the run's records need megabytes. SIGXFSZ ignored: the write fails with EFBIG.
    let script = format!(
        "trap '' XFSZ; ulimit -f 64; exec \"{}\" emulate \"{}\" --sim-clock --no-offline --record \"{}\"",
        env!("CARGO_BIN_EXE_catenary"),
        cfg.display(),
        mcap.display()
    );
    let out = Command::new("sh")
        .arg("-c")
        .arg(&script)
        .current_dir(&dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{stdout}\n{stderr}");
    assert!(!out.status.success(), "{stderr}");
    assert!(
        stdout.contains("final state Stopped (EndOfRun)"),
        "{stdout}"
    );
    assert!(
        stderr.contains("the recording failed") && stderr.contains("File too large"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A recording keeps its config files: after the rig file was edited, `catenary replay`
/// still reproduces the recording (from its copy) and names the file that changed;
/// `--from-disk` replays on today's file, differs, and names it again. After the config files
/// are gone, the replay still reproduces the recording.
#[test]
fn a_replay_runs_on_the_recordings_configs_and_names_the_one_that_changed() {
    let dir = common::scratch("emulate-changed-rig");
    let rig = dir.join("rig.toml");
    std::fs::copy(reference_rig(), &rig).unwrap();
    let cfg = config_with_rig(&dir, &rig);
    let mcap = dir.join("run.mcap");
    record_short_run(&dir, &cfg, &mcap);
    assert_replay_reproduces(&dir, &mcap);
    let text = std::fs::read_to_string(&rig).unwrap();
    // The actuator delay the compensation cancels (the rig's noise would not do: the inputs
    // are recorded).
    std::fs::write(&rig, text.replace("delay_s = 0.002 ", "delay_s = 0.003 ")).unwrap();
    let replay = |extra: &[&str]| {
        let out = catenary()
            .current_dir(&dir)
            .args(["replay", mcap.to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap();
        let (stdout, stderr) = (
            String::from_utf8_lossy(&out.stdout).to_string(),
            String::from_utf8_lossy(&out.stderr).to_string(),
        );
        println!("{stdout}{stderr}");
        (out.status.success(), stdout, stderr)
    };
    // From the recording's copies: reproduced, and the edited file named.
    let (ok, stdout, stderr) = replay(&[]);
    assert!(ok && stdout.contains(" 0 differ"), "{stdout}{stderr}");
    assert!(
        stderr.contains("rig.toml: changed or missing since the recording")
            && stderr.contains("the replay uses the recording's copy"),
        "{stderr}"
    );
    // From today's files: the edited delay changes the outputs.
    let (ok, stdout, stderr) = replay(&["--from-disk"]);
    assert!(!ok, "{stdout}");
    assert!(
        stderr.contains("rig.toml: its SHA-256 differs from the recording's"),
        "{stderr}"
    );
    assert!(
        stdout.contains("(changed since the recording:") && stdout.contains("rig.toml)"),
        "{stdout}"
    );
    // Every config file gone: the recording still replays as it was made.
    for f in ["rig.toml", "run.toml", "line-8.toml", "emulate.toml"] {
        std::fs::remove_file(dir.join(f)).unwrap();
    }
    let (ok, stdout, stderr) = replay(&[]);
    assert!(ok && stdout.contains(" 0 differ"), "{stdout}{stderr}");
    let (ok, _, stderr) = replay(&["--from-disk"]);
    // The error names the key that names the missing file.
    assert!(
        !ok && stderr.contains("key `run`: cannot read the file it names")
            && stderr.contains("run.toml: No such file"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A recording with one flipped byte, or cut short, is refused by `catenary replay` with a
/// message that says it is damaged and where (record and bytes), exit status 2, no panic.
#[test]
fn a_replay_of_a_damaged_or_truncated_recording_says_where() {
    let dir = common::scratch("emulate-damaged-recording");
    let cfg = config(&dir);
    let mcap = dir.join("run.mcap");
    record_short_run(&dir, &cfg, &mcap);
    let bytes = std::fs::read(&mcap).unwrap();
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 0xff;
    let cases = [
        (
            "flipped.mcap",
            flipped,
            vec!["damaged recording", "chunk, bytes "],
        ),
        (
            "truncated.mcap",
            bytes[..bytes.len() / 2].to_vec(),
            vec!["damaged recording", "truncated"],
        ),
        (
            "empty.mcap",
            Vec::new(),
            vec!["damaged recording", "shorter than the MCAP magic"],
        ),
    ];
    for (name, content, expected) in cases {
        let file = dir.join(name);
        std::fs::write(&file, content).unwrap();
        let out = catenary()
            .current_dir(&dir)
            .args(["replay", file.to_str().unwrap()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        for e in expected {
            assert!(stderr.contains(e), "{name}: `{e}` not in {stderr}");
        }
        // The file is named once, and no cause is printed twice.
        assert_eq!(stderr.matches(name).count(), 1, "{stderr}");
        let line = stderr.lines().next().unwrap_or("");
        for part in line.split(": ") {
            assert_eq!(line.matches(part).count(), 1, "`{part}` repeated in {line}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `catenary rt-check` advises with the options a user types (`--cpu`, `--fifo-priority`),
/// never with the names of `RtSetup`'s fields.
#[test]
fn rt_check_advice_names_the_command_line_options() {
    let out = catenary().args(["rt-check"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for internal in ["RtSetup", "fifo_priority", "lock_memory", "spin_us"] {
        assert!(!text.contains(internal), "`{internal}` in:\n{text}");
    }
    let line = |name: &str| {
        text.lines()
            .find(|l| l.split_whitespace().nth(1) == Some(name))
            .unwrap_or_else(|| panic!("no {name} in:\n{text}"))
            .to_owned()
    };
    assert!(line("isolated_cpus").contains("--cpu N"), "{text}");
    let fifo = line("sched_fifo");
    assert!(
        fifo.starts_with("bad") || fifo.contains("--fifo-priority P"),
        "{fifo}"
    );
    assert!(line("memlock").contains("--lock-memory"), "{text}");
    // The JSON carries the same advice.
    let out = catenary().args(["rt-check", "--json"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let isolated = v["items"]
        .as_array()
        .unwrap()
        .iter()
        .find(|i| i["name"] == "isolated_cpus")
        .unwrap();
    assert!(
        isolated["advice"].as_str().unwrap().contains("--cpu N"),
        "{isolated}"
    );
}
