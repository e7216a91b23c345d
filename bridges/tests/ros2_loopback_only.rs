//! DDS stays on loopback by default, even when the machine has another
//! multicast-capable interface: in a network namespace with `lo` and a
//! veth pair `veth0` (10.200.0.1/24, multicast on) – `veth1` (both ends in
//! the namespace, so nothing leaves the machine even here), two nodes
//! discover each other and exchange messages while `veth0`'s transmit
//! counter stays at zero; the Cyclone DDS peer, configured for `lo`,
//! transmits nothing on it either. The control: with
//! `loopback_only: false`, RustDDS does transmit on `veth0`, so the
//! counter would see a leak.

#![cfg(feature = "ros2")]

mod ros2_common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use catenary_bridges::ros2::{Ros2Config, Ros2Node};
use catenary_bridges::{Link, RigCommand, StatusFlags};

// IPv6 off in the namespace: the kernel's own neighbour-discovery and MLD
// packets on a fresh interface would otherwise show in the counter.
const VETH: &str = "sysctl -qw net.ipv6.conf.all.disable_ipv6=1 && \
                    sysctl -qw net.ipv6.conf.default.disable_ipv6=1 && \
                    ip link add veth0 type veth peer name veth1 && \
                    ip addr add 10.200.0.1/24 dev veth0 && ip link set veth0 multicast on && \
                    ip link set veth1 up && ip link set veth0 up &&";

/// Discovery and 200 messages between two nodes made with `cfg`; returns
/// the packets `veth0` transmitted meanwhile.
fn exchange(cfg: &Ros2Config) -> u64 {
    let before = ros2_common::tx_packets("veth0").expect("veth0");
    let emulator_node = Ros2Node::emulator(cfg).unwrap();
    let rig_node = Ros2Node::rig(cfg).unwrap();
    let mut emulator = emulator_node.emulator_link(0).unwrap();
    let mut rig = rig_node.rig_link(0).unwrap();
    emulator.open().unwrap();
    rig.open().unwrap();
    let mut got = 0;
    for seq in 1..=200 {
        let c = RigCommand {
            seq,
            status: StatusFlags::VALID,
            cw_height_m: 5.3,
            ..RigCommand::default()
        };
        emulator.send(&c).unwrap();
        let start = Instant::now();
        while start.elapsed() < Duration::from_millis(200) {
            if rig.poll().message().is_some() {
                got += 1;
                break;
            }
        }
    }
    assert_eq!(got, 200, "messages lost on loopback");
    // Let a few SPDP announcements go out (RustDDS repeats them).
    std::thread::sleep(Duration::from_secs(2));
    ros2_common::tx_packets("veth0").unwrap() - before
}

#[test]
fn dds_traffic_never_leaves_through_another_interface() {
    if !ros2_common::isolated_with(
        "dds_traffic_never_leaves_through_another_interface",
        VETH,
        &["lo", "veth0", "veth1"],
    ) {
        return;
    }
    // The interface is quiet on its own.
    let before = ros2_common::tx_packets("veth0").unwrap();
    std::thread::sleep(Duration::from_secs(1));
    let quiet = ros2_common::tx_packets("veth0").unwrap() - before;
    assert_eq!(quiet, 0, "veth0 transmits without DDS");
    let leaked = exchange(&Ros2Config::with_namespace("/leak"));
    println!("loopback_only (default): veth0 transmitted {leaked} packets");
    assert_eq!(leaked, 0, "DDS traffic went out on veth0");

    if let Some(python) = ros2_common::python_peer() {
        let before = ros2_common::tx_packets("veth0").unwrap();
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/python/ros2_rig.py");
        // No emulator: the rig announces itself for 3 s, then gives up.
        let status = Command::new(python)
            .arg(&script)
            .args(["--namespace", "/leak", "--startup-timeout-s", "3"])
            .status()
            .unwrap();
        assert_eq!(
            status.code(),
            Some(2),
            "the rig should give up without commands"
        );
        let leaked = ros2_common::tx_packets("veth0").unwrap() - before;
        println!("Cyclone DDS on lo: veth0 transmitted {leaked} packets");
        assert_eq!(leaked, 0, "Cyclone DDS traffic went out on veth0");
    }

    let control = exchange(&Ros2Config {
        loopback_only: false,
        ..Ros2Config::with_namespace("/leak_control")
    });
    println!("control, loopback_only = false: veth0 transmitted {control} packets");
    assert!(control > 0, "the check cannot see traffic on veth0");
}
