//! ROS 2 link (feature `ros2`): the emulator and the rig as ROS 2 nodes,
//! over DDS with [ros2-client](https://crates.io/crates/ros2-client) (pure
//! Rust, on RustDDS). See `docs/transports/ros2.md`.
//!
//! Per pantograph channel `i`, in the namespace (default `/catenary`):
//!
//! | topic | type | from → to |
//! |---|---|---|
//! | `<ns>/pantograph_<i>/measurement` | `catenary_msgs/msg/RigMeasurement` | rig → emulator |
//! | `<ns>/pantograph_<i>/command` | `catenary_msgs/msg/RigCommand` | emulator → rig |
//!
//! QoS: ROS 2 sensor data (best effort, volatile, keep last 5). DDS topic
//! names are mangled as in ROS 2 (`rt/catenary/pantograph_0/command`), type
//! names too (`catenary_msgs::msg::dds_::RigCommand_`), so rclcpp, rclpy
//! and plain DDS (e.g. Cyclone DDS) peers interoperate.
//!
//! The cycle never waits on DDS: [`Link::send`](crate::Link::send) pushes
//! into a lock-free queue and wakes the node's DDS thread, which publishes;
//! that thread takes received samples and pushes them, as frames, into
//! another queue that [`Link::poll`](crate::Link::poll) reads.
//!
//! Operator control ([`Ros2Node::operator_panel`]): the services `<ns>/start` and
//! `<ns>/stop` (`std_srvs/srv/Trigger`) and the latched state topic `<ns>/state`
//! (`catenary_msgs/msg/EmulatorState`), also served by the DDS thread.
//!
//! By default DDS is bound to loopback ([`Ros2Config::loopback_only`]).
//!
//! # Real-time
//!
//! [`Ros2Node`] construction, link creation, `open` and `close` are set-up
//! time. `send`/`poll`/`poll_latest`/`stats` of a [`Ros2End`] never block
//! and never allocate.

mod config;
mod end;
mod msg;
mod node;
mod operator;
mod worker;

pub use config::{DEFAULT_NAMESPACE, Ros2Config, ServiceMapping};
pub use end::{Ros2Counts, Ros2End};
pub use msg::{PACKAGE, RigCommandMsg, RigMeasurementMsg, RosMessage};
pub use node::{EMULATOR_NODE, RIG_NODE, Ros2EmulatorLink, Ros2Node, Ros2RigLink};
pub use operator::{
    ANSWER_TIMEOUT, EmulatorStateMsg, START_SERVICE, STATE_TOPIC, STATE_TYPE, STOP_SERVICE,
    TriggerRequest, TriggerResponse,
};
