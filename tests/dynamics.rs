//! Dynamics against analytic results: energy conservation of the undamped linear system and a
//! constant force moving on a taut string.

use catenary::dynamics::{MovingForce, Newmark, Simulation, SimulationSettings};
use catenary::fem::Dof;
use catenary::model::DropperStiffness;
use catenary::spec::LineSpec;
use catenary::statics::prepare;
use std::f64::consts::PI;
use std::path::Path;

/// A line whose contact wire behaves as a taut string pinned at both ends: no bending, no
/// damping, steady arms without stiffness, droppers so soft that they decouple the messenger.
///
/// The messenger's 10 MN and the droppers' 10⁻⁶ N/m are outside what a line file may give
/// (`catenary::spec::plausible`): the file gives real values, and the idealisation is set on the
/// validated line.
fn string_line(
    tension_n: f64,
    rho: f64,
    spans: usize,
    span_m: f64,
    element_m: f64,
) -> catenary::model::Line {
    let text = format!(
        r#"
schema_version = 1
name = "taut string"
[contact_wire]
tension_n = {tension_n}
line_density_kg_per_m = {rho}
axial_stiffness_n = 1e7
bending_stiffness_n_m2 = 0.0
[messenger_wire]
tension_n = 16000.0
line_density_kg_per_m = 1.0
axial_stiffness_n = 1e9
bending_stiffness_n_m2 = 0.0
[spans]
count = {spans}
length_m = {span_m}
[droppers]
positions_m = [{half}]
presag_m = [0.0]
stiffness_n_per_m = 1e5
line_density_kg_per_m = 0.0
clamp_mass_contact_kg = 0.0
clamp_mass_messenger_kg = 0.0
[steady_arm]
length_m = 1.0
mass_kg = 0.0
vertical_stiffness_n_per_m = 0.0
[messenger_support]
stiffness_n_per_m = 1e9
[geometry]
encumbrance_m = 1.0
stagger_m = 0.0
[damping]
rayleigh_alpha_per_s = 0.0
rayleigh_beta_s = 0.0
[mesh]
target_element_length_m = {element_m}
"#,
        half = span_m / 2.0
    );
    let mut line = LineSpec::parse(Path::new("string.toml"), &text).unwrap();
    line.messenger.tension_n = 1e7;
    line.dropper_stiffness = DropperStiffness::Fixed(1e-6);
    line
}

#[test]
fn undamped_linear_system_conserves_energy() {
    let line = catenary::reference::en50318::line()
        .unwrap()
        .with_span_count(4);
    let mut line = line;
    line.rayleigh_alpha_per_s = 0.0;
    line.rayleigh_beta_s = 0.0;
    line.messenger_support.damping_n_s_per_m = 0.0;
    let p = prepare(&line).unwrap();
    let n = p.structure.dof_count();
    let settings = SimulationSettings {
        speed_mps: 0.0,
        newmark: Newmark::average_acceleration(1e-3),
        max_iterations: 50,
    };
    let mut sim = Simulation::new(&p.structure, &[], settings).unwrap();
    // A smooth 1 mm initial velocity field on the contact wire (small: no dropper goes slack).
    let mut v0 = vec![0.0; n];
    let len = line.length_m();
    for (st, x) in p.mesh.x_m.iter().enumerate() {
        if let Some(d) = p.mesh.dof(st, Dof::ContactW) {
            v0[d] = 0.02 * (PI * x / len).sin();
        }
    }
    sim.set_state(&vec![0.0; n], &v0);
    let e0 = sim.linear_energy_j();
    assert!(e0 > 0.0);
    let mut max_dev: f64 = 0.0;
    for _ in 0..2000 {
        sim.step().unwrap();
        assert_eq!(sim.slack_count(), 0);
        max_dev = max_dev.max((sim.linear_energy_j() - e0).abs() / e0);
    }
    assert!(max_dev < 1e-9, "relative energy drift {max_dev:e}");
}

/// Analytic response of a pinned string of length L to a force F moving from x = 0 at speed v
/// (modal superposition, sub-critical speed).
struct StringCase {
    force_n: f64,
    speed_mps: f64,
    length_m: f64,
    tension_n: f64,
    rho: f64,
}

fn string_moving_force(case: &StringCase, x: f64, t: f64, modes: usize) -> f64 {
    let StringCase {
        force_n: f,
        speed_mps: v,
        length_m: l,
        tension_n: t_n,
        rho,
    } = *case;
    let c = (t_n / rho).sqrt();
    let mut w = 0.0;
    for n in 1..=modes {
        let k = n as f64 * PI / l;
        let om = k * c;
        let big = k * v;
        let amp = 2.0 * f / (rho * l) / (om * om - big * big);
        w += amp * (k * x).sin() * ((big * t).sin() - big / om * (om * t).sin());
    }
    w
}

#[test]
fn moving_force_on_a_taut_string_matches_the_analytic_solution() {
    let (t_n, rho, spans, span) = (20_000.0, 1.0, 4, 25.0);
    let l = spans as f64 * span;
    let line = string_line(t_n, rho, spans, span, 0.25);
    let p = prepare(&line).unwrap();
    let (force, v) = (100.0, 50.0);
    let dt = 1e-4;
    let settings = SimulationSettings {
        speed_mps: v,
        newmark: Newmark::average_acceleration(dt),
        max_iterations: 50,
    };
    let mut sim = Simulation::with_forces(
        &p.structure,
        &[],
        &[MovingForce {
            force_n: force,
            start_x_m: 0.0,
        }],
        settings,
    )
    .unwrap();
    let probes = [0.25 * l, 0.5 * l, 0.7 * l];
    let mut worst: f64 = 0.0;
    let mut peak: f64 = 0.0;
    let steps = (0.8 * l / v / dt).round() as usize;
    for s in 1..=steps {
        sim.step().unwrap();
        if s % 200 == 0 {
            let t = sim.time_s();
            for &x in &probes {
                let fem = p.structure.cw_displacement_m(sim.displacement(), x);
                let case = StringCase {
                    force_n: force,
                    speed_mps: v,
                    length_m: l,
                    tension_n: t_n,
                    rho,
                };
                let exact = string_moving_force(&case, x, t, 400);
                worst = worst.max((fem - exact).abs());
                peak = peak.max(exact.abs());
            }
        }
    }
    assert!(peak > 1e-3, "the test must deflect the string ({peak} m)");
    assert!(
        worst < 0.01 * peak,
        "max error {worst:e} m vs peak {peak:e} m"
    );
}
