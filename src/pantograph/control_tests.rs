//! The controller on the EN 50318 reference pantograph pressed against a rigid wire whose
//! height is prescribed: the integral holds any reference, a limit is never exceeded, zero
//! gains are the passive chain bit for bit, and the loop rejects a slow wire motion.

use super::*;
use crate::dynamics::newmark::Newmark;
use crate::model::{ContactForceControl, kmh_to_mps};
use crate::pantograph::{ChainDynamics, ChainState};
use crate::reference::en50318;

const DT: f64 = 5e-4;

fn law() -> ContactForceControl {
    ContactForceControl {
        acts_on: 2,
        reference_n: None,
        proportional: 0.5,
        integral_per_s: 2.0,
        derivative_s: 0.0,
        measurement_cutoff_hz: 50.0,
        actuator_time_constant_s: 0.01,
        max_force_n: 200.0,
    }
}

/// Runs the chain for `steps` against the wire height `wire_m(t)` (relative to its height at
/// the static start) and returns the contact force and actuator force of every step.
fn run(
    control: Option<ContactForceControl>,
    steps: usize,
    wire_m: impl Fn(f64) -> f64,
) -> (Vec<f64>, Vec<f64>) {
    let p = en50318::pantograph().unwrap();
    let nm = Newmark::average_acceleration(DT);
    let d = ChainDynamics::new(&p, kmh_to_mps(320.0), &nm).unwrap();
    let f0 = d.static_force_n;
    let kc = d.contact_stiffness_n_per_m;
    let flex = d.head_flexibility();
    let mut st = ChainState::at_rest(d.dof_count());
    let mut ctl = control.map(|c| ForceController::new(&c, f0, DT));
    let (mut forces, mut actuator) = (Vec::new(), Vec::new());
    for n in 1..=steps {
        st.predict(&d, &nm);
        if let Some(c) = &ctl {
            st.add_force(&d, c.acts_on(), c.output_n());
        }
        // Penalty contact with the wire: f = f0 + k_c (q_head − w) with q_head = q̄₀ − flex (f − f0).
        let w = wire_m(n as f64 * DT);
        let f = ((f0 + kc * (st.head_prediction_m() + flex * f0 - w)) / (1.0 + kc * flex)).max(0.0);
        st.finish(&d, &nm, f);
        actuator.push(ctl.as_ref().map_or(0.0, |c| c.output_n()));
        if let Some(c) = &mut ctl {
            c.observe(f);
        }
        forces.push(f);
    }
    (forces, actuator)
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn std(x: &[f64]) -> f64 {
    let m = mean(x);
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt()
}

#[test]
fn the_integral_holds_a_reference_other_than_the_static_force() {
    let f0 = en50318::pantograph()
        .unwrap()
        .mean_contact_force_n(kmh_to_mps(320.0));
    let target = 120.0;
    let (f, u) = run(
        Some(ContactForceControl {
            reference_n: Some(target),
            ..law()
        }),
        20_000,
        |_| 0.0,
    );
    let last = &f[16_000..];
    assert!(
        (mean(last) - target).abs() < 0.05,
        "mean contact force {} N over the last 2 s, reference {target} N",
        mean(last)
    );
    // The actuator carries the difference from the static uplift (the roof spring's share
    // is the chain's few millimetres of travel).
    let u_last = mean(&u[16_000..]);
    assert!(
        (u_last - (target - f0)).abs() < 2.0,
        "actuator {u_last} N, uplift {f0} N"
    );
}

#[test]
fn zero_gains_are_the_passive_chain_bit_for_bit() {
    let wire = |t: f64| 0.03 * (2.0 * std::f64::consts::PI * 1.3 * t).sin();
    let idle = ContactForceControl {
        proportional: 0.0,
        integral_per_s: 0.0,
        derivative_s: 0.0,
        ..law()
    };
    let (passive, _) = run(None, 4_000, wire);
    let (zero, u) = run(Some(idle), 4_000, wire);
    assert!(u.iter().all(|&x| x == 0.0));
    for (n, (a, b)) in passive.iter().zip(&zero).enumerate() {
        assert_eq!(a.to_bits(), b.to_bits(), "step {n}: {a} vs {b}");
    }
}

#[test]
fn the_loop_rejects_a_slow_wire_motion() {
    // A 1 Hz, ±30 mm wire: the passive chain's force varies with its inertia and roof damper.
    let wire = |t: f64| 0.03 * (2.0 * std::f64::consts::PI * t).sin();
    let (passive, _) = run(None, 20_000, wire);
    let (active, u) = run(Some(law()), 20_000, wire);
    let (sp, sa) = (std(&passive[4_000..]), std(&active[4_000..]));
    assert!(sp > 10.0, "the passive force varies: σ {sp} N");
    // With these gains the loop takes about a third of it out (0.66 in an independent
    // re-implementation of the same equations); more integral gain destabilises the chain's
    // 2.2 Hz mode on a rigid wire (kp 0.5 with ki 10/s does).
    assert!(sa < 0.75 * sp, "active σ {sa} N against passive {sp} N");
    assert!(u.iter().all(|x| x.abs() <= 200.0));
    // Without contact loss the mean stays at the static force.
    assert!(passive.iter().chain(&active).all(|&f| f > 0.0));
}

#[test]
fn the_limit_is_never_exceeded_and_the_integral_does_not_wind_up() {
    let limited = ContactForceControl {
        reference_n: Some(60.0),
        max_force_n: 20.0,
        ..law()
    };
    let (f, u) = run(Some(limited), 20_000, |_| 0.0);
    assert!(u.iter().all(|x| x.abs() <= 20.0 + 1e-12), "the limit holds");
    // The reference needs ≈ 110 N down: the actuator sits at its limit and the force at the
    // static force less the limit, with no integral growing behind it.
    let f0 = en50318::pantograph()
        .unwrap()
        .mean_contact_force_n(kmh_to_mps(320.0));
    // (less the roof spring's share of the chain's travel, 160 N/m × a few mm)
    assert!(
        (mean(&f[16_000..]) - (f0 - 20.0)).abs() < 1.5,
        "{}",
        mean(&f[16_000..])
    );
    let mut c = ForceController::new(&limited, f0, DT);
    for _ in 0..20_000 {
        c.observe(f0 - 20.0);
    }
    assert!(c.summary().limited_pct > 99.0, "{:?}", c.summary());
    // Once the error changes sign (a measured 30 N against the 60 N held) the command
    // leaves the lower limit within the filters' few milliseconds: a wound-up integral
    // (Ki·∫e over 10 s, some −1800 N) would hold it there for many seconds.
    for _ in 0..200 {
        c.observe(30.0);
    }
    assert!(c.output_n() > 0.0, "output {}", c.output_n());
}

#[test]
fn the_filters_are_exact_first_order_lags() {
    let step = ContactForceControl {
        proportional: 1.0,
        integral_per_s: 0.0,
        measurement_cutoff_hz: 10.0,
        actuator_time_constant_s: 0.0,
        ..law()
    };
    let mut c = ForceController::new(&step, 100.0, DT);
    // A 10 N drop of the measured force: the command rises as 10·(1 − exp(−2π f_c t)).
    let n = (1.0 / (2.0 * std::f64::consts::PI * 10.0) / DT).round() as usize;
    for _ in 0..n {
        c.observe(90.0);
    }
    let t = n as f64 * DT;
    let expected = 10.0 * (1.0 - (-2.0 * std::f64::consts::PI * 10.0 * t).exp());
    assert!(
        (c.output_n() - expected).abs() < 1e-9,
        "{} vs {expected}",
        c.output_n()
    );
}
