//! The bus-load check against loads computed by hand.
#![cfg(feature = "can")]

use catenary_bridges::can::Profile;
use catenary_bridges::can::busload::{
    BusConfig, bus_load, check_bus_load, classic_frame_bits, fd_frame_bits,
};

fn classic(bps: f64) -> BusConfig {
    BusConfig {
        profile: Profile::Classic,
        bitrate_bps: bps,
        data_bitrate_bps: 0.0,
    }
}

fn fd(bps: f64, data: f64) -> BusConfig {
    BusConfig {
        profile: Profile::Fd,
        bitrate_bps: bps,
        data_bitrate_bps: data,
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn frame_lengths_are_the_worst_case_by_hand() {
    // Davis et al.: 55 + 10 n bits for a standard-ID classic frame.
    assert_eq!(classic_frame_bits(0), 55);
    assert_eq!(classic_frame_bits(8), 135);
    // 16 bytes: 133 field bits + 33 stuff + 4 stuff count + 17 CRC + 6 fixed.
    assert_eq!(fd_frame_bits(16), (34, 193));
    // 24 bytes: 197 + 49 + 4 + 21 + 7.
    assert_eq!(fd_frame_bits(24), (34, 278));
}

#[test]
fn loads_by_hand() {
    // Classic: 3 frames of 135 bits per cycle = 405 bits.
    assert!(close(bus_load(&classic(500e3), 1, 1000.0).load, 0.81));
    assert!(close(bus_load(&classic(1e6), 1, 1000.0).load, 0.405));
    assert!(close(bus_load(&classic(1e6), 1, 2000.0).load, 0.81));
    assert!(close(bus_load(&classic(500e3), 2, 250.0).load, 0.405));
    // FD: 68 nominal bits + 471 data bits per cycle.
    assert!(close(bus_load(&fd(1e6, 2e6), 1, 1000.0).load, 0.3035));
    assert!(close(bus_load(&fd(1e6, 2e6), 1, 2000.0).load, 0.607));
    assert!(close(bus_load(&fd(500e3, 2e6), 1, 2000.0).load, 0.743));
    assert!(close(bus_load(&fd(1e6, 5e6), 1, 2000.0).load, 0.3244));
}

#[test]
fn warns_above_half_and_refuses_above_80_percent() {
    assert_eq!(check_bus_load(&classic(1e6), 1, 1000.0), Ok(None));
    let err = check_bus_load(&classic(500e3), 1, 1000.0).unwrap_err();
    assert!(
        err.contains("1000 Hz") && err.contains("500 kbit/s") && err.contains("81.0 %"),
        "{err}"
    );
    let warn = check_bus_load(&fd(1e6, 2e6), 1, 2000.0)
        .unwrap()
        .expect("a warning");
    assert!(
        warn.contains("2000 Hz") && warn.contains("2000 kbit/s data") && warn.contains("60.7 %"),
        "{warn}"
    );
    assert!(check_bus_load(&classic(0.0), 1, 1000.0).is_err());
    assert!(check_bus_load(&fd(1e6, f64::NAN), 1, 1000.0).is_err());
}
