//! Shared by the ROS 2 tests: run each DDS test inside a network namespace
//! that holds only `lo`, so no DDS packet can leave the machine, whatever
//! the DDS stacks decide.
//!
//! A test calls `isolated("<its name>")` first: outside the namespace this
//! re-runs the test binary, filtered to that test, under `unshare --net`
//! (root) or `unshare --user --map-root-user --net` (unprivileged), after
//! `ip link set lo up; ip link set lo multicast on; ip route add
//! 224.0.0.0/4 dev lo`, asserts it passed and returns `false`; inside, it
//! checks that `lo` is the only interface and returns `true`.
//!
//! When no namespace can be made, the test is skipped with the reason;
//! under `CI` it panics instead, because there DDS traffic must stay
//! provably local and the ROS 2 link must not go untested.

#![allow(dead_code)]

use std::process::Command;

const CHILD_ENV: &str = "CATENARY_NETNS_CHILD";
const READY: &str = "netns: interfaces";

/// The interfaces this process sees (its network namespace's).
pub fn interfaces() -> Vec<String> {
    net_dev().into_iter().map(|(name, _)| name).collect()
}

/// Packets transmitted by interface `iface` so far (`/proc/self/net/dev`).
pub fn tx_packets(iface: &str) -> Option<u64> {
    net_dev()
        .into_iter()
        .find(|(name, _)| name == iface)
        .map(|(_, tx)| tx)
}

/// (interface, transmitted packets) of this network namespace.
fn net_dev() -> Vec<(String, u64)> {
    let dev = std::fs::read_to_string("/proc/self/net/dev").unwrap_or_default();
    dev.lines()
        .skip(2)
        .filter_map(|l| {
            let (name, counters) = l.split_once(':')?;
            // Receive: 8 counters, then transmit: bytes, packets, ...
            let tx = counters.split_whitespace().nth(9)?.parse().ok()?;
            Some((name.trim().to_owned(), tx))
        })
        .collect()
}

/// `true` when the caller runs inside the loopback-only namespace and
/// should do its work; `false` when it was run there (and passed) or was
/// skipped.
pub fn isolated(test: &str) -> bool {
    isolated_with(test, "", &["lo"])
}

/// Like [`isolated`], with `extra` shell commands run in the namespace
/// after the `lo` set-up, and `expected` its interfaces.
pub fn isolated_with(test: &str, extra: &str, expected: &[&str]) -> bool {
    if std::env::var_os(CHILD_ENV).is_some() {
        let mut ifaces = interfaces();
        ifaces.sort();
        let mut want = expected.to_vec();
        want.sort_unstable();
        assert_eq!(ifaces, want, "the namespace holds other interfaces");
        let links = sh("ip -o link show; ip route show table all");
        println!("{READY}: {ifaces:?}\n{links}");
        return true;
    }
    let exe = std::env::current_exe().expect("test binary path");
    let setup = format!(
        "ip link set lo up && ip link set lo multicast on && \
         ip route add 224.0.0.0/4 dev lo && {extra} exec \"$0\" \"$@\""
    );
    let mut reasons = Vec::new();
    for flags in [&["--net"][..], &["--user", "--map-root-user", "--net"][..]] {
        let out = Command::new("unshare")
            .args(flags)
            .args(["--", "sh", "-c", &setup])
            .arg(&exe)
            .args([test, "--exact", "--nocapture", "--test-threads=1"])
            .env(CHILD_ENV, "1")
            .output();
        let out = match out {
            Ok(o) => o,
            Err(e) => {
                reasons.push(format!("unshare {flags:?}: {e}"));
                continue;
            }
        };
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        if !stdout.contains(READY) {
            reasons.push(format!(
                "unshare {flags:?}: {} {}",
                out.status,
                stderr.trim()
            ));
            continue;
        }
        println!("{stdout}");
        eprintln!("{stderr}");
        assert!(
            out.status.success() && stdout.contains("1 passed"),
            "{test} failed inside the namespace ({})",
            out.status
        );
        return false;
    }
    let why = format!(
        "no loopback-only network namespace could be made ({}); the DDS test does not \
         run outside one",
        reasons.join("; ")
    );
    if std::env::var_os("CI").is_some() {
        panic!("{why}");
    }
    eprintln!("skipped {test}: {why}");
    false
}

