//! `catenary simulate <run.toml> [--model full|modal]`: runs the full FEM (or the reduced modal
//! model) and writes a JSON report, CSV time histories and PNG plots.

use super::output::csv::write_columns;
use super::output::plot::{Band, LegendPosition, LinePlot, LineSeries, SeriesStyle};
use super::output::stale::Family;
use anyhow::{Context, Result};
use catenary::dynamics::run::{RecordOptions, RunOutcome, simulate};
use catenary::modal::ReducedModel;
use catenary::modal::file::decode_checked;
use catenary::modal::reduced::line_hash;
use catenary::modal::simulate::{ModalRunOptions, simulate_modal};
use catenary::spec::{Run, RunSpec};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

/// Which model `simulate` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// The full nonlinear FEM.
    Full,
    /// The reduced modal model.
    Modal,
}

/// Model options of `simulate`.
#[derive(Debug, Clone, clap::Args)]
pub struct ModelArgs {
    /// Model to run.
    #[arg(long, value_enum, default_value_t = ModelKind::Full)]
    pub model: ModelKind,
    /// Cut-off of the modal model when it is computed for this run [Hz] (default 80).
    #[arg(long)]
    pub max_hz: Option<f64>,
    /// Modal model file written by `catenary reduce` (checked against the run's line); its
    /// cut-off and pseudo-modes are the file's.
    #[arg(long, conflicts_with_all = ["max_hz", "no_augment"])]
    pub modes_file: Option<std::path::PathBuf>,
    /// Leave out the dropper pseudo-modes when the modal model is computed for this run
    /// (the eigenmodes only; for comparisons, docs/validation.md).
    #[arg(long)]
    pub no_augment: bool,
    /// Droppers the modal model checks for slackening, in spans behind and ahead of each
    /// pantograph, `BEHIND,AHEAD` (others are checked every 100 steps and reported; the
    /// report's `slack_outside_window` says whether the windows held).
    #[arg(long, value_parser = parse_window_spans)]
    pub dropper_window_spans: Option<(f64, f64)>,
}

/// `BEHIND,AHEAD` in spans, each finite and positive.
fn parse_window_spans(s: &str) -> std::result::Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').collect();
    let [b, a] = parts[..] else {
        return Err(format!(
            "expected BEHIND,AHEAD in spans (e.g. 2,1), got {s:?}"
        ));
    };
    let num = |t: &str, what: &str| -> std::result::Result<f64, String> {
        match t.trim().parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
            _ => Err(format!(
                "{what} must be a positive number of spans, got {t:?}"
            )),
        }
    };
    Ok((num(b, "BEHIND")?, num(a, "AHEAD")?))
}

/// What the report says about a modal run.
#[derive(Debug, Serialize)]
pub struct ModalInfo {
    /// Modes of the model (eigenmodes and pseudo-modes).
    pub modes: usize,
    /// Of those, dropper pseudo-modes (modal truncation augmentation).
    pub pseudo_modes: usize,
    /// Cut-off of the model [Hz].
    pub max_frequency_hz: f64,
    /// Where the model came from.
    pub source: String,
    /// Counters of the modal stepper.
    pub counters: catenary::modal::step::ModalCounters,
    /// Droppers found slack outside the windows at the periodic checks (0: the window held).
    pub slack_outside_window: usize,
    /// The dropper windows, spans behind and ahead of each pantograph.
    pub dropper_window_spans: [f64; 2],
}

/// The JSON report of a run.
#[derive(Debug, Serialize)]
pub struct SimulateReport<'a> {
    /// Run name.
    pub run: &'a str,
    /// Train speed [km/h].
    pub speed_kmh: f64,
    /// Time step [s].
    pub time_step_s: f64,
    /// Catenary DOFs.
    pub dofs: usize,
    /// Evaluation section [m].
    pub section_m: (f64, f64),
    /// Model run.
    pub model: ModelKind,
    /// Modal model details (modal runs only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub modal: Option<ModalInfo>,
    /// Simulated time [s].
    pub simulated_s: f64,
    /// Wall time [s].
    pub wall_s: f64,
    /// Simulated time / wall time.
    pub real_time_factor: f64,
    /// Solver counters.
    pub counters: catenary::dynamics::SimulationCounters,
    /// Filter used for the statistics.
    pub filter: &'static str,
    /// Statistics per pantograph.
    pub pantographs: &'a [catenary::dynamics::run::PantographStats],
}

/// Description of the statistics filter (shared by every report).
pub const FILTER_NOTE: &str = "zero-phase Butterworth (forward-backward, scipy sosfiltfilt convention): 4th-order low-pass at 20 Hz (8th-order effective); sigma(0-5 Hz) from a 4th-order 5 Hz low-pass; sigma(5-20 Hz) from a 4th-order 5-20 Hz band-pass";

