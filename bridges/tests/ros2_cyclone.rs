//! The ROS 2 link against a real DDS peer nobody here wrote: Eclipse
//! Cyclone DDS (PyPI `cyclonedds`, tests/python/ros2_rig.py) plays the rig
//! and answers each command with a measurement, for 2·10³ cycles, inside a
//! loopback-only network namespace. Reports the round-trip latency.

#![cfg(feature = "ros2")]

mod ros2_common;

use std::path::Path;
use std::process::{Command, Stdio};

#[test]
fn cyclone_rig_closes_the_loop() {
    if !ros2_common::isolated("cyclone_rig_closes_the_loop") {
        return;
    }
    let Some(python) = ros2_common::python_peer() else {
        return;
    };
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/python/ros2_rig.py");
    let child = Command::new(python)
        .arg(&script)
        .args(["--namespace", "/cyclone", "--idle-exit-s", "1"])
        .stdout(Stdio::piped())
        .spawn()
        .expect("start the Cyclone DDS rig");
    ros2_common::lock_step_with_rig(child, "/cyclone", "Cyclone DDS", "ros2_cyclone");
}
