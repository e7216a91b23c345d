//! The simulated test rig (`catenary::rig`) against independent expectations: static
//! equilibrium, the pantograph's analytic frequency response from its chain matrices, the
//! actuator delay, the load-cell noise and the actuator limits.

use catenary::model::{Pantograph, kmh_to_mps};
use catenary::reference::en50318;
use catenary::rig::{ActuatorDynamics, Causality, RigConfig, SimulatedRig};
use catenary_bridges::{CommandMode, RigCommand, RigMeasurement, StatusFlags};
use std::f64::consts::PI;

const DT: f64 = 5e-4;
const CW0: f64 = 5.3;

fn pantograph() -> Pantograph {
    en50318::pantograph().expect("reference pantograph")
}

fn speed() -> f64 {
    kmh_to_mps(275.0)
}

/// The reference rig without noise.
fn quiet() -> RigConfig {
    RigConfig {
        load_cell_noise_std_n: 0.0,
        ..RigConfig::default()
    }
}

/// A rig whose actuator is close to perfect: no delay, 1 kHz bandwidth.
fn perfect() -> RigConfig {
    RigConfig {
        actuator: ActuatorDynamics {
            delay_s: 0.0,
            bandwidth_hz: 1000.0,
            damping_ratio: 0.7,
        },
        ..quiet()
    }
}

fn rig(config: &RigConfig, causality: Causality) -> SimulatedRig {
    SimulatedRig::new(&pantograph(), speed(), DT, config, causality, CW0).expect("rig")
}

fn height(h: f64) -> RigCommand {
    RigCommand {
        status: StatusFlags::VALID,
        mode: CommandMode::CwHeight,
        cw_height_m: h,
        ..RigCommand::default()
    }
}

fn force(f: f64) -> RigCommand {
    RigCommand {
        status: StatusFlags::VALID,
        mode: CommandMode::ContactForce,
        contact_force_n: f,
        ..RigCommand::default()
    }
}

// ---- small complex linear algebra for the analytic frequency responses ----

#[derive(Debug, Clone, Copy, PartialEq)]
struct C(f64, f64);

impl C {
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C(
            (self.0 * o.0 + self.1 * o.1) / d,
            (self.1 * o.0 - self.0 * o.1) / d,
        )
    }
    fn abs(self) -> f64 {
        self.0.hypot(self.1)
    }
}

/// Solves a x = b by Gaussian elimination with partial pivoting.
// Index loops mirror the elimination formulas (as in the library).
#[allow(clippy::needless_range_loop)]
fn solve(mut a: Vec<Vec<C>>, mut b: Vec<C>) -> Vec<C> {
    let n = b.len();
    for col in 0..n {
        let p = (col..n)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap();
        a.swap(col, p);
        b.swap(col, p);
        for row in col + 1..n {
            let f = a[row][col].div(a[col][col]);
            for k in col..n {
                a[row][k] = a[row][k].sub(f.mul(a[col][k]));
            }
            b[row] = b[row].sub(f.mul(b[col]));
        }
    }
    let mut x = vec![C(0.0, 0.0); n];
    for row in (0..n).rev() {
        let mut s = b[row];
        for k in row + 1..n {
            s = s.sub(a[row][k].mul(x[k]));
        }
        x[row] = s.div(a[row][row]);
    }
    x
}

/// Dynamic stiffness K − ω²M + iωC of the chain (plus `k_head` on the head), from the
/// pantograph's own matrices.
fn dynamic_stiffness(p: &Pantograph, f_hz: f64, k_head: f64) -> Vec<Vec<C>> {
    let n = p.dof_count();
    let (k, c) = (p.stiffness_matrix(), p.damping_matrix());
    let w = 2.0 * PI * f_hz;
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let m = if i == j { p.masses[i].mass_kg } else { 0.0 };
                    let extra = if i == 0 && j == 0 { k_head } else { 0.0 };
                    C(k[i * n + j] - w * w * m + extra, w * c[i * n + j])
                })
                .collect()
        })
        .collect()
}

/// Complex amplitude X of x(t) = Re(X e^{iωt}) (+ a constant) from samples over a whole
/// number of periods.
fn amplitude(samples: &[(f64, f64)], f_hz: f64) -> C {
    let w = 2.0 * PI * f_hz;
    let n = samples.len() as f64;
    samples.iter().fold(C(0.0, 0.0), |acc, &(t, x)| {
        acc.add(C(2.0 * x * (w * t).cos() / n, -2.0 * x * (w * t).sin() / n))
    })
}

