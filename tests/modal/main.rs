//! The reduced modal model against the full FEM.
//!
//! Fair comparisons: with every mode kept and the modes stepped by the full model's own
//! Newmark rule, the modal model is the full model in other coordinates, so the two agree to
//! rounding (the Rayleigh damping is diagonal in the modes; the discrete dampers, which are
//! not, are switched off for that test). With truncated modes and the exact per-mode scheme
//! the differences are those of the reduction and of Newmark's period error, and are compared
//! on the EN 50318 statistics with a few-percent tolerance.

mod augment;

use catenary::dynamics::run::{RecordOptions, RunOutcome, simulate_on};
use catenary::dynamics::{MovingForce, Newmark, Simulation, SimulationSettings};
use catenary::fem::Dof;
use catenary::modal::discretise::ModalScheme;
use catenary::modal::file::{ModelFileError, decode, decode_checked, encode};
use catenary::modal::line_modes::{line_modes, line_modes_dense};
use catenary::modal::reduced::line_hash;
use catenary::modal::simulate::{ModalRunOptions, simulate_modal};
use catenary::modal::step::{ModalSettings, ModalStepper};
use catenary::modal::{ReducedModel, reduce};
use catenary::model::Line;
use catenary::reference::en50318;
use catenary::statics::prepare;

/// `run` on the full FEM of `structure`, without dropper histories.
fn full_outcome(run: &catenary::spec::Run, structure: &catenary::fem::Structure) -> RunOutcome {
    simulate_on(
        run,
        structure,
        RecordOptions { dropper_every: 0 },
        &mut |_| {},
    )
    .unwrap()
}

/// Modal run options without dropper histories.
fn modal_opts() -> ModalRunOptions {
    ModalRunOptions {
        record: RecordOptions { dropper_every: 0 },
        ..ModalRunOptions::default()
    }
}

fn short_line(spans: usize, element_m: f64, dampers: bool) -> Line {
    let mut line = en50318::line().unwrap();
    line.span_lengths_m = vec![55.0; spans];
    line.element_length_m = element_m;
    if !dampers {
        line.messenger_support.damping_n_s_per_m = 0.0;
        line.steady_arm.vertical_damping_n_s_per_m = 0.0;
    }
    line
}

#[test]
fn all_modes_reproduce_the_full_model_under_a_moving_force() {
    let line = short_line(2, 1.0, false);
    let p = prepare(&line).unwrap();
    let modes = line_modes_dense(&p.structure).unwrap();
    let model = ReducedModel::new(&line, &p.structure, &modes, f64::INFINITY).unwrap();
    let dt = 5e-4;
    let nm = Newmark::average_acceleration(dt);
    let speed = 80.0;
    let force = MovingForce {
        force_n: 60.0,
        start_x_m: 5.0,
    };
    let settings = SimulationSettings {
        speed_mps: speed,
        newmark: nm,
        max_iterations: 100,
    };
    let mut full = Simulation::with_forces(&p.structure, &[], &[force], settings).unwrap();
    let mut ms = ModalSettings::for_run(speed, dt, 55.0, nm);
    ms.scheme = ModalScheme::Newmark(nm);
    let mut modal = ModalStepper::new(&model, &[], &[force], ms).unwrap();
    let mesh = &p.structure.mesh;
    let probe = [
        mesh.midspan_stations[0],
        mesh.support_stations[1],
        mesh.midspan_stations[1],
    ];
    let mut max_u: f64 = 0.0;
    let mut max_err: f64 = 0.0;
    for _ in 0..1200 {
        full.step().unwrap();
        modal.step().unwrap();
        assert_eq!(full.slack_count(), modal.slack_count());
        for &s in &probe {
            let uf = mesh
                .dof(s, Dof::ContactW)
                .map_or(0.0, |i| full.displacement()[i]);
            let um = modal.cw_station_displacement_m(s);
            max_u = max_u.max(uf.abs());
            max_err = max_err.max((uf - um).abs());
        }
        let x = full.force_x_m(0);
        let uf = p.structure.cw_displacement_m(full.displacement(), x);
        max_err = max_err.max((uf - modal.cw_displacement_m(x)).abs());
    }
    assert!(max_u > 1e-3, "{max_u}");
    assert!(max_err < 1e-9 * max_u, "max error {max_err:e} of {max_u:e}");
}

