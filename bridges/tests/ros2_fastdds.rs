//! The ROS 2 link against a second DDS vendor nobody here wrote: eProsima Fast DDS (Debian's
//! libfastrtps 2.9, tests/fastdds/rig.cpp, built by tests/fastdds/build.sh) plays the rig and
//! answers each command with a measurement, for 2·10³ cycles, inside a loopback-only network
//! namespace. Reports the round-trip latency.

#![cfg(feature = "ros2")]

mod ros2_common;

use std::process::{Command, Stdio};

#[test]
fn fast_dds_rig_closes_the_loop() {
    if !ros2_common::isolated("fast_dds_rig_closes_the_loop") {
        return;
    }
    let Some(rig) = ros2_common::fast_dds_peer("fastdds_rig") else {
        return;
    };
    let child = Command::new(rig)
        .args(["--namespace", "/fastdds", "--idle-exit-s", "1"])
        .stdout(Stdio::piped())
        .spawn()
        .expect("start the Fast DDS rig");
    ros2_common::lock_step_with_rig(child, "/fastdds", "Fast DDS", "ros2_fastdds");
}