// ---- tests ----

#[test]
fn static_start_is_an_equilibrium() {
    for causality in [
        Causality::ForceInDisplacementOut,
        Causality::DisplacementInForceOut,
    ] {
        let mut r = rig(&quiet(), causality);
        let f0 = pantograph().mean_contact_force_n(speed());
        assert_eq!(r.static_contact_force_n(), f0);
        assert!((r.head_height_m() - (CW0 + f0 / 50_000.0)).abs() < 1e-15);
        let cmd = match causality {
            Causality::ForceInDisplacementOut => height(CW0),
            Causality::DisplacementInForceOut => force(f0),
        };
        for k in 1..=10_000u64 {
            // A command every other cycle: `None` holds it.
            let m = r.step((k % 2 == 0).then_some(&cmd));
            assert!(
                (m.contact_force_n - f0).abs() < 1e-6,
                "{causality:?} {k}: {m:?}"
            );
            assert!(m.head_displacement_m.abs() < 1e-12 && m.head_velocity_mps.abs() < 1e-9);
            assert_eq!(m.seq, k);
            assert_eq!(m.timestamp_ns, k * 500_000);
            assert_eq!(m.status, StatusFlags::VALID);
        }
        assert!((r.time_s() - 5.0).abs() < 1e-12);
        assert_eq!(r.rejected_commands(), 0);
    }
}

#[test]
fn rig_time_sequence_and_index_in_the_measurement() {
    let mut r = rig(&quiet(), Causality::default()).with_pantograph_index(3);
    let m = r.step(None);
    assert_eq!((m.seq, m.timestamp_ns, m.pantograph), (1, 500_000, 3));
    assert_eq!(m.actuator_position_m, r.tip_height_m());
    assert_eq!(m.actuator_position_m, CW0);
}

/// Drives the position rig with a 2 Hz CW sinusoid through a near-perfect actuator and
/// compares the contact force per metre of tip motion with the analytic response of the chain
/// in permanent contact: (K − ω²M + iωC + k_c e₀e₀ᵀ) Q = k_c e₀ Y, F = k_c (Q₀ − Y).
#[test]
fn sinusoidal_cw_gives_the_analytic_contact_force_response() {
    let p = pantograph();
    let k_c = p.contact_stiffness_n_per_m;
    // Tolerances: a few times the discretisation error seen (Newmark at 0.5 ms, 1 kHz actuator).
    for (f_hz, y, tol) in [(2.0, 0.01, 1e-4), (8.0, 0.002, 1e-3)] {
        let mut r = rig(&perfect(), Causality::ForceInDisplacementOut);
        let (settle, window) = (24_000, 4_000); // 12 s of settling, then 2 s (whole periods)
        let mut force_samples = Vec::with_capacity(window);
        let mut tip_samples = Vec::with_capacity(window);
        let mut min_force = f64::INFINITY;
        for k in 0..settle + window {
            let t = k as f64 * DT;
            let m = r.step(Some(&height(CW0 + y * (2.0 * PI * f_hz * t).sin())));
            assert_eq!(m.status, StatusFlags::VALID);
            // Inertia correction on, no noise: the reported force is the true one.
            assert!((m.contact_force_n - r.contact_force_n()).abs() < 1e-9);
            min_force = min_force.min(r.contact_force_n());
            if k >= settle {
                let t_end = r.time_s();
                force_samples.push((t_end, m.contact_force_n));
                tip_samples.push((t_end, m.actuator_position_m));
            }
        }
        assert!(min_force > 0.0, "the test needs permanent contact");
        let measured = amplitude(&force_samples, f_hz).div(amplitude(&tip_samples, f_hz));
        let q = solve(
            dynamic_stiffness(&p, f_hz, k_c),
            (0..p.dof_count())
                .map(|i| C(if i == 0 { k_c } else { 0.0 }, 0.0))
                .collect(),
        );
        let expected = C(k_c * (q[0].0 - 1.0), k_c * q[0].1);
        let err = measured.sub(expected).abs() / expected.abs();
        assert!(
            err < tol,
            "{f_hz} Hz: F/Y {measured:?} vs analytic {expected:?} (|F/Y| {} N/m), rel. error {err}",
            expected.abs()
        );
    }
}

