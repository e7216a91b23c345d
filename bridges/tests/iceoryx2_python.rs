//! The iceoryx2 link against a real peer nobody here wrote: PyPI
//! `iceoryx2==0.10.0` driven by `examples/iceoryx2_client.py` as the rig.
//! Closes the loop for 2·10⁴ cycles (every command answered by exactly one
//! measurement, no loss, no duplicate) and checks that the NaN measurements
//! the peer injects are rejected and counted. Needs `CATENARY_PYTHON`
//! (`tools/test.sh` sets it): skipped with a reason when unset, a failure
//! under `CI`.
#![cfg(feature = "iceoryx2")]

mod iceoryx2_common;

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use catenary_bridges::iceoryx2::{self, EmulatorEnd, Iceoryx2Config};
use catenary_bridges::{CommandMode, Link, Poll, RigCommand, SeqClass, StatusFlags};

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

fn client() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/iceoryx2_client.py")
}

/// Kills the peer if the test fails before it ends by itself.
struct Peer(Option<Child>);

impl Drop for Peer {
    fn drop(&mut self) {
        if let Some(mut c) = self.0.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn spawn_rig(python: &std::ffi::OsStr, prefix: &str, extra: &[&str]) -> Peer {
    let child = Command::new(python)
        .arg(client())
        .args([
            "rig",
            "--prefix",
            prefix,
            "--json",
            "--idle-s",
            "1",
            "--duration-s",
            "60",
        ])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start the Python client");
    Peer(Some(child))
}

fn command(seq: u64) -> RigCommand {
    RigCommand {
        seq,
        timestamp_ns: seq * 1_000_000,
        status: StatusFlags::VALID,
        pantograph: 0,
        mode: CommandMode::CwHeight,
        cw_height_m: 5.3 + 0.01 * ((seq as f64) * 0.01).sin(),
        cw_velocity_mps: 0.0,
        contact_force_n: 0.0,
    }
}

/// Sends commands until the peer's first answer arrives (it subscribes some
/// time after it starts); returns the next command's seq.
fn wait_for_peer(link: &mut EmulatorEnd) -> u64 {
    let start = Instant::now();
    let mut seq = 0;
    while start.elapsed() < Duration::from_secs(20) {
        seq += 1;
        let _ = link.send(&command(seq));
        let sent = Instant::now();
        while sent.elapsed() < Duration::from_millis(20) {
            if let Poll::Ready(r) = link.poll() {
                assert_eq!(r.class, SeqClass::First);
                // Drain answers to earlier commands still in flight.
                std::thread::sleep(Duration::from_millis(50));
                while link.poll().message().is_some() {}
                return seq + 1;
            }
        }
    }
    panic!("the Python rig never answered: {:?}", link.stats());
}

fn summary(peer: &mut Peer) -> serde_json::Value {
    let out = peer.0.take().unwrap().wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "Python client failed: {:?}",
        out.status
    );
    serde_json::from_slice(&out.stdout).expect("JSON summary from the client")
}

const CYCLES: u64 = 20_000;

#[test]
fn python_rig_closes_the_loop_without_loss() {
    let Some(python) = python() else { return };
    let prefix = iceoryx2_common::unique_prefix("python-loop");
    let mut link = iceoryx2::emulator_link(&Iceoryx2Config::with_prefix(&prefix), 0).unwrap();
    link.open().unwrap();
    let mut peer = spawn_rig(&python, &prefix, &[]);
    let first = wait_for_peer(&mut link);
    let before = link.stats();
    let mut last_force = 0.0;
    let mut round_trips_ns = Vec::with_capacity(CYCLES as usize);
    for seq in first..first + CYCLES {
        link.send(&command(seq))
            .expect("the rig keeps up: one command in flight");
        let sent = Instant::now();
        loop {
            match link.poll() {
                Poll::Ready(r) => {
                    round_trips_ns.push(sent.elapsed().as_nanos() as u64);
                    assert_eq!(r.class, SeqClass::InOrder, "measurement for command {seq}");
                    last_force = r.msg.contact_force_n;
                    break;
                }
                _ if sent.elapsed() > Duration::from_secs(5) => {
                    panic!("no answer to command {seq}: {:?}", link.stats())
                }
                _ => std::hint::spin_loop(),
            }
        }
    }
    let s = link.stats();
    assert_eq!(s.received - before.received, CYCLES);
    assert_eq!(
        s.gaps + s.dropped + s.duplicates + s.out_of_order,
        0,
        "{s:?}"
    );
    assert_eq!(s.rejected.total(), 0, "{s:?}");
    assert!(
        (50.0..200.0).contains(&last_force),
        "the spring's contact force {last_force} N"
    );
    // A NaN command is refused by the peer, which answers nothing.
    let mut bad = command(first + CYCLES);
    bad.cw_height_m = f64::NAN;
    link.send(&bad).unwrap();
    link.close().unwrap();
    let sum = summary(&mut peer);
    let p = &sum["pantographs"][0];
    assert_eq!(p["rejected"], 1, "{sum}");
    assert_eq!(p["commands"]["duplicates_or_late"], 0, "{sum}");
    assert_eq!(p["unheard"], 0, "{sum}");
    println!("Python rig: {sum}");
    // Reported, not asserted: the figure depends on the machine's load (docs/performance.md).
    round_trips_ns.sort_unstable();
    let at = |q: f64| round_trips_ns[((round_trips_ns.len() - 1) as f64 * q) as usize] as f64 / 1e3;
    println!(
        "round trip to the Python rig over {} cycles: p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs",
        round_trips_ns.len(),
        at(0.5),
        at(0.99),
        at(1.0)
    );
}

#[test]
fn nan_measurements_from_python_are_rejected_and_counted() {
    let Some(python) = python() else { return };
    let prefix = iceoryx2_common::unique_prefix("python-nan");
    let mut link = iceoryx2::emulator_link(&Iceoryx2Config::with_prefix(&prefix), 0).unwrap();
    link.open().unwrap();
    let mut peer = spawn_rig(&python, &prefix, &["--poison-every", "10"]);
    let first = wait_for_peer(&mut link);
    let before = link.stats();
    let n = 1000;
    for seq in first..first + n {
        link.send(&command(seq)).unwrap();
        let sent = Instant::now();
        // A poisoned answer is rejected: poll until one is counted either way.
        loop {
            let s = link.stats();
            let done = s.received + s.rejected.total() - before.received - before.rejected.total();
            if done > seq - first {
                break;
            }
            assert!(
                sent.elapsed() < Duration::from_secs(5),
                "no answer to {seq}: {s:?}"
            );
            let _ = link.poll();
        }
    }
    let s = link.stats();
    let rejected = s.rejected.non_finite - before.rejected.non_finite;
    assert!(
        (99..=101).contains(&rejected),
        "{rejected} rejected of {n}: {s:?}"
    );
    assert_eq!(s.received - before.received + rejected, n);
    link.close().unwrap();
    summary(&mut peer);
}

#[test]
fn python_monitor_sees_both_directions_without_disturbing_them() {
    let Some(python) = python() else { return };
    let prefix = iceoryx2_common::unique_prefix("python-monitor");
    let config = Iceoryx2Config::with_prefix(&prefix);
    let mut emulator = iceoryx2::emulator_link(&config, 0).unwrap();
    let mut rig = iceoryx2::rig_link(&config, 0).unwrap();
    emulator.open().unwrap();
    rig.open().unwrap();
    let monitor = Command::new(&python)
        .arg(client())
        .args([
            "monitor",
            "--prefix",
            &prefix,
            "--json",
            "--idle-s",
            "1",
            "--duration-s",
            "60",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start the Python monitor");
    let mut monitor = Peer(Some(monitor));
    // The monitor subscribes to both services some time after it starts.
    let start = Instant::now();
    while emulator.subscribers() < 1 || rig.subscribers() < 2 {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the monitor never subscribed"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let n = 2000;
    for seq in 1..=n {
        emulator.send(&command(seq)).unwrap();
        let c = loop {
            if let Some(c) = rig.poll().message() {
                break c;
            }
        };
        let m = catenary_bridges::RigMeasurement {
            seq,
            timestamp_ns: c.timestamp_ns,
            status: StatusFlags::VALID,
            contact_force_n: 120.0,
            ..Default::default()
        };
        rig.send(&m).unwrap();
        while emulator.poll().message().is_none() {}
        std::thread::sleep(Duration::from_micros(200));
    }
    let (e, r) = (emulator.stats(), rig.stats());
    assert_eq!((e.received, r.received), (n, n));
    assert_eq!(
        e.gaps + r.gaps + e.back_pressure + r.back_pressure,
        0,
        "{e:?} {r:?}"
    );
    let sum = summary(&mut monitor);
    let p = &sum["pantographs"][0];
    for topic in ["commands", "measurements"] {
        let seen = p[topic]["messages"].as_u64().unwrap();
        let missing = p[topic]["missing"].as_u64().unwrap();
        // A descheduled monitor may miss samples (its buffer fills; the
        // loop goes on undisturbed), but never more than it could count.
        assert!(seen >= n / 2 && seen + missing <= n, "{topic}: {sum}");
        assert_eq!(p[topic]["duplicates_or_late"], 0, "{sum}");
    }
    println!("Python monitor: {sum}");
}