fn sh(script: &str) -> String {
    Command::new("sh")
        .args(["-c", script])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
        .unwrap_or_default()
}

/// The Python interpreter with the pinned peers, or `None` (skip) when
/// unset; panics when unset under `CI`.
pub fn python_peer() -> Option<std::ffi::OsString> {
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

/// The Fast DDS peer `name` (`fastdds_operator`, `fastdds_rig`), built by
/// tests/fastdds/build.sh into the target directory once; `None`, with the reason printed,
/// where Fast DDS or its code generator is not installed (under `CI` a panic: tools/test.sh
/// installs them).
pub fn fast_dds_peer(name: &str) -> Option<std::path::PathBuf> {
    use std::path::Path;
    let missing: Vec<&str> = [
        ("fastddsgen", "/usr/bin/fastddsgen"),
        ("g++", "/usr/bin/g++"),
        (
            "libfastrtps-dev",
            "/usr/include/fastdds/dds/domain/DomainParticipant.hpp",
        ),
    ]
    .into_iter()
    .filter(|(_, path)| !Path::new(path).exists())
    .map(|(what, _)| what)
    .collect();
    if !missing.is_empty() {
        let why = format!("Fast DDS peer: {} not installed", missing.join(", "));
        assert!(
            std::env::var_os("CI").is_none(),
            "{why} under CI (tools/test.sh installs them)"
        );
        eprintln!("skipped the Fast DDS check: {why}");
        return None;
    }
    // This module is compiled into the root crate's tests and into the bridges crate's.
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let script = [
        manifest.join("tests/fastdds/build.sh"),
        manifest.join("../tests/fastdds/build.sh"),
    ]
    .into_iter()
    .find(|p| p.exists())
    .expect("tests/fastdds/build.sh");
    let out = Command::new("bash")
        .arg(script)
        .arg(Path::new(env!("CARGO_TARGET_TMPDIR")).join("fastdds"))
        .output()
        .expect("run tests/fastdds/build.sh");
    assert!(
        out.status.success(),
        "building the Fast DDS peers failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(std::path::PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()).join(name))
}

/// p-th percentile (0..=100) of sorted `v`.
pub fn percentile(v: &[f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let i = ((p / 100.0) * (v.len() - 1) as f64).round() as usize;
    v[i.min(v.len() - 1)]
}

/// Commands sent in [`lock_step_with_rig`].
pub const LOCK_STEP_CYCLES: u64 = 2_000;

/// Closes the loop with a rig process nobody here wrote (`child`, its stdout piped, serving
/// namespace `ns`): [`LOCK_STEP_CYCLES`] commands in lock step, each answered before the next;
/// checks that every command was answered with nothing lost, duplicated or rejected on either
/// side (the rig prints its counters as JSON at the end) and prints the round-trip latency.
/// `peer` names the rig in messages, `test` the test binary in the reproduce line.
pub fn lock_step_with_rig(mut child: std::process::Child, ns: &str, peer: &str, test: &str) {
    use catenary_bridges::ros2::{Ros2Config, Ros2Node};
    use catenary_bridges::{CommandMode, Link, RigCommand, StatusFlags};
    use std::io::{BufRead, BufReader};
    use std::sync::mpsc;
    use std::time::{Duration, Instant};
    const CYCLES: u64 = LOCK_STEP_CYCLES;
    let (lines_tx, lines) = mpsc::channel::<String>();
    let stdout = child.stdout.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = lines_tx.send(line);
        }
    });
    let ready = lines
        .recv_timeout(Duration::from_secs(30))
        .expect("rig ready");
    assert!(ready.contains("\"ready\": true"), "{ready}");
    println!("{peer} rig: {ready}");

    let node = Ros2Node::emulator(&Ros2Config::with_namespace(ns)).unwrap();
    let mut link = node.emulator_link(0).unwrap();
    assert!(
        link.wait_for_peer(Duration::from_secs(20)),
        "the {peer} rig's endpoints were not discovered"
    );
    link.open().unwrap();

    let command = |seq: u64| {
        let t = seq as f64 * 1e-3;
        RigCommand {
            seq,
            timestamp_ns: seq * 1_000_000,
            status: StatusFlags::VALID,
            pantograph: 0,
            mode: CommandMode::CwHeight,
            cw_height_m: 5.3 + 0.01 * (t * 6.0).sin(),
            cw_velocity_mps: 0.06 * (t * 6.0).cos(),
            contact_force_n: 0.0,
        }
    };
    // Sends `seq` and spins until the answer or `timeout`; the answer's round trip.
    let mut exchange = |seq: u64, timeout: Duration| -> Option<(f64, f64)> {
        let start = Instant::now();
        link.send(&command(seq)).expect("send");
        loop {
            if let Some(m) = link.poll().message() {
                assert_eq!(m.pantograph, 0);
                assert!(m.status.contains(StatusFlags::VALID));
                return Some((start.elapsed().as_secs_f64() * 1e6, m.contact_force_n));
            }
            if start.elapsed() > timeout {
                return None;
            }
            std::hint::spin_loop();
        }
    };
    // Warm-up: discovery completes on each side in its own time, and a best-effort sample
    // sent before the other side has matched its endpoint is dropped there. Commands go out
    // every 50 ms until the first answer; the counted exchanges start after it.
    let warm_up = Instant::now();
    let mut seq = 0;
    loop {
        seq += 1;
        if exchange(seq, Duration::from_millis(50)).is_some() {
            break;
        }
        assert!(
            warm_up.elapsed() < Duration::from_secs(20),
            "the {peer} rig never answered"
        );
    }
    let warm_up_unanswered = seq - 1;
    println!(
        "warm-up: {warm_up_unanswered} commands unanswered before the first answer, {:.0} ms",
        warm_up.elapsed().as_secs_f64() * 1e3
    );
    let mut rtt_us = Vec::with_capacity(CYCLES as usize);
    let mut timeouts = 0u64;
    let mut last_force = 0.0;
    for _ in 0..CYCLES {
        seq += 1;
        match exchange(seq, Duration::from_millis(500)) {
            Some((rtt, force)) => {
                rtt_us.push(rtt);
                last_force = force;
            }
            None => timeouts += 1,
        }
    }
    let last_seq = seq;
    let s = link.stats();
    println!("emulator end: {s:?}, {:?}", link.counts());

    let status = child.wait().expect("rig exit");
    let rest: Vec<String> = lines.try_iter().collect();
    println!("{peer} rig: {rest:?}");
    assert!(status.success(), "rig exited with {status}");
    let rig = rest
        .iter()
        .find(|l| l.contains("\"channel\": 0"))
        .expect("rig counters");
    let field = |name: &str| -> u64 {
        let at = rig.find(&format!("\"{name}\": ")).expect(name) + name.len() + 4;
        rig[at..]
            .split([',', '}'])
            .next()
            .unwrap()
            .trim()
            .parse()
            .unwrap()
    };

    rtt_us.sort_by(f64::total_cmp);
    let p = |q| percentile(&rtt_us, q);
    println!(
        "round trip Rust emulator -> {peer} rig -> Rust, {} samples: p50 {:.0} us, \
         p99 {:.0} us, p99.9 {:.0} us, max {:.0} us \
         (cargo test -p catenary-bridges --features ros2 --test {test} -- --nocapture)",
        rtt_us.len(),
        p(50.0),
        p(99.0),
        p(99.9),
        rtt_us.last().copied().unwrap_or(f64::NAN)
    );
    assert_eq!(timeouts, 0, "commands without an answer after the warm-up");
    // The rig saw every command from its first on (the warm-up's last at the latest) to the
    // end, without a gap, and answered each.
    let (first, last) = (field("first_seq"), field("last_seq"));
    assert!(first <= warm_up_unanswered + 1, "{rig}");
    assert_eq!(last, last_seq, "{rig}");
    assert_eq!(field("commands"), last - first + 1, "{rig}");
    assert_eq!(field("measurements"), field("commands"), "{rig}");
    assert_eq!(
        field("gaps") + field("duplicates_or_late") + field("bad"),
        0,
        "{rig}"
    );
    assert_eq!(s.sent, last_seq);
    assert_eq!(
        s.received,
        CYCLES + 1,
        "every answer after the warm-up's first"
    );
    assert_eq!(
        s.rejected.total() + s.gaps + s.duplicates + s.out_of_order,
        0,
        "{s:?}"
    );
    assert!(
        (50.0..300.0).contains(&last_force),
        "implausible contact force from the rig: {last_force} N"
    );
}
