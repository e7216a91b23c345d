//! Accuracy of the reduced modal model against the full FEM on the EN 50318 cases: for each
//! case and cut-off, the relative difference of F_m, σ, σ(0–5 Hz), σ(5–20 Hz), F_max, F_min.
//!
//! `cargo run --release --example modal_accuracy -- [--cases a,b] [--cutoffs 20,40]
//!  [--spans N] [--element M] [--newmark] [--no-dampers] [--window SPANS] [--augment]
//!  [--augment-vectors K]`
//!
//! `--spans`/`--element` shorten the line (development aid); `--newmark` steps the modes with
//! the full model's Newmark rule instead of the exact scheme; `--augment` adds one pseudo-mode
//! per dropper (`catenary::modal::augment`).
use catenary::dynamics::Newmark;
use catenary::dynamics::run::{RecordOptions, simulate_on};
use catenary::modal::ReducedModel;
use catenary::modal::discretise::ModalScheme;
use catenary::modal::line_modes::line_modes;
use catenary::modal::simulate::{ModalRunOptions, simulate_modal};
use catenary::reference::en50318;
use catenary::statics::prepare;
use std::time::Instant;

fn arg(name: &str) -> Option<String> {
    let a: Vec<String> = std::env::args().collect();
    a.iter()
        .position(|x| x == name)
        .and_then(|i| a.get(i + 1).cloned())
}

