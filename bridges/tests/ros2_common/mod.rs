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

/// p-th percentile (0..=100) of sorted `v`.
pub fn percentile(v: &[f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let i = ((p / 100.0) * (v.len() - 1) as f64).round() as usize;
    v[i.min(v.len() - 1)]
}