/// Runs the command.
pub fn run(
    path: &Path,
    out_dir: &Path,
    model: &ModelArgs,
    time_step_s: Option<f64>,
) -> Result<ExitCode> {
    model.check()?;
    let mut run = RunSpec::load(path)?;
    if let Some(w) = run.wave_speed_warning() {
        eprintln!("warning: {}: {w}", path.display());
    }
    override_time_step(&mut run, time_step_s)?;
    super::overwrite::output_dir("--out", out_dir)?;
    let reduced = match model.model {
        ModelKind::Full => None,
        ModelKind::Modal => Some(load_or_reduce(&run, model)?),
    };
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {percent}% eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message(run.name.clone());
    let t0 = Instant::now();
    let mut progress = |f: f64| bar.set_position((f * 1000.0) as u64);
    let (out, modal) = match &reduced {
        None => (
            simulate(&run, RecordOptions::default(), &mut progress)
                .with_context(|| format!("simulating {}", path.display()))?,
            None,
        ),
        Some((m, source)) => {
            let (behind, ahead) = model.window_spans();
            let options = ModalRunOptions {
                window_behind_spans: behind,
                window_ahead_spans: ahead,
                ..ModalRunOptions::default()
            };
            let o = simulate_modal(&run, m, options, &mut progress)
                .with_context(|| format!("simulating {} (modal model)", path.display()))?;
            let info = ModalInfo {
                modes: o.modes,
                pseudo_modes: m.pseudo_mode_count,
                max_frequency_hz: m.max_frequency_hz,
                source: source.clone(),
                counters: o.modal,
                slack_outside_window: o.slack_outside_window,
                dropper_window_spans: [behind, ahead],
            };
            (o.outcome, Some(info))
        }
    };
    bar.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();
    let report = SimulateReport {
        run: &run.name,
        speed_kmh: run.speed_mps * 3.6,
        time_step_s: run.time_step_s,
        dofs: out.dofs,
        section_m: out.section_m,
        model: model.model,
        modal,
        simulated_s: run.duration_s(),
        wall_s: wall,
        real_time_factor: run.duration_s() / wall,
        counters: out.counters,
        filter: FILTER_NOTE,
        pantographs: &out.stats,
    };
    let json = serde_json::to_string_pretty(&report)?;
    std::fs::write(out_dir.join("report.json"), &json).context("writing report.json")?;
    write_outputs(&run, &out, out_dir)?;
    print_summary(&report);
    println!("outputs in {}", out_dir.display());
    Ok(ExitCode::SUCCESS)
}

/// The modal model of the run: from `--modes-file` (checked against the run's line) or
/// computed now at `--max-hz`. Returns it with a description of its origin.
/// Replaces the run's time step with `--time-step-s` when given.
///
/// # Errors
/// A step that is not positive or longer than a tenth of the run.
pub(crate) fn override_time_step(run: &mut Run, time_step_s: Option<f64>) -> Result<()> {
    if let Some(dt) = time_step_s {
        let duration_s = run.duration_s();
        let most = (duration_s / 10.0).min(catenary::spec::run::MAX_TIME_STEP_S);
        if !(dt.is_finite() && dt > 0.0 && dt <= most) {
            anyhow::bail!(
                "--time-step-s {dt}: expected a positive time step of at most {most} s (a tenth \
                 of the run's {duration_s:.3} s, and 100 samples per second for the 20 Hz \
                 statistics)"
            );
        }
        run.time_step_s = dt;
        let steps = duration_s / dt;
        if steps > catenary::spec::run::MAX_STEPS as f64 {
            anyhow::bail!(
                "--time-step-s {dt}: the run's {duration_s:.3} s would take {steps:.3e} steps, \
                 expected at most {}",
                catenary::spec::run::MAX_STEPS
            );
        }
    }
    Ok(())
}

impl ModelArgs {
    /// The modal options need `--model modal`: with the full model they would be ignored.
    ///
    /// # Errors
    /// Naming the option.
    pub fn check(&self) -> Result<()> {
        if self.model == ModelKind::Full {
            if self.modes_file.is_some() {
                anyhow::bail!(
                    "--modes-file: needs --model modal (the full model reads no model file)"
                );
            }
            if self.no_augment {
                anyhow::bail!("--no-augment: needs --model modal");
            }
        }
        if self.model == ModelKind::Full {
            if self.max_hz.is_some() {
                anyhow::bail!("--max-hz: needs --model modal (the full model has no cut-off)");
            }
            if self.dropper_window_spans.is_some() {
                anyhow::bail!(
                    "--dropper-window-spans: needs --model modal (the full model checks every \
                     dropper every step)"
                );
            }
        }
        if let Some(hz) = self.max_hz {
            super::checks::cut_off_hz("--max-hz", hz)?;
        }
        Ok(())
    }