#[test]
fn all_modes_reproduce_the_full_model_with_contact_and_slack_droppers() {
    let line = short_line(3, 1.0, false);
    let p = prepare(&line).unwrap();
    let modes = line_modes_dense(&p.structure).unwrap();
    let model = ReducedModel::new(&line, &p.structure, &modes, f64::INFINITY).unwrap();
    let mut run = en50318::case("double_320").unwrap();
    run.line = line;
    let dt = run.time_step_s;
    let nm = Newmark::average_acceleration(dt);
    let panto = run.pantographs[0].0.clone();
    let starts = [70.0, 20.0];
    let placements: Vec<_> = starts
        .iter()
        .map(|&x| catenary::dynamics::PantographPlacement {
            model: panto.clone(),
            start_x_m: x,
        })
        .collect();
    let settings = SimulationSettings {
        speed_mps: run.speed_mps,
        newmark: nm,
        max_iterations: 100,
    };
    let mut full = Simulation::new(&p.structure, &placements, settings).unwrap();
    let mut ms = ModalSettings::for_run(run.speed_mps, dt, 55.0, nm);
    ms.scheme = ModalScheme::Newmark(nm);
    let pants: Vec<_> = starts.iter().map(|&x| (panto.clone(), x)).collect();
    let mut modal = ModalStepper::new(&model, &pants, &[], ms).unwrap();
    let (mut max_err, mut slack_seen) = (0.0f64, 0usize);
    for _ in 0..1000 {
        full.step().unwrap();
        modal.step().unwrap();
        slack_seen = slack_seen.max(full.slack_count());
        for i in 0..2 {
            max_err = max_err.max((full.contact_force_n(i) - modal.contact_force_n(i)).abs());
        }
    }
    assert!(slack_seen > 0, "the case must exercise slack droppers");
    assert!(max_err < 1e-6, "contact force differs by {max_err:e} N");
}

#[test]
fn truncated_model_matches_the_full_model_on_a_short_en50318_line() {
    let line = short_line(10, 0.5, true);
    let p = prepare(&line).unwrap();
    let modes = line_modes(&p.structure, 80.0).unwrap();
    let model = ReducedModel::new(&line, &p.structure, &modes, 80.0).unwrap();
    for (case, spacing) in [("single_320", None), ("double_320", Some(110.0))] {
        let mut run = en50318::case(case).unwrap();
        run.line = line.clone();
        run.trailing_start_m = 55.0;
        run.section_m = (165.0, 330.0);
        if let Some(s) = spacing {
            run = run.with_spacing(1, s);
        }
        let full = full_outcome(&run, &p.structure);
        let modal = simulate_modal(&run, &model, modal_opts(), &mut |_| {}).unwrap();
        for (f, m) in full.stats.iter().zip(&modal.outcome.stats) {
            let (a, b) = (&f.force, &m.force);
            let rel = |x: f64, y: f64, scale: f64| (x - y).abs() / scale;
            println!(
                "{case} p{}: mean {:.2}/{:.2} sigma {:.2}/{:.2} max {:.1}/{:.1} min {:.1}/{:.1}",
                f.index, a.mean_n, b.mean_n, a.std_n, b.std_n, a.max_n, b.max_n, a.min_n, b.min_n
            );
            // Measured at 80 Hz: F_m within 0.1 %, σ within 4 % (trailing pantograph; 1.2 %
            // single), extremes within 4 % of F_m.
            assert!(rel(a.mean_n, b.mean_n, a.mean_n) < 0.005);
            assert!(rel(a.std_n, b.std_n, a.std_n) < 0.05);
            assert!(rel(a.max_n, b.max_n, a.mean_n) < 0.04);
            assert!(rel(a.min_n, b.min_n, a.mean_n) < 0.04);
        }
        assert_eq!(modal.slack_outside_window, 0);
    }
}

#[test]
fn model_file_round_trips_and_checks_version_hash_and_integrity() {
    let line = short_line(2, 1.0, true);
    let model = reduce(&line, 30.0).unwrap();
    let bytes = encode(&model);
    let back = decode_checked(&bytes, "m.bin", &line_hash(&line)).unwrap();
    assert_eq!(back, model);

    let mut other = line.clone();
    other.contact.tension_n += 1.0;
    let e = decode_checked(&bytes, "m.bin", &line_hash(&other)).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, ModelFileError::LineMismatch { .. }));
    assert!(msg.contains("m.bin"), "{msg}");
    assert!(
        msg.contains(&catenary::modal::reduced::hash_hex(&model.line_hash)),
        "{msg}"
    );
    assert!(
        msg.contains(&catenary::modal::reduced::hash_hex(&line_hash(&other))),
        "{msg}"
    );

    let mut v = bytes.clone();
    v[8] = 9;
    assert!(matches!(
        decode(&v, "m.bin"),
        Err(ModelFileError::Version { found: 9, .. })
    ));
    let e = decode(&bytes[..bytes.len() / 2], "m.bin").unwrap_err();
    assert!(matches!(e, ModelFileError::Truncated { .. }), "{e}");
    assert!(e.to_string().contains("m.bin"));
    let mut c = bytes.clone();
    let mid = c.len() / 2;
    c[mid] ^= 0x40;
    assert!(matches!(
        decode(&c, "m.bin"),
        Err(ModelFileError::Corrupt { .. })
    ));
    assert!(matches!(
        decode(b"NOTAMODEL...", "x"),
        Err(ModelFileError::BadMagic { .. })
    ));
    // Never panics on arbitrary prefixes or garbage.
    for n in (0..bytes.len()).step_by(997) {
        let _ = decode(&bytes[..n], "m.bin");
    }
    let mut g = bytes.clone();
    for b in g.iter_mut().skip(12).step_by(7) {
        *b = b.wrapping_mul(31).wrapping_add(7);
    }
    let _ = decode(&g, "garbage");
}