/// The force rig with a near-perfect actuator: head displacement per newton of applied force
/// is −[(K − ω²M + iωC)⁻¹]₀₀ (the contact force pushes the head down).
#[test]
fn force_causality_gives_the_analytic_head_response() {
    let p = pantograph();
    let f_hz = 3.0;
    let mut r = rig(&perfect(), Causality::DisplacementInForceOut);
    let f0 = r.static_contact_force_n();
    let (settle, window) = (24_000, 2_000); // whole periods at 3 Hz: 2000 samples = 3 periods
    let mut head = Vec::with_capacity(window);
    let mut applied = Vec::with_capacity(window);
    for k in 0..settle + window {
        let t = k as f64 * DT;
        let m = r.step(Some(&force(f0 + 20.0 * (2.0 * PI * f_hz * t).sin())));
        assert_eq!(m.contact_force_n, r.contact_force_n());
        assert_eq!(m.actuator_position_m, r.head_height_m());
        if k >= settle {
            head.push((r.time_s(), m.head_displacement_m));
            applied.push((r.time_s(), m.contact_force_n));
        }
    }
    let measured = amplitude(&head, f_hz).div(amplitude(&applied, f_hz));
    let x = solve(
        dynamic_stiffness(&p, f_hz, 0.0),
        (0..p.dof_count())
            .map(|i| C(if i == 0 { -1.0 } else { 0.0 }, 0.0))
            .collect(),
    );
    let err = measured.sub(x[0]).abs() / x[0].abs();
    assert!(err < 1e-4, "Q/F {measured:?} vs {:?}: {err}", x[0]);
}

#[test]
fn delay_shifts_the_response_by_exactly_the_delay_samples() {
    let with_delay = |delay_s: f64| RigConfig {
        actuator: ActuatorDynamics {
            delay_s,
            ..RigConfig::default().actuator
        },
        ..quiet()
    };
    let shift = 10; // 5 ms at 0.5 ms
    let mut direct = rig(&with_delay(0.0), Causality::default());
    let mut delayed = rig(&with_delay(5e-3), Causality::default());
    assert_eq!(delayed.actuator().delay_samples(), shift);
    let command = |k: usize| {
        let t = k as f64 * DT;
        CW0 + 0.02 * (2.0 * PI * 1.5 * t).sin() + if k > 3000 { 0.03 } else { 0.0 }
    };
    let run = |r: &mut SimulatedRig| -> Vec<RigMeasurement> {
        (0..8000)
            .map(|k| r.step(Some(&height(command(k)))))
            .collect()
    };
    let a = run(&mut direct);
    let b = run(&mut delayed);
    let f0 = direct.static_contact_force_n();
    for m in &b[..shift] {
        assert!((m.contact_force_n - f0).abs() < 1e-9);
        assert_eq!(m.actuator_position_m, CW0);
    }
    // Equal up to rounding (the delayed rig's first cycles at rest round differently): 1e-7 N
    // is 2e-12 m of contact-spring compression.
    for k in 0..a.len() - shift {
        let (x, y) = (&a[k], &b[k + shift]);
        assert!(
            (x.contact_force_n - y.contact_force_n).abs() < 1e-7,
            "{k}: {} vs {}",
            x.contact_force_n,
            y.contact_force_n
        );
        assert!((x.actuator_position_m - y.actuator_position_m).abs() < 1e-12);
        assert!((x.head_displacement_m - y.head_displacement_m).abs() < 1e-12);
    }
    // And the delay does change the response (the test above can fail).
    assert!((0..a.len()).any(|k| (a[k].contact_force_n - b[k].contact_force_n).abs() > 1.0));
}

