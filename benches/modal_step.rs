//! Time per step of the reduced modal model (`modal_step`): synthetic models of 500, 1000 and
//! 2000 modes on the EN 50318 line geometry (20 spans, 0.25 m mesh), with 1 and 2
//! pantographs at 320 km/h, dropper windows of ±2 spans. One iteration is one
//! `ModalStepper::step`.
//!
//! Run with `cargo bench --bench modal_step`; method and figures in `docs/performance.md`
//! (the p50/p99 per step come from `examples/modal_step_timing.rs`).

use catenary::dynamics::Newmark;
use catenary::modal::ReducedModel;
use catenary::modal::step::{ModalSettings, ModalStepper};
use catenary::modal::synthetic::synthetic_model;
use catenary::reference::en50318;
use catenary::statics::prepare;
use divan::Bencher;

fn main() {
    divan::main();
}

fn model(modes: usize) -> ReducedModel {
    let line = en50318::line().expect("built-in line");
    let p = prepare(&line).expect("prepare");
    synthetic_model(&p.structure, line.contact.line_density_kg_per_m, modes)
}

fn bench(bencher: Bencher, modes: usize, pantographs: usize) {
    let m = model(modes);
    let run = en50318::case("double_320").expect("built-in case");
    let dt = run.time_step_s;
    let panto = run.pantographs[0].0.clone();
    let starts: Vec<_> = [260.0, 60.0][..pantographs]
        .iter()
        .map(|&x| (panto.clone(), x))
        .collect();
    let settings =
        ModalSettings::for_run(run.speed_mps, dt, 55.0, Newmark::average_acceleration(dt));
    let mut sim = ModalStepper::new(&m, &starts, &[], settings).expect("stepper");
    bencher.bench_local(|| {
        if sim.pantograph_x_m(0) > 1000.0 {
            sim = ModalStepper::new(&m, &starts, &[], settings).expect("stepper");
        }
        sim.step().expect("step")
    });
}

#[divan::bench(args = [500, 1000, 2000], sample_count = 100, sample_size = 50)]
fn modal_step_1_pantograph(bencher: Bencher, modes: usize) {
    bench(bencher, modes, 1);
}

#[divan::bench(args = [500, 1000, 2000], sample_count = 100, sample_size = 50)]
fn modal_step_2_pantographs(bencher: Bencher, modes: usize) {
    bench(bencher, modes, 2);
}
