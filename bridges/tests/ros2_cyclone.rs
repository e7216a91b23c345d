//! The ROS 2 link against a real DDS peer nobody here wrote: Eclipse
//! Cyclone DDS (PyPI `cyclonedds`, tests/python/ros2_rig.py) plays the rig
//! and answers each command with a measurement, for 2·10³ cycles, inside a
//! loopback-only network namespace. Reports the round-trip latency.

#![cfg(feature = "ros2")]

mod ros2_common;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use catenary_bridges::ros2::{Ros2Config, Ros2Node};
use catenary_bridges::{CommandMode, Link, RigCommand, StatusFlags};

const CYCLES: u64 = 2_000;

#[test]
fn cyclone_rig_closes_the_loop() {
    if !ros2_common::isolated("cyclone_rig_closes_the_loop") {
        return;
    }
    let Some(python) = ros2_common::python_peer() else {
        return;
    };
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/python/ros2_rig.py");
    let mut child = Command::new(python)
        .arg(&script)
        .args(["--namespace", "/cyclone", "--idle-exit-s", "1"])
        .stdout(Stdio::piped())
        .spawn()
        .expect("start the Cyclone DDS rig");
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
    println!("python rig: {ready}");

    let node = Ros2Node::emulator(&Ros2Config::with_namespace("/cyclone")).unwrap();
    let mut link = node.emulator_link(0).unwrap();
    assert!(
        link.wait_for_peer(Duration::from_secs(20)),
        "Cyclone's endpoints were not discovered"
    );
    link.open().unwrap();

    let mut rtt_us = Vec::with_capacity(CYCLES as usize);
    let mut timeouts = 0u64;
    let mut last_force = 0.0;
    for seq in 1..=CYCLES {
        let t = seq as f64 * 1e-3;
        let c = RigCommand {
            seq,
            timestamp_ns: seq * 1_000_000,
            status: StatusFlags::VALID,
            pantograph: 0,
            mode: CommandMode::CwHeight,
            cw_height_m: 5.3 + 0.01 * (t * 6.0).sin(),
            cw_velocity_mps: 0.06 * (t * 6.0).cos(),
            contact_force_n: 0.0,
        };
        let start = Instant::now();
        link.send(&c).expect("send");
        loop {
            if let Some(m) = link.poll().message() {
                rtt_us.push(start.elapsed().as_secs_f64() * 1e6);
                assert_eq!(m.pantograph, 0);
                assert!(m.status.contains(StatusFlags::VALID));
                last_force = m.contact_force_n;
                break;
            }
            if start.elapsed() > Duration::from_millis(500) {
                timeouts += 1;
                break;
            }
            std::hint::spin_loop();
        }
    }
    let s = link.stats();
    println!("emulator end: {s:?}, {:?}", link.counts());

    let status = child.wait().expect("rig exit");
    let rest: Vec<String> = lines.try_iter().collect();
    println!("python rig: {rest:?}");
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
    let p = |q| ros2_common::percentile(&rtt_us, q);
    println!(
        "round trip Rust emulator -> Cyclone DDS rig -> Rust, {} samples: p50 {:.0} us, \
         p99 {:.0} us, p99.9 {:.0} us, max {:.0} us \
         (cargo test -p catenary-bridges --features ros2 --test ros2_cyclone -- --nocapture)",
        rtt_us.len(),
        p(50.0),
        p(99.0),
        p(99.9),
        rtt_us.last().copied().unwrap_or(f64::NAN)
    );
    assert_eq!(timeouts, 0, "commands without an answer");
    assert_eq!(field("commands"), CYCLES, "{rig}");
    assert_eq!(field("measurements"), CYCLES, "{rig}");
    assert_eq!(
        field("gaps") + field("duplicates_or_late") + field("bad"),
        0,
        "{rig}"
    );
    assert_eq!(s.sent, CYCLES);
    assert_eq!(s.received, CYCLES);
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