#[test]
fn load_cell_noise_has_the_configured_std_and_is_deterministic() {
    let noisy = |seed: u64| RigConfig {
        load_cell_noise_std_n: 0.5,
        noise_seed: seed,
        ..RigConfig::default()
    };
    let record = |seed: u64, n: usize| -> Vec<f64> {
        let mut r = rig(&noisy(seed), Causality::default());
        let cmd = height(CW0);
        (0..n)
            .map(|_| {
                let m = r.step(Some(&cmd));
                m.contact_force_n - r.contact_force_n()
            })
            .collect()
    };
    let n = 100_000;
    let e = record(11, n);
    let mean = e.iter().sum::<f64>() / n as f64;
    let std = (e.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64).sqrt();
    assert!((std - 0.5).abs() < 0.025, "std {std}");
    assert!(mean.abs() < 0.01, "mean {mean}");
    assert_eq!(record(11, 1000), e[..1000]);
    assert_ne!(record(12, 1000), e[..1000]);
}

#[test]
fn inertia_correction_removes_the_interface_mass() {
    let cfg = |on: bool| RigConfig {
        inertia_correction: on,
        interface_mass_kg: 2.0,
        ..quiet()
    };
    let mut with = rig(&cfg(true), Causality::default());
    let mut without = rig(&cfg(false), Causality::default());
    let mut largest = 0.0f64;
    for k in 0..4000 {
        let cmd = height(CW0 + 0.02 * (2.0 * PI * 5.0 * k as f64 * DT).sin());
        let a = with.step(Some(&cmd));
        let b = without.step(Some(&cmd));
        assert!((a.contact_force_n - with.contact_force_n()).abs() < 1e-9);
        // Uncorrected: the load cell also carries the tip's inertia, F_c − m_i·a_tip.
        let expected = without.contact_force_n() - 2.0 * b.actuator_acceleration_mps2;
        assert!((b.contact_force_n - expected).abs() < 1e-9);
        largest = largest.max((b.contact_force_n - without.contact_force_n()).abs());
    }
    assert!(largest > 1.0, "the tip accelerates: {largest}");
}

#[test]
fn loss_of_contact_gives_zero_force_and_contact_returns() {
    let p = pantograph();
    let mut r = rig(&quiet(), Causality::default());
    let mut lost = 0;
    let mut returned = false;
    for _ in 0..20_000 {
        // The wire jumps up by 0.2 m: the tip leaves faster than the head can follow.
        let m = r.step(Some(&height(CW0 + 0.2)));
        assert!(r.contact_force_n() >= 0.0);
        if r.contact_force_n() == 0.0 {
            lost += 1;
            assert!(r.head_height_m() <= r.tip_height_m());
            assert!(m.contact_force_n.abs() < 1e-9);
        } else if lost > 0 {
            returned = true;
        }
    }
    assert!(
        lost > 10 && returned,
        "lost for {lost} cycles, returned {returned}"
    );
    // Settles 0.2 m higher, where the chain's springs to the roof push 0.2 m / (static head
    // flexibility + 1/k_c) less.
    let flexibility = solve(
        dynamic_stiffness(&p, 0.0, 0.0),
        (0..p.dof_count())
            .map(|i| C(if i == 0 { 1.0 } else { 0.0 }, 0.0))
            .collect(),
    )[0]
    .0;
    let expected =
        r.static_contact_force_n() - 0.2 / (flexibility + 1.0 / p.contact_stiffness_n_per_m);
    assert!(
        (r.contact_force_n() - expected).abs() < 1e-3,
        "{} vs {expected}",
        r.contact_force_n()
    );
}

#[test]
fn stroke_limit_holds_under_a_wild_command() {
    let cfg = RigConfig::default();
    let mut r = rig(&cfg, Causality::default());
    let mut state = 0x1234_5678_9abc_def0u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut saturated = 0;
    let mut prev_tip = CW0;
    for k in 0..40_000 {
        let cmd = if k % 500 < 250 {
            height(-20.0 + 50.0 * next())
        } else {
            // Smooth but far too fast.
            height(CW0 + 2.0 * (2.0 * PI * 30.0 * k as f64 * DT).sin())
        };
        let m = r.step(if next() < 0.1 { None } else { Some(&cmd) });
        assert!(
            (cfg.stroke_min_m..=cfg.stroke_max_m).contains(&m.actuator_position_m),
            "{k}: {}",
            m.actuator_position_m
        );
        assert!((m.actuator_position_m - prev_tip).abs() <= cfg.max_velocity_mps * DT + 1e-12);
        assert!(r.actuator().output().rate.abs() <= cfg.max_velocity_mps);
        for x in [
            m.contact_force_n,
            m.head_displacement_m,
            m.head_velocity_mps,
            m.actuator_acceleration_mps2,
        ] {
            assert!(x.is_finite());
        }
        if m.status.contains(StatusFlags::SATURATED) {
            saturated += 1;
        }
        assert!(m.status.contains(StatusFlags::VALID));
        prev_tip = m.actuator_position_m;
    }
    assert!(saturated > 1000, "{saturated}");
}

