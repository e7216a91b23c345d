//! End to end over ROS 2, inside a loopback-only network namespace:
//! `catenary emulate --link ros2:<ns>` against a rig played by Eclipse
//! Cyclone DDS (PyPI `cyclonedds`, tests/python/ros2_rig.py), by eProsima
//! Fast DDS (Debian's libfastrtps, tests/fastdds/rig.cpp), and by
//! `catenary rig --link ros2:<ns>` in a second process; and the operator
//! services called by a Cyclone DDS and a Fast DDS client. Checks the JSON
//! reports' link counters and that the run ended normally.

#[path = "../bridges/tests/ros2_common/mod.rs"]
mod ros2_common;

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use serde_json::Value;

const DURATION_S: &str = "2";

fn catenary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_catenary"))
}

/// A small emulation at 1 kHz: one pantograph at 100 km/h on the 8-span test line (1 m
/// elements, modes below 30 Hz: the model builds in about a second instead of the main job's
/// minute), with a supervisor that tolerates a 0.2 s stall of this shared machine (the defaults
/// trip after 10 ms; this test is about the link, whose counters it checks directly).
fn config(name: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let dir = common::scratch(name);
    common::short_line(&dir, 8, 1.0);
    let run = format!(
        "schema_version = 1\nname = \"small single\"\nline = \"line-8.toml\"\nspeed_kmh = 100.0\n\
         [[pantographs]]\nconfig = {p:?}\n[section]\nfirst_support = 3\nlast_support = 5\n\
         [simulation]\ntime_step_s = 0.001\n",
        p = root.join("pantographs/beijing-tianjin.toml"),
    );
    std::fs::write(dir.join("run.toml"), run).unwrap();
    let path = dir.join("emulate.toml");
    let text = format!(
        "schema_version = 1\n\
         run = \"run.toml\"\n\
         rig = {rig:?}\n\
         rate_hz = 1000.0\n\
         max_hz = 30.0\n\
         causality = \"force_in\"\n\
         arm_cycles = 200\n\
         [compensation]\n\
         enabled = true\n\
         [supervisor]\n\
         stale_after_cycles = 200\n\
         max_input_age_cycles = 400\n\
         anomaly_window_cycles = 400\n\
         max_anomalies_per_window = 400.0\n",
        rig = common::transport_rig(&dir),
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn emulate(config: &Path, ns: &str) -> Child {
    catenary()
        .arg("emulate")
        .arg(config)
        .args(["--link", &format!("ros2:{ns}"), "--json", "--no-offline"])
        .args(["--duration-s", DURATION_S, "--connect-timeout-s", "60"])
        .stdout(Stdio::piped())
        .spawn()
        .expect("start catenary emulate")
}

fn report(child: Child, what: &str) -> Value {
    let out = child.wait_with_output().expect(what);
    let text = String::from_utf8_lossy(&out.stdout);
    println!("{what}: {}\n{text}", out.status);
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{what}: not JSON ({e}): {text}"))
}

/// Samples the sensor-data QoS (best effort, keep last) may lose, per cent of those sent: DDS
/// drops a sample when a descheduled reader's history overflows, which a loaded CI machine
/// provokes about once in a few thousand. Every loss must still be accounted for.
const LOSS_BUDGET_PERCENT: u64 = 1;

/// The emulator's report shows a normal stop and a clean link: no duplicates, reorderings or
/// rejects, and losses (sequence numbers never seen) within [`LOSS_BUDGET_PERCENT`].
fn check_emulator(r: &Value) {
    assert_eq!(r["final_state"], "stopped", "{r:#}");
    assert_eq!(r["final_reason"], "end_of_run", "{r:#}");
    let l = &r["links"][0];
    for k in ["duplicates", "out_of_order"] {
        assert_eq!(l[k], 0, "links[0].{k}: {l:#}");
    }
    let (gaps, lost) = (l["gaps"].as_u64().unwrap(), l["dropped"].as_u64().unwrap());
    assert!(gaps <= lost, "{l:#}");
    let received = l["received"].as_u64().unwrap() + l["superseded"].as_u64().unwrap();
    assert!(
        100 * lost <= LOSS_BUDGET_PERCENT * (received + lost),
        "{lost} measurements lost: {l:#}"
    );
    let rejected: u64 = l["rejected"]
        .as_object()
        .expect("rejected counts")
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(rejected, 0, "{l:#}");
    let running = r["running_cycles"].as_u64().unwrap();
    let delivered = l["received"].as_u64().unwrap() + l["superseded"].as_u64().unwrap();
    assert!(running >= 1_000, "only {running} cycles running");
    assert!(
        delivered >= running,
        "{delivered} measurements in {running} cycles: {l:#}"
    );
}

#[test]
fn emulate_against_a_cyclone_dds_rig() {
    let _pair = common::one_pair_at_a_time();
    if !ros2_common::isolated("emulate_against_a_cyclone_dds_rig") {
        return;
    }
    let Some(python) = ros2_common::python_peer() else {
        return;
    };
    let mut rig = Command::new(python);
    rig.arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/ros2_rig.py"));
    emulate_against(rig, "/e2e_cyclone", "Cyclone DDS rig");
}

/// `catenary emulate --link ros2:…` against the Fast DDS rig (tests/fastdds/rig.cpp): the same
/// checks as against the Cyclone one.
#[test]
fn emulate_against_a_fast_dds_rig() {
    let _pair = common::one_pair_at_a_time();
    if !ros2_common::isolated("emulate_against_a_fast_dds_rig") {
        return;
    }
    let Some(peer) = ros2_common::fast_dds_peer("fastdds_rig") else {
        return;
    };
    emulate_against(Command::new(peer), "/e2e_fastdds_rig", "Fast DDS rig");
}

/// Runs `catenary emulate` against `rig` (a rig process taking ros2_rig.py's options) in `ns`;
/// checks both reports: a normal stop, a clean link, every loss accounted for.
fn emulate_against(mut rig: Command, ns: &str, what: &str) {
    let rig = rig
        .args(["--namespace", ns, "--dt-s", "0.001"])
        .args(["--idle-exit-s", "1", "--startup-timeout-s", "120"])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("start the {what}: {e}"));
    let emulator = emulate(&config(&format!("ros2-e2e{}", ns.replace('/', "-"))), ns);
    let r = report(emulator, "catenary emulate");
    let rig = rig.wait_with_output().expect("rig");
    let rig_out = String::from_utf8_lossy(&rig.stdout);
    println!("{what}: {}\n{rig_out}", rig.status);
    assert!(rig.status.success());
    check_emulator(&r);
    let counts: Value = rig_out
        .lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .find(|v| v.get("channel").is_some())
        .expect("rig counters");
    assert_eq!(counts["duplicates_or_late"], 0, "{counts}");
    assert_eq!(counts["bad"], 0, "{counts}");
    assert_eq!(counts["commands"], counts["measurements"], "{counts}");
    let n = |k: &str| counts[k].as_u64().unwrap();
    assert!(n("commands") >= 1_000, "{counts}");
    // Every command between the first and the last the rig saw is either answered or lost.
    assert_eq!(
        n("commands") + n("lost"),
        n("last_seq") - n("first_seq") + 1,
        "{counts}"
    );
    assert!(n("gaps") <= n("lost"), "{counts}");
    assert!(
        100 * n("lost") <= LOSS_BUDGET_PERCENT * (n("commands") + n("lost")),
        "{counts}"
    );
}

#[test]
fn emulate_and_rig_as_two_processes() {
    let _pair = common::one_pair_at_a_time();
    if !ros2_common::isolated("emulate_and_rig_as_two_processes") {
        return;
    }
    let config = config("ros2-e2e-rig");
    let rig = catenary()
        .arg("rig")
        .arg(&config)
        .args([
            "--link",
            "ros2:/e2e_rig",
            "--json",
            "--connect-timeout-s",
            "120",
        ])
        .stdout(Stdio::piped())
        .spawn()
        .expect("start catenary rig");
    let emulator = emulate(&config, "/e2e_rig");
    let r = report(emulator, "catenary emulate");
    let rig = report(rig, "catenary rig");
    check_emulator(&r);
    assert_eq!(rig["end"], "emulator_stopped", "{rig:#}");
}

/// The operator services: the emulator stays armed until a Cyclone DDS client calls
/// `<ns>/start` (`std_srvs/srv/Trigger`, rmw_cyclonedds encoding), refuses a second start
/// while running, and stops on `<ns>/stop` 1.5 s later, before its 5 s duration; the latched
/// `<ns>/state` topic shows armed → running → stopped (operator). On DDS domain 5
/// (`--link ros2:<ns>,domain=5`), which the peers must share to see each other at all.
#[test]
fn an_operator_starts_and_stops_the_run_over_ros2_services() {
    let _pair = common::one_pair_at_a_time();
    if !ros2_common::isolated("an_operator_starts_and_stops_the_run_over_ros2_services") {
        return;
    }
    let Some(python) = ros2_common::python_peer() else {
        return;
    };
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python");
    let mut operator = Command::new(&python);
    operator.arg(dir.join("ros2_operator.py"));
    operator_session(&python, operator, "/e2e_operator", 5, "");
}

/// The same session with the operator played by eProsima Fast DDS (Debian's libfastrtps,
/// tests/fastdds/operator.cpp) speaking rmw_fastrtps's service encoding (the request id in the
/// RTPS inline QoS, no header), against `--link ros2:<ns>,domain=6,rmw=fastrtps`. The rig is
/// still Cyclone DDS: both vendors on one domain.
#[test]
fn a_fast_dds_operator_starts_and_stops_the_run_over_ros2_services() {
    let _pair = common::one_pair_at_a_time();
    if !ros2_common::isolated("a_fast_dds_operator_starts_and_stops_the_run_over_ros2_services") {
        return;
    }
    let Some(python) = ros2_common::python_peer() else {
        return;
    };
    let Some(peer) = ros2_common::fast_dds_peer("fastdds_operator") else {
        return;
    };
    let o = operator_session(
        &python,
        Command::new(peer),
        "/e2e_fastdds",
        6,
        ",rmw=fastrtps",
    );
    assert_eq!(o["peer"], "fastdds", "{o:#}");
    assert_eq!(
        o["foreign_replies"], 0,
        "every reply was for its call: {o:#}"
    );
}

/// One operator session: a Cyclone DDS rig (`python`), the `operator` (its arguments added
/// here), and `catenary emulate --operator-start` on `ns` and `domain` with `link_extra`
/// appended to the link; checks the run and the calls, and returns the operator's JSON.
fn operator_session(
    python: &std::ffi::OsStr,
    mut operator: Command,
    ns: &str,
    domain: u16,
    link_extra: &str,
) -> Value {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python");
    let domain_arg = domain.to_string();
    let rig = Command::new(python)
        .arg(dir.join("ros2_rig.py"))
        .args([
            "--namespace",
            ns,
            "--dt-s",
            "0.001",
            "--domain",
            &domain_arg,
        ])
        .args(["--idle-exit-s", "1", "--startup-timeout-s", "120"])
        .stdout(Stdio::piped())
        .spawn()
        .expect("start the Cyclone DDS rig");
    let operator = operator
        .args(["--namespace", ns, "--run-s", "1.5", "--timeout-s", "120"])
        .args(["--domain", &domain_arg])
        .stdout(Stdio::piped())
        .spawn()
        .expect("start the operator");
    let emulator = catenary()
        .arg("emulate")
        .arg(config(&format!("ros2-e2e-operator-{domain}")))
        .args([
            "--link",
            &format!("ros2:{ns},domain={domain}{link_extra}"),
            "--json",
            "--no-offline",
        ])
        // The duration bounds the run (and the bare-loop comparison before it): without the
        // operator's stop it would end by itself, with reason end_of_run.
        .args(["--duration-s", "5", "--connect-timeout-s", "60"])
        .arg("--operator-start")
        .stdout(Stdio::piped())
        .spawn()
        .expect("start catenary emulate");
    // The operator ends by itself (its waits are bounded); an emulator whose start never came
    // would stay armed for good, so it gets a deadline after the operator's end.
    let op = operator.wait_with_output().expect("operator");
    let op_text = String::from_utf8_lossy(&op.stdout);
    println!("operator: {}\n{op_text}", op.status);
    let mut emulator = emulator;
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
    while emulator.try_wait().expect("catenary emulate").is_none() {
        if std::time::Instant::now() > deadline {
            let _ = emulator.kill();
            panic!("catenary emulate still running 30 s after the operator ended: {op_text}");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let out = emulator.wait_with_output().expect("catenary emulate");
    let text = String::from_utf8_lossy(&out.stdout);
    println!("catenary emulate: {}\n{text}", out.status);
    let r: Value = serde_json::from_str(&text).expect("emulator report");
    let _ = rig.wait_with_output();
    assert!(out.status.success(), "an operator's stop is a normal end");
    assert!(op.status.success());
    assert_eq!(r["final_state"], "stopped", "{r:#}");
    assert_eq!(r["final_reason"], "operator", "{r:#}");
    let running = r["running_cycles"].as_u64().unwrap();
    // 1.5 s between the calls at 1 kHz; the calls themselves take a few ms each.
    assert!(
        (1_000..10_000).contains(&running),
        "{running} cycles running"
    );
    let o: Value = serde_json::from_str(op_text.trim()).expect("operator JSON");
    let calls = o["calls"].as_array().expect("calls");
    assert_eq!(calls.len(), 3, "{o:#}");
    assert_eq!(calls[0]["success"], true, "start: {o:#}");
    assert!(
        calls[0]["message"].as_str().unwrap().contains("running"),
        "{o:#}"
    );
    assert_eq!(calls[1]["success"], false, "second start: {o:#}");
    assert!(
        calls[1]["message"].as_str().unwrap().contains("refused"),
        "{o:#}"
    );
    assert_eq!(calls[2]["success"], true, "stop: {o:#}");
    let states: Vec<&str> = o["states"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["state"].as_str().unwrap())
        .collect();
    for want in ["armed", "running", "stopped"] {
        assert!(states.contains(&want), "state {want} not seen: {o:#}");
    }
    let last = o["states"].as_array().unwrap().last().unwrap();
    assert_eq!(last["reason"], "operator", "{o:#}");
    o
}