    /// The modal model's cut-off when it is computed for the run \[Hz\].
    pub fn max_hz(&self) -> f64 {
        self.max_hz
            .unwrap_or(catenary::modal::DEFAULT_MAX_FREQUENCY_HZ)
    }

    /// The dropper windows, `(behind, ahead)` in spans.
    pub fn window_spans(&self) -> (f64, f64) {
        self.dropper_window_spans.unwrap_or((
            catenary::modal::step::WINDOW_BEHIND_SPANS,
            catenary::modal::step::WINDOW_AHEAD_SPANS,
        ))
    }
}

pub(crate) fn load_or_reduce(run: &Run, args: &ModelArgs) -> Result<(ReducedModel, String)> {
    match &args.modes_file {
        Some(p) => {
            let bytes = std::fs::read(p).with_context(|| format!("reading {}", p.display()))?;
            let name = p.display().to_string();
            let m = decode_checked(&bytes, &name, &line_hash(&run.line))?;
            if let Some(w) = catenary::modal::cut_off_warning(m.max_frequency_hz) {
                eprintln!("warning: --modes-file {name}: {w}");
            }
            Ok((m, name))
        }
        None => {
            if let Some(w) = catenary::modal::cut_off_warning(args.max_hz()) {
                eprintln!("warning: --max-hz {}: {w}", args.max_hz());
            }
            let t0 = Instant::now();
            let m = catenary::modal::reduce_with(&run.line, args.max_hz(), !args.no_augment)
                .context("computing the modal model")?;
            println!(
                "modal model: {} modes below {} Hz and {} dropper pseudo-modes computed in {:.1} s (save it with `catenary reduce`)",
                m.eigenmode_count(),
                args.max_hz(),
                m.pseudo_mode_count,
                t0.elapsed().as_secs_f64()
            );
            Ok((m, format!("computed for this run at {} Hz", args.max_hz())))
        }
    }
}

fn print_summary(r: &SimulateReport<'_>) {
    if let Some(m) = &r.modal {
        println!(
            "modal model ({}): {} modes below {} Hz and {} dropper pseudo-modes, max {} droppers checked per step, {} slack outside the windows",
            m.source,
            m.modes - m.pseudo_modes,
            m.max_frequency_hz,
            m.pseudo_modes,
            m.counters.max_checked_droppers,
            m.slack_outside_window
        );
    }
    println!(
        "{}: {:.0} km/h, {} {}, dt {} s, {:.2} s simulated in {:.2} s (real-time factor {:.2}), {} steps, {} active-set iterations (max {} in a step)",
        r.run,
        r.speed_kmh,
        r.dofs,
        if r.modal.is_some() { "modes" } else { "DOFs" },
        r.time_step_s,
        r.simulated_s,
        r.wall_s,
        r.real_time_factor,
        r.counters.steps,
        r.counters.iterations,
        r.counters.max_iterations_in_step
    );
    let t = super::table::stats_table(r.pantographs);
    print!("{}", t.render());
    println!(
        "forces in N; section {:.0}-{:.0} m; {}",
        r.section_m.0, r.section_m.1, FILTER_NOTE
    );
    for p in r.pantographs {
        if let Some(c) = &p.control {
            println!(
                "pantograph {} is active: actuator force over the section mean {:.1} N, σ {:.1} N, \
                 max |u| {:.1} N (unfiltered); contact force held {:.1} N; command at its limit \
                 in {:.2} % of the steps",
                p.index + 1,
                c.mean_n,
                c.std_n,
                c.max_abs_n,
                c.reference_n,
                c.limited_pct
            );
        }
    }
}

