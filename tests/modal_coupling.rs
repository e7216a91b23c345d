//! The external couplings of the modal stepper (the two HIL causalities) against the simulated
//! pantograph: replaying, through each coupling, what a simulated pantograph did must give the
//! same catenary, because each coupling solves the same step equations with one unknown given.

use catenary::dynamics::Newmark;
use catenary::modal::ReducedModel;
use catenary::modal::line_modes::line_modes;
use catenary::modal::step::{Coupling, ModalSettings, ModalStepper};
use catenary::model::Line;
use catenary::reference::en50318;
use catenary::statics::prepare;

fn model(spans: usize) -> (Line, ReducedModel) {
    let mut line = en50318::line().unwrap();
    line.span_lengths_m = vec![55.0; spans];
    line.element_length_m = 1.0;
    let p = prepare(&line).unwrap();
    let modes = line_modes(&p.structure, 60.0).unwrap();
    let m = ReducedModel::new(&line, &p.structure, &modes, 60.0).unwrap();
    (line, m)
}

/// Runs a simulated pantograph and records, per step, its contact force, head displacement and
/// the CW height at its contact point.
fn reference(
    model: &ReducedModel,
    settings: ModalSettings,
    steps: usize,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let panto = en50318::case("single_320").unwrap().pantographs[0]
        .0
        .clone();
    let mut sim = ModalStepper::new(model, &[(panto, 30.0)], &[], settings).unwrap();
    let (mut f, mut h, mut cw) = (vec![], vec![], vec![]);
    for _ in 0..steps {
        sim.step().unwrap();
        f.push(sim.contact_force_n(0));
        h.push(sim.head_displacement_m(0));
        cw.push(sim.cw_height_at_pantograph_m(0));
    }
    (f, h, cw)
}

fn settings() -> ModalSettings {
    let dt = 5e-4;
    ModalSettings::for_run(320.0 / 3.6, dt, 55.0, Newmark::average_acceleration(dt))
}

#[test]
fn force_coupling_replays_a_simulated_pantograph() {
    let (_, m) = model(5);
    let steps = 1800;
    let (f, _, cw) = reference(&m, settings(), steps);
    let panto = en50318::case("single_320").unwrap().pantographs[0]
        .0
        .clone();
    let mut sim =
        ModalStepper::with_couplings(&m, &[(panto, 30.0, Coupling::Force)], &[], settings())
            .unwrap();
    let mut max_err: f64 = 0.0;
    let span = cw.iter().fold(0.0f64, |a, &b| a.max((b - cw[0]).abs()));
    for k in 0..steps {
        sim.set_force_input(0, f[k]);
        sim.step().unwrap();
        assert_eq!(sim.contact_force_n(0), f[k]);
        max_err = max_err.max((sim.cw_height_at_pantograph_m(0) - cw[k]).abs());
    }
    assert!(span > 5e-3, "the CW must move: {span}");
    assert!(max_err < 1e-9, "CW height differs by {max_err:e} m");
}

#[test]
fn head_coupling_replays_a_simulated_pantograph() {
    let (_, m) = model(5);
    let steps = 1800;
    let (f, h, _) = reference(&m, settings(), steps);
    let panto = en50318::case("single_320").unwrap().pantographs[0]
        .0
        .clone();
    let mut sim =
        ModalStepper::with_couplings(&m, &[(panto, 30.0, Coupling::Head)], &[], settings())
            .unwrap();
    let mut max_err: f64 = 0.0;
    for k in 0..steps {
        sim.set_head_input(0, h[k]);
        sim.step().unwrap();
        max_err = max_err.max((sim.contact_force_n(0) - f[k]).abs());
    }
    let range =
        f.iter().cloned().fold(f64::MIN, f64::max) - f.iter().cloned().fold(f64::MAX, f64::min);
    assert!(range > 20.0, "the force must vary: {range}");
    assert!(max_err < 1e-6, "contact force differs by {max_err:e} N");
}

#[test]
fn head_coupling_loses_contact_when_the_head_drops() {
    let (_, m) = model(5);
    let panto = en50318::case("single_320").unwrap().pantographs[0]
        .0
        .clone();
    let mut sim =
        ModalStepper::with_couplings(&m, &[(panto, 30.0, Coupling::Head)], &[], settings())
            .unwrap();
    sim.set_head_input(0, -0.05);
    sim.step().unwrap();
    assert!(!sim.in_contact(0));
    assert_eq!(sim.contact_force_n(0), 0.0);
    sim.set_head_input(0, 0.0);
    for _ in 0..5 {
        sim.step().unwrap();
    }
    assert!(sim.in_contact(0));
    assert!(sim.contact_force_n(0) > 0.0);
}

#[test]
fn speed_changes_move_the_contact_point_by_the_travelled_distance() {
    let (_, m) = model(5);
    let panto = en50318::case("single_320").unwrap().pantographs[0]
        .0
        .clone();
    let mut s = settings();
    s.speed_mps = 10.0;
    let mut sim =
        ModalStepper::with_couplings(&m, &[(panto, 30.0, Coupling::Force)], &[], s).unwrap();
    for _ in 0..100 {
        sim.step().unwrap();
    }
    sim.set_speed_mps(20.0);
    for _ in 0..100 {
        sim.step().unwrap();
    }
    let expected = 30.0 + 100.0 * 5e-4 * 10.0 + 100.0 * 5e-4 * 20.0;
    assert!((sim.pantograph_x_m(0) - expected).abs() < 1e-9);
    assert!((sim.distance_m() - (expected - 30.0)).abs() < 1e-9);
}

#[test]
fn forecast_propagates_the_modes_exactly_with_the_force_held() {
    let (_, m) = model(5);
    let panto = en50318::case("single_320").unwrap().pantographs[0]
        .0
        .clone();
    let mut s = settings();
    s.speed_mps = 0.0;
    let mut sim =
        ModalStepper::with_couplings(&m, &[(panto, 80.0, Coupling::Force)], &[], s).unwrap();
    let dt = s.dt_s;
    let steps = 10;
    sim.set_prediction_horizon_s(steps as f64 * dt);
    // A force step: after the first step the modal force is constant.
    sim.set_force_input(0, 250.0);
    sim.step().unwrap();
    let forecast = sim.cw_modal_forecast_m(0);
    let now = sim.cw_modal_prediction_m(0, 0.0);
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let then = sim.cw_modal_prediction_m(0, 0.0);
    assert!(
        (then - now).abs() > 1e-4,
        "the CW must move: {now} → {then}"
    );
    assert!(
        (forecast - then).abs() < 1e-9 * (then - now).abs().max(1e-3),
        "forecast {forecast} vs stepped {then}"
    );
}
