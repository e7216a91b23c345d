//! p50/p99/max of the time per `ModalStepper::step` on the EN 50318 line (20 spans, 0.25 m
//! mesh) reduced to its lowest 500, 1000 and 2000 modes (with their residual flexibility),
//! 1 and 2 pantographs at 320 km/h (the double_320 case, 200 m apart), each step timed with
//! `Instant` over 10 000 steps from the start of the run (contact, slack droppers and all).
//! `cargo run --release --example modal_step_timing`
use catenary::dynamics::Newmark;
use catenary::modal::ReducedModel;
use catenary::modal::eigen::{EigenOptions, solve_generalized};
use catenary::modal::line_modes::LineModes;
use catenary::modal::step::{ModalSettings, ModalStepper};
use catenary::reference::en50318;
use catenary::statics::prepare;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let line = en50318::line()?;
    let p = prepare(&line)?;
    let s = &p.structure;
    let opts = EigenOptions {
        max_modes: Some(2000),
        ..EigenOptions::default()
    };
    let e = solve_generalized(s.stiffness.as_ref(), s.mass.as_ref(), &opts)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let n = s.dof_count();
    let run = en50318::case("double_320")?;
    let dt = run.time_step_s;
    let panto = run.pantographs[0].0.clone();
    println!(
        "| modes | cut-off [Hz] | pantographs | p50 [µs] | p99 [µs] | max [µs] | steps/s | max droppers checked | max slack |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for modes in [500, 1000, 2000] {
        let mut shapes = vec![0.0; n * modes];
        for j in 0..modes {
            for i in 0..n {
                shapes[j * n + i] = e.modes[(i, j)];
            }
        }
        let lm = LineModes {
            omega2: e.omega2[..modes].to_vec(),
            shapes,
            dof_count: n,
        };
        let f_hz = e.frequency_hz[modes - 1];
        let m = ReducedModel::new(&line, s, &lm, f_hz)?;
        for np in [1, 2] {
            let starts: Vec<_> = [255.0, 55.0][..np]
                .iter()
                .map(|&x| (panto.clone(), x))
                .collect();
            let settings =
                ModalSettings::for_run(run.speed_mps, dt, 55.0, Newmark::average_acceleration(dt));
            let mut sim = ModalStepper::new(&m, &starts, &[], settings)?;
            let mut t = Vec::with_capacity(10_000);
            let t_all = Instant::now();
            for _ in 0..10_000 {
                let t0 = Instant::now();
                sim.step()?;
                t.push(t0.elapsed().as_secs_f64() * 1e6);
            }
            let rate = 10_000.0 / t_all.elapsed().as_secs_f64();
            t.sort_by(f64::total_cmp);
            let c = sim.counters();
            println!(
                "| {modes} | {f_hz:.1} | {np} | {:.1} | {:.1} | {:.1} | {rate:.0} | {} | {} |",
                t[t.len() / 2],
                t[t.len() * 99 / 100],
                t[t.len() - 1],
                c.max_checked_droppers,
                c.max_slack_droppers
            );
        }
    }
    Ok(())
}