fn write_outputs(run: &Run, out: &RunOutcome, dir: &Path) -> Result<()> {
    // A reused directory: an earlier run's figures of more pantographs, or its dropper forces
    // when this run records none, would pass for this run's.
    super::output::stale::remove_stale(
        dir,
        &[
            Family::numbered("contact_force_p", ".png"),
            Family::one("dropper_forces", ".csv"),
        ],
    )?;
    let h = &out.history;
    let fs = 1.0 / run.time_step_s;
    // Contact-force histories.
    let mut headers: Vec<String> = vec!["time_s".into()];
    let mut cols: Vec<Vec<f64>> = vec![h.time_s.clone()];
    for (p, ph) in h.pantographs.iter().enumerate() {
        let filtered =
            catenary::analysis::stats::lowpass_zero_phase(&ph.contact_force_n, fs, 20.0, 4)?;
        headers.extend([
            format!("p{}_x_m", p + 1),
            format!("p{}_contact_force_n", p + 1),
            format!("p{}_contact_force_20hz_n", p + 1),
            format!("p{}_head_displacement_m", p + 1),
        ]);
        cols.extend([
            ph.x_m.clone(),
            ph.contact_force_n.clone(),
            filtered,
            ph.head_displacement_m.clone(),
        ]);
        if !ph.control_force_n.is_empty() {
            headers.push(format!("p{}_control_force_n", p + 1));
            cols.push(ph.control_force_n.clone());
        }
    }
    let hr: Vec<&str> = headers.iter().map(|s| s.as_str()).collect();
    let cr: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
    write_columns(&dir.join("pantographs.csv"), &hr, &cr)?;
    // Support uplift.
    let mut headers: Vec<String> = vec!["time_s".into()];
    let mut cols: Vec<&[f64]> = vec![&h.time_s];
    for (k, x) in h.support_x_m.iter().enumerate() {
        headers.push(format!("uplift_m_at_{x:.1}m"));
        cols.push(&h.support_uplift_m[k]);
    }
    let hr: Vec<&str> = headers.iter().map(|s| s.as_str()).collect();
    write_columns(&dir.join("support_uplift.csv"), &hr, &cols)?;
    // Dropper forces (decimated).
    if !h.dropper_force_n.is_empty() {
        let mut headers: Vec<String> = vec!["time_s".into()];
        let mut cols: Vec<Vec<f64>> = vec![h.dropper_sample_time_s.clone()];
        for (d, x) in h.dropper_x_m.iter().enumerate() {
            headers.push(format!("dropper_force_n_at_{x:.2}m"));
            cols.push(h.dropper_force_n.iter().map(|row| row[d]).collect());
        }
        let hr: Vec<&str> = headers.iter().map(|s| s.as_str()).collect();
        let cr: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
        write_columns(&dir.join("dropper_forces.csv"), &hr, &cr)?;
    }
    // Plots: contact force over position, per pantograph.
    for (p, ph) in h.pantographs.iter().enumerate() {
        let filtered =
            catenary::analysis::stats::lowpass_zero_phase(&ph.contact_force_n, fs, 20.0, 4)?;
        let plot = LinePlot {
            title: format!("{}: pantograph {} contact force", run.name, p + 1),
            x_label: "position of the contact point [m]".into(),
            y_label: "contact force [N]".into(),
            series: vec![
                LineSeries {
                    label: "raw".into(),
                    points: ph
                        .x_m
                        .iter()
                        .copied()
                        .zip(ph.contact_force_n.iter().copied())
                        .collect(),
                    style: SeriesStyle::Line,
                    colour: 7,
                },
                LineSeries {
                    label: "0-20 Hz".into(),
                    points: ph
                        .x_m
                        .iter()
                        .copied()
                        .zip(filtered.iter().copied())
                        .collect(),
                    style: SeriesStyle::Line,
                    colour: 0,
                },
            ],
            vertical_markers: vec![],
            bands: vec![Band {
                x0: out.section_m.0,
                x1: out.section_m.1,
                label: "evaluation section".into(),
            }],
            x_range: None,
            y_range: None,
            legend: LegendPosition::default(),
        };
        plot.write_png(
            &dir.join(format!("contact_force_p{}.png", p + 1)),
            1400,
            600,
        )?;
    }
    // Uplift at the supports of the section.
    let mut series = Vec::new();
    for (k, x) in h.support_x_m.iter().enumerate() {
        if *x < out.section_m.0 - 1e-9 || *x > out.section_m.1 + 1e-9 {
            continue;
        }
        series.push(LineSeries {
            label: format!("support at {x:.0} m"),
            points: h
                .time_s
                .iter()
                .copied()
                .zip(h.support_uplift_m[k].iter().map(|u| u * 1e3))
                .collect(),
            style: SeriesStyle::Line,
            colour: series.len(),
        });
    }
    let plot = LinePlot {
        title: format!(
            "{}: contact-wire uplift at the supports of the section",
            run.name
        ),
        x_label: "time [s]".into(),
        y_label: "uplift [mm]".into(),
        series,
        vertical_markers: vec![],
        bands: vec![],
        x_range: None,
        y_range: None,
        legend: LegendPosition::default(),
    };
    plot.write_png(&dir.join("support_uplift.png"), 1400, 600)?;
    Ok(())
}
