//! The conformance suite against the loopback link.

use catenary_bridges::conformance::{self, ConformanceConfig};
use catenary_bridges::loopback::{self, FaultConfig, LoopbackConfig};

#[test]
fn loopback_passes_conformance() {
    let report = conformance::run_all(|| loopback::pair(64, FaultConfig::NONE).unwrap());
    println!("{report}");
    assert_eq!(report.checks.len(), 20);
    report.assert_passed();
}

#[test]
fn loopback_passes_with_tiny_queue_and_other_staleness() {
    let cfg = ConformanceConfig {
        exchanges: 1_000,
        ..ConformanceConfig::default()
    };
    let report = conformance::run_all_with(&cfg, || {
        loopback::pair_with(LoopbackConfig {
            stale_after_cycles: 1,
            ..LoopbackConfig::new(4)
        })
        .unwrap()
    });
    report.assert_passed();
}

#[test]
fn suite_catches_a_lossy_link() {
    let faults = FaultConfig::symmetric(
        7,
        loopback::FaultSpec {
            drop_probability: 0.01,
            ..loopback::FaultSpec::NONE
        },
    );
    let cfg = ConformanceConfig {
        arrival_timeout: std::time::Duration::from_millis(20),
        ..ConformanceConfig::default()
    };
    let report = conformance::run_all_with(&cfg, || loopback::pair(64, faults).unwrap());
    assert!(!report.passed());
    assert!(
        report.failures().any(|c| c.name == "lossless_in_order"),
        "{report}"
    );
}

#[test]
fn boxed_dyn_links_pass_conformance() {
    use catenary_bridges::{Link, RigCommand, RigMeasurement};
    type DynEmu = Box<dyn Link<Tx = RigCommand, Rx = RigMeasurement> + Send>;
    type DynRig = Box<dyn Link<Tx = RigMeasurement, Rx = RigCommand> + Send>;
    let report = conformance::run_all(|| {
        let (e, r) = loopback::pair(64, FaultConfig::NONE).unwrap();
        (Box::new(e) as DynEmu, Box::new(r) as DynRig)
    });
    report.assert_passed();
}
