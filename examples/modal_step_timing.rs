//! p50/p99/max of the time per `ModalStepper::step` on the EN 50318 line (20 spans, 0.25 m
//! mesh) reduced to its lowest 500, 1000 and 2000 modes (with their residual flexibility),
//! 1 and 2 pantographs at 320 km/h (the double_320 case, 200 m apart), each step timed with
//! `Instant` over 10 000 steps from the start of the run (contact, slack droppers and all; a
//! longer timing starts the run again before the leading pantograph reaches the end of the
//! line).
//! `cargo run --release --example modal_step_timing [MODES PANTOGRAPHS STEPS]`: the arguments
//! time one case only, e.g. `2000 2 100000` for a profile of the step (`perf record`) in which
//! the set-up (eigensolution, residual flexibility) is a small part.
use catenary::dynamics::Newmark;
use catenary::modal::ReducedModel;
use catenary::modal::eigen::{EigenOptions, solve_generalized};
use catenary::modal::line_modes::LineModes;
use catenary::modal::step::{ModalSettings, ModalStepper};
use catenary::reference::en50318;
use catenary::statics::prepare;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()
        .map_err(|e| anyhow::anyhow!("arguments MODES PANTOGRAPHS STEPS: {e}"))?;
    let (mode_counts, pantograph_counts, steps) = match args[..] {
        [] => (vec![500, 1000, 2000], vec![1, 2], 10_000),
        [m, p, n] if (1..=2).contains(&p) && m > 0 && n > 0 => (vec![m], vec![p], n),
        _ => anyhow::bail!("arguments: MODES PANTOGRAPHS(1 or 2) STEPS, or none"),
    };
    let max_modes = *mode_counts.iter().max().unwrap_or(&2000);
    let line = en50318::line()?;
    let p = prepare(&line)?;
    let s = &p.structure;
    let opts = EigenOptions {
        max_modes: Some(max_modes),
        ..EigenOptions::default()
    };
    let e = solve_generalized(s.stiffness.as_ref(), s.mass.as_ref(), &opts)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let n = s.dof_count();
    let run = en50318::case("double_320")?;
    let dt = run.time_step_s;
    let panto = run.pantographs[0].0.clone();
    println!(
        "| modes | cut-off [Hz] | pantographs | p50 [µs] | p99 [µs] | max [µs] | steps/s | iterations/step | max droppers checked | max slack | checks by drift / single / exact | entry stations/step |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for &modes in &mode_counts {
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
        for &np in &pantograph_counts {
            let starts: Vec<_> = [255.0, 55.0][..np]
                .iter()
                .map(|&x| (panto.clone(), x))
                .collect();
            let settings =
                ModalSettings::for_run(run.speed_mps, dt, 55.0, Newmark::average_acceleration(dt));
            let mut sim = ModalStepper::new(&m, &starts, &[], settings)?;
            let mut t = Vec::with_capacity(steps);
            let (mut iterations, mut stepped, mut stations) = (0, 0, 0);
            let mut checks = [0usize; 3];
            let t_all = Instant::now();
            for _ in 0..steps {
                // A long timing starts the run again before the leading pantograph leaves
                // the line (the restart is not timed).
                if sim.pantograph_x_m(0) > m.length_m() - 60.0 {
                    iterations += sim.counters().iterations;
                    stepped += sim.counters().steps;
                    stations += sim.counters().entry_stations;
                    let c = sim.counters();
                    checks[0] += c.drift_checks;
                    checks[1] += c.single_checks;
                    checks[2] += c.exact_checks;
                    sim = ModalStepper::new(&m, &starts, &[], settings)?;
                }
                let t0 = Instant::now();
                sim.step()?;
                t.push(t0.elapsed().as_secs_f64() * 1e6);
            }
            let rate = steps as f64 / t_all.elapsed().as_secs_f64();
            t.sort_by(f64::total_cmp);
            let c = sim.counters();
            let all =
                (checks.iter().sum::<usize>() + c.drift_checks + c.single_checks + c.exact_checks)
                    .max(1);
            let share = |i: usize, x: usize| (checks[i] + x) as f64 / all as f64;
            println!(
                "| {modes} | {f_hz:.1} | {np} | {:.1} | {:.1} | {:.1} | {rate:.0} | {:.2} | {} | {} | {:.3} / {:.3} / {:.4} | {:.2} |",
                t[t.len() / 2],
                t[t.len() * 99 / 100],
                t[t.len() - 1],
                (iterations + c.iterations) as f64 / (stepped + c.steps) as f64,
                c.max_checked_droppers,
                c.max_slack_droppers,
                share(0, c.drift_checks),
                share(1, c.single_checks),
                share(2, c.exact_checks),
                (stations + c.entry_stations) as f64 / (stepped + c.steps) as f64
            );
        }
    }
    Ok(())
}
