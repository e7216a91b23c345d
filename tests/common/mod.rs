//! Helpers shared by the integration tests that run the `catenary` binary on small lines.
#![allow(dead_code)] // each test binary uses only some of the helpers

use std::path::{Path, PathBuf};

/// Held by each test that runs a wall-clock emulator–rig pair, for its whole run: within one
/// test binary the pairs run one after the other (cargo runs the binaries one at a time).
/// Side by side, two or three 1 kHz loops and their rigs overloaded the 2-core CI machine: 6.5 %
/// (iceoryx2) and 10 % (CAN FD, three pairs) of the periods missed, the force-in loop went
/// unstable and the supervisor faulted on `implausible_input`, as it should. These tests check
/// the transports, not how many loops the machine carries.
static ONE_PAIR_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Takes [`ONE_PAIR_AT_A_TIME`] (a failed test poisons the lock; the next one still runs).
pub fn one_pair_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    ONE_PAIR_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("catenary-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// The Beijing–Tianjin line with `spans` spans and `element_m` elements, written into `dir`.
pub fn short_line(dir: &Path, spans: usize, element_m: f64) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let text = std::fs::read_to_string(root.join("lines/beijing-tianjin.toml")).expect("line");
    let text: String = text
        .lines()
        .map(|l| match l.split_whitespace().next() {
            Some("count") => format!("count = {spans}"),
            Some("target_element_length_m") => format!("target_element_length_m = {element_m}"),
            _ => l.to_owned(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    let path = dir.join(format!("line-{spans}.toml"));
    std::fs::write(&path, text).expect("write line");
    path
}

/// A small two-pantograph run: 8 spans of the Beijing–Tianjin line, 1 m elements, 2 ms steps,
/// section supports 3–5 (150–250 m).
pub fn small_run(dir: &Path) -> PathBuf {
    short_line(dir, 8, 1.0);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let pantograph = root.join("pantographs/beijing-tianjin.toml");
    let run = format!(
        r#"schema_version = 1
name = "small double"
line = "line-8.toml"
speed_kmh = 350.0
[[pantographs]]
config = "{p}"
[[pantographs]]
config = "{p}"
behind_leading_m = 40.0
[section]
first_support = 3
last_support = 5
[simulation]
time_step_s = 0.002
"#,
        p = pantograph.display()
    );
    let path = dir.join("run.toml");
    std::fs::write(&path, run).expect("write run");
    path
}

/// The rig of the transport tests, written into `dir`: the reference rig with a fast actuator
/// (no transport delay, 200 Hz bandwidth) instead of its 2 ms and 40 Hz.
///
/// With the reference actuator the force-in loop of [`small_run`] at 1 kHz is barely damped
/// (docs/hil.md, "Above 20 Hz"): on the simulated clock, with no transport in the loop, the
/// trailing pantograph's unfiltered measured force had σ 155 N over the section (80 N offline)
/// and reached 831 N in the run, against the supervisor's 1 000 N plausibility limit; a
/// stalled process on the CI machine pushed it over (`implausible_input`). With this actuator
/// the same run measured σ 87 N and at most 401 N, and its set-point acceleration was clipped
/// in under 2 % of the cycles (the reference rig's 200 m/s², 17–19 % at 1 kHz: most of the
/// ringing, docs/hil.md "The command's acceleration limit"). Those figures are from the
/// earlier command limiter; with the braking-curve limiter the reference actuator at 1 kHz
/// gives σ 152 N, at most 704 N, and 16–17 % of the cycles clipped (docs/hil.md). These
/// tests check the transports; how well the emulator serves a slow actuator is measured in
/// docs/hil.md.
pub fn transport_rig(dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/rigs");
    let text = std::fs::read_to_string(root.join("reference-rig.toml")).expect("reference rig");
    let fast = text
        .lines()
        .map(|l| match l.split('=').next().map(str::trim) {
            Some("delay_s") => "delay_s = 0.0".to_owned(),
            Some("bandwidth_hz") => "bandwidth_hz = 200.0".to_owned(),
            _ => l.to_owned(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert!(fast.contains("delay_s = 0.0") && fast.contains("bandwidth_hz = 200.0"));
    let path = dir.join("transport-rig.toml");
    std::fs::write(&path, fast).expect("write rig");
    path
}

/// Waits until `path` exists (a recording a child process creates when its loop starts); fails
/// after five minutes.
#[allow(dead_code)]
pub fn wait_for_file(path: &Path) {
    let started = std::time::Instant::now();
    while !path.exists() {
        assert!(
            started.elapsed() < std::time::Duration::from_secs(300),
            "{} did not appear: the run did not start",
            path.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}