fn main() -> anyhow::Result<()> {
    let flag = |n: &str| std::env::args().any(|a| a == n);
    let cases: Vec<String> = arg("--cases")
        .unwrap_or_else(|| "single_275,single_320,double_275,double_320".into())
        .split(',')
        .map(String::from)
        .collect();
    let cutoffs: Vec<f64> = arg("--cutoffs")
        .unwrap_or_else(|| "20,40,60,80".into())
        .split(',')
        .map(|s| s.parse())
        .collect::<Result<_, _>>()?;
    // `--window SPANS`: the same window behind and ahead (default: the stepper's defaults).
    let window: Option<f64> = arg("--window").map(|s| s.parse()).transpose()?;
    let (window_behind, window_ahead) = window.map_or(
        (
            catenary::modal::step::WINDOW_BEHIND_SPANS,
            catenary::modal::step::WINDOW_AHEAD_SPANS,
        ),
        |w| (w, w),
    );
    let first = en50318::case(&cases[0])?;
    let mut line = first.line.clone();
    if let Some(n) = arg("--spans") {
        line.span_lengths_m = vec![line.span_lengths_m[0]; n.parse()?];
    }
    if let Some(e) = arg("--element") {
        line.element_length_m = e.parse()?;
    }
    if flag("--no-dampers") {
        line.messenger_support.damping_n_s_per_m = 0.0;
        line.steady_arm.vertical_damping_n_s_per_m = 0.0;
    }
    let t0 = Instant::now();
    let prepared = prepare(&line)?;
    println!(
        "line: {} spans, {} DOFs (prepared in {:.1} s)",
        line.span_count(),
        prepared.structure.dof_count(),
        t0.elapsed().as_secs_f64()
    );
    let max_cut = cutoffs.iter().copied().fold(0.0, f64::max);
    let t0 = Instant::now();
    let modes = line_modes(&prepared.structure, max_cut)?;
    println!(
        "{} modes below {max_cut} Hz in {:.1} s",
        modes.mode_count(),
        t0.elapsed().as_secs_f64()
    );
    println!(
        "| case | pantograph | cut-off [Hz] | modes | F_m | σ | σ(0–5 Hz) | σ(5–20 Hz) | F_max | F_min | full / modal wall [s] |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for name in &cases {
        let mut run = en50318::case(name)?;
        run.line = line.clone();
        if arg("--spans").is_some() {
            let span = line.span_lengths_m[0];
            run.trailing_start_m = span;
            run.section_m = (3.0 * span, 6.0 * span);
            if run.pantographs.len() > 1 {
                run = run.with_spacing(1, 2.0 * span);
            }
        }
        let t0 = Instant::now();
        if flag("--skip-full") {
            for &cut in &cutoffs {
                let model = match arg("--reach") {
                    Some(r) => ReducedModel::with_reach(
                        &line,
                        &prepared.structure,
                        &modes,
                        cut,
                        r.parse()?,
                    )?,
                    None => ReducedModel::new(&line, &prepared.structure, &modes, cut)?,
                };
                let mut opts = ModalRunOptions {
                    record: RecordOptions { dropper_every: 0 },
                    window_behind_spans: window_behind,
                    window_ahead_spans: window_ahead,
                    ..ModalRunOptions::default()
                };
                if flag("--newmark") {
                    opts.scheme =
                        ModalScheme::Newmark(Newmark::average_acceleration(run.time_step_s));
                }
                let o = simulate_modal(&run, &model, opts, &mut |_| {})?;
                for m in &o.outcome.stats {
                    println!(
                        "{name} {cut} Hz p{}: mean {:.2} sigma {:.2} max {:.1} min {:.1}; {:?} outside {}",
                        m.index,
                        m.force.mean_n,
                        m.force.std_n,
                        m.force.max_n,
                        m.force.min_n,
                        o.modal,
                        o.slack_outside_window
                    );
                }
            }
            continue;
        }
        let full = simulate_on(
            &run,
            &prepared.structure,
            RecordOptions { dropper_every: 0 },
            &mut |_| {},
        )?;
        let full_wall = t0.elapsed().as_secs_f64();
        for f in &full.stats {
            let s = &f.force;
            println!(
                "| {name} | {} full | – | {} DOFs | {:.2} N | {:.2} N | {:.2} N | {:.2} N | {:.1} N | {:.1} N | {full_wall:.1} |",
                f.index + 1,
                full.dofs,
                s.mean_n,
                s.std_n,
                s.std_0_5hz_n,
                s.std_5_20hz_n,
                s.max_n,
                s.min_n
            );
        }
        for &cut in &cutoffs {
            let keep = modes
                .omega2
                .iter()
                .take_while(|w2| w2.sqrt() / (2.0 * std::f64::consts::PI) < cut)
                .count();
            let sub = catenary::modal::line_modes::LineModes {
                omega2: modes.omega2[..keep].to_vec(),
                shapes: modes.shapes[..keep * modes.dof_count].to_vec(),
                dof_count: modes.dof_count,
            };
            let sub = if flag("--augment") {
                let per: usize = arg("--augment-vectors").map_or(Ok(1), |s| s.parse())?;
                let (aug, info) =
                    catenary::modal::augment::augment(&prepared.structure, &sub, per)?;
                println!(
                    "  (augmented: {} pseudo-modes, {:.0}–{:.0} Hz, coupling {:.1e})",
                    info.added,
                    info.min_frequency_hz,
                    info.max_frequency_hz,
                    info.max_coupling_to_kept
                );
                aug
            } else {
                sub
            };
            let model = ReducedModel::new(&line, &prepared.structure, &sub, cut)?;
            let mut opts = ModalRunOptions {
                record: RecordOptions { dropper_every: 0 },
                window_behind_spans: window_behind,
                window_ahead_spans: window_ahead,
                ..ModalRunOptions::default()
            };
            if flag("--newmark") {
                opts.scheme = ModalScheme::Newmark(Newmark::average_acceleration(run.time_step_s));
            }
            let t0 = Instant::now();
            let modal = simulate_modal(&run, &model, opts, &mut |_| {})?;
            let wall = t0.elapsed().as_secs_f64();
            for (f, m) in full.stats.iter().zip(&modal.outcome.stats) {
                let (a, b) = (&f.force, &m.force);
                let pct = |x: f64, y: f64| 100.0 * (y - x) / x;
                println!(
                    "| {name} | {} | {cut} | {keep} | {:+.2} % | {:+.2} % | {:+.2} % | {:+.2} % | {:+.2} % | {:+.2} % | {wall:.1} |",
                    f.index + 1,
                    pct(a.mean_n, b.mean_n),
                    pct(a.std_n, b.std_n),
                    pct(a.std_0_5hz_n, b.std_0_5hz_n),
                    pct(a.std_5_20hz_n, b.std_5_20hz_n),
                    pct(a.max_n, b.max_n),
                    pct(a.min_n, b.min_n),
                );
            }
            if modal.slack_outside_window > 0 {
                println!(
                    "  (warning: {} droppers slack outside the window)",
                    modal.slack_outside_window
                );
            }
        }
    }
    Ok(())
}
