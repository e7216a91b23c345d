//! SocketCAN backend on a `vcan` interface: the conformance suite (classic
//! and FD) between two sockets of the same interface. Runs where a `vcan`
//! interface exists or can be created (`ip link add dev vcan0 type vcan`,
//! root); elsewhere it is skipped with the reason printed (or fails under
//! CI when `CATENARY_REQUIRE_VCAN` is set).
#![cfg(feature = "can")]

mod can_common;

use std::process::Command;

use can_common::Q;
use catenary_bridges::can::{CanLink, SocketCanBackend, layout};
use catenary_bridges::conformance::{self, ConformanceConfig};
use catenary_bridges::{DEFAULT_STALE_AFTER_CYCLES, RigCommand, RigMeasurement};

const IFACE: &str = "vcan0";

/// Why `vcan0` is unusable, or `None` when it is up.
fn vcan_unavailable() -> Option<String> {
    let exists = std::path::Path::new("/sys/class/net").join(IFACE).exists();
    if !exists {
        let add = Command::new("ip")
            .args(["link", "add", "dev", IFACE, "type", "vcan"])
            .output();
        match add {
            Err(e) => return Some(format!("cannot run `ip`: {e}")),
            Ok(o) if !o.status.success() => {
                return Some(format!(
                    "`ip link add dev {IFACE} type vcan` failed ({}): no vcan/SocketCAN support in this kernel or no permission",
                    String::from_utf8_lossy(&o.stderr).trim()
                ));
            }
            Ok(_) => {}
        }
        // FD frames need the larger MTU.
        let _ = Command::new("ip")
            .args(["link", "set", IFACE, "mtu", "72"])
            .output();
    }
    match Command::new("ip")
        .args(["link", "set", "up", IFACE])
        .output()
    {
        Ok(o) if o.status.success() => None,
        Ok(o) => Some(format!(
            "`ip link set up {IFACE}` failed: {}",
            String::from_utf8_lossy(&o.stderr).trim()
        )),
        Err(e) => Some(format!("cannot run `ip`: {e}")),
    }
}

fn skip_reason() -> Option<String> {
    let reason = vcan_unavailable()?;
    if std::env::var_os("CATENARY_REQUIRE_VCAN").is_some() {
        panic!("CATENARY_REQUIRE_VCAN is set but {reason}");
    }
    eprintln!("skipped the SocketCAN test: {reason}");
    Some(reason)
}

type Emu<const FD: bool> = CanLink<Q<RigCommand, FD>, Q<RigMeasurement, FD>, SocketCanBackend>;
type Rig<const FD: bool> = CanLink<Q<RigMeasurement, FD>, Q<RigCommand, FD>, SocketCanBackend>;

fn pair<const FD: bool>() -> (Emu<FD>, Rig<FD>) {
    let p = can_common::profile(FD);
    let ids = |bases: &[u32]| bases.to_vec();
    let emu = SocketCanBackend::open(
        IFACE,
        FD,
        &ids(&[
            layout::ID_MEASUREMENT_A,
            layout::ID_MEASUREMENT_B,
            layout::ID_MEASUREMENT_FD,
            layout::ID_HEARTBEAT_RIG,
        ]),
    )
    .expect("open vcan0");
    let rig = SocketCanBackend::open(
        IFACE,
        FD,
        &ids(&[
            layout::ID_COMMAND,
            layout::ID_COMMAND_FD,
            layout::ID_HEARTBEAT_EMULATOR,
        ]),
    )
    .expect("open vcan0");
    let s = DEFAULT_STALE_AFTER_CYCLES;
    (
        CanLink::new(emu, p, 0, true, s),
        CanLink::new(rig, p, 0, false, s),
    )
}

/// SocketCAN reports a full transmit queue (ENOBUFS) as back-pressure, but
/// a vcan interface forwards every frame at once and never fills, and a
/// reader that does not read loses frames (its socket's receive buffer),
/// so the back-pressure check does not apply; the others run as is.
fn config() -> ConformanceConfig {
    ConformanceConfig {
        expect_back_pressure: false,
        ..ConformanceConfig::default()
    }
}

#[test]
fn socketcan_vcan_passes_the_conformance_suite() {
    if skip_reason().is_some() {
        return;
    }
    conformance::run_all_with(&config(), pair::<false>).assert_passed();
    conformance::run_all_with(&config(), pair::<true>).assert_passed();
}

#[test]
fn constructors_name_the_interface_when_it_is_missing() {
    let err = catenary_bridges::can::socketcan_emulator_end("nocan9", false, 0).unwrap_err();
    assert!(err.to_string().contains("nocan9"), "{err}");
}