#[test]
fn force_limit_holds() {
    let cfg = quiet();
    let mut r = rig(&cfg, Causality::DisplacementInForceOut);
    let mut flagged = false;
    for _ in 0..2000 {
        let m = r.step(Some(&force(1e6)));
        assert!(r.contact_force_n() <= cfg.max_force_n);
        flagged |= m
            .status
            .contains(StatusFlags::SATURATED | StatusFlags::FORCE_LIMIT);
    }
    assert!(flagged);
    assert_eq!(r.contact_force_n(), cfg.max_force_n);
}

#[test]
fn commands_of_the_other_mode_or_not_finite_are_rejected() {
    let mut r = rig(&quiet(), Causality::ForceInDisplacementOut);
    let fault = |m: RigMeasurement| m.status.contains(StatusFlags::ACTUATOR_FAULT);
    assert!(!fault(r.step(Some(&height(5.35)))));
    // A refused command is an actuator fault in that cycle's measurement.
    assert!(fault(r.step(Some(&force(100.0)))));
    assert!(fault(r.step(Some(&height(f64::NAN)))));
    assert!(
        !fault(r.step(None)),
        "no command: the set-point is held, no fault"
    );
    assert_eq!(r.rejected_commands(), 2);
    assert_eq!(r.set_point(), 5.35);
}

#[test]
fn set_up_errors_name_the_argument() {
    let p = pantograph();
    let err = |r: Result<SimulatedRig, catenary::rig::RigError>| r.unwrap_err().to_string();
    let e = err(SimulatedRig::new(
        &p,
        speed(),
        0.0,
        &quiet(),
        Causality::default(),
        CW0,
    ));
    assert!(e.contains("dt_s"), "{e}");
    let e = err(SimulatedRig::new(
        &p,
        speed(),
        DT,
        &quiet(),
        Causality::default(),
        6.0,
    ));
    assert!(e.contains("initial_cw_height_m"), "{e}");
    let bad = RigConfig {
        actuator: ActuatorDynamics {
            bandwidth_hz: -1.0,
            ..RigConfig::default().actuator
        },
        ..quiet()
    };
    let e = err(SimulatedRig::new(
        &p,
        speed(),
        DT,
        &bad,
        Causality::default(),
        CW0,
    ));
    assert!(e.contains("actuator.bandwidth_hz"), "{e}");
}

/// The active variant of the reference pantograph on the rig (the same `[control]` law as in
/// `catenary simulate`): against a held CW height, its controller brings the measured contact
/// force to a reference 40 N below the passive static force, which a passive rig keeps.
#[test]
fn an_active_pantograph_on_the_rig_holds_its_reference() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let active = catenary::spec::PantographSpec::load(
        &root.join("configs/pantographs/en50318-2018-active.toml"),
    )
    .expect("active example");
    let f0 = active.mean_contact_force_n(speed());
    let target = f0 - 40.0;
    let mut p = active.clone();
    p.control.as_mut().expect("a [control] table").reference_n = Some(target);
    let mut r = SimulatedRig::new(&p, speed(), DT, &quiet(), Causality::default(), CW0)
        .expect("active rig");
    let mut passive = rig(&quiet(), Causality::default());
    let cmd = height(CW0);
    let (mut sum, mut sum_passive, mut n) = (0.0, 0.0, 0);
    for k in 0..20_000 {
        let m = r.step(Some(&cmd));
        let mp = passive.step(Some(&cmd));
        if k >= 16_000 {
            sum += m.contact_force_n;
            sum_passive += mp.contact_force_n;
            n += 1;
        }
    }
    let (mean, mean_passive) = (sum / n as f64, sum_passive / n as f64);
    assert!(
        (mean - target).abs() < 0.5,
        "active: {mean} N against the reference {target} N"
    );
    assert!(
        (mean_passive - f0).abs() < 1e-6,
        "passive: {mean_passive} N"
    );
}
