//! `catenary wave <line.toml> --speed-kmh V`: the single-moving-force analysis of the
//! double-pantograph method (uplift field, the three stages at a support and a mid-span,
//! post-passage spectrum, `L_c`, `f_c` and the interval table).

use super::output::contour::ContourPlot;
use super::output::csv::write_columns;
use super::output::plot::{Band, LinePlot, LineSeries, Marker, MultiPanel};
use super::progress::fraction_bar;
use anyhow::{Context, Result};
use catenary::analysis::spectrum::amplitude_spectrum;
use catenary::display::Sig;
use catenary::method::intervals::{IntervalInputs, IntervalTable};
use catenary::method::passage::{CombinedPassage, PassageDiagnostic, PassageSettings, TimeSpan};
use catenary::method::wave::{
    DEFAULT_FORCE_N, WaveAnalysis, WaveError, WaveRecord, WaveSettings, analyse_record,
    run as run_wave,
};
use catenary::model::Line;
use catenary::spec::LineSpec;
use catenary::statics::prepare;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Default time step of the wave run \[s\] (the run default, converged for EN 50318).
pub const DEFAULT_TIME_STEP_S: f64 = 5e-4;

/// Arguments of `catenary wave`.
#[derive(clap::Args, Debug)]
pub struct WaveArgs {
    /// Line config (TOML).
    line: PathBuf,
    /// Speed of the force [km/h].
    #[arg(long)]
    speed_kmh: f64,
    /// Upward force [N].
    #[arg(long, default_value_t = DEFAULT_FORCE_N)]
    force_n: f64,
    /// Output directory.
    #[arg(long, default_value = "out/wave")]
    out: PathBuf,
    /// Machine-readable JSON report on stdout (instead of the tables).
    #[arg(long)]
    json: bool,
    /// Target element length [m] (default: the line config's); coarser is faster.
    #[arg(long)]
    element_length_m: Option<f64>,
    /// Time step [s]; larger is faster.
    #[arg(long, default_value_t = DEFAULT_TIME_STEP_S)]
    time_step_s: f64,
    /// Start position of the force [m] (default: the first support after the anchor).
    #[arg(long)]
    start_m: Option<f64>,
    /// Largest k of the interval table.
    #[arg(long, default_value_t = 4)]
    k_max: u32,
    /// Skip the modal analysis that reports the natural frequency nearest each f_c.
    #[arg(long)]
    no_modes: bool,
    /// Cut-off of the zero-phase smoothing of the uplift before differentiation [Hz]. A passing
    /// stage shorter than 1.5/cut-off is at the smoothing's resolution (reported); lower it
    /// for noisy (measured) records.
    #[arg(long, default_value_t = PassageSettings::default().lowpass_cutoff_hz)]
    lowpass_cutoff_hz: f64,
    /// Velocity reversals smaller than this fraction of the drop are walked through when the
    /// passing stage's ends are sought (0: the nearest extrema; for noisy records).
    #[arg(long, default_value_t = PassageSettings::default().drop_hysteresis_fraction)]
    drop_hysteresis: f64,
}

/// The natural frequency of the line nearest an f_c.
#[derive(Debug, Serialize)]
struct NearestMode {
    /// Mode number (1 = lowest).
    mode: usize,
    frequency_hz: f64,
    /// (f_mode − f_c) / f_c.
    relative_difference: f64,
}

/// Key values of one observation point (the report without the velocity history).
#[derive(Debug, Serialize)]
struct PointReport<'a> {
    name: &'a str,
    x_m: f64,
    pass_time_s: f64,
    l_c_m: f64,
    f_c_hz: f64,
    t_max_s: f64,
    t_min_s: f64,
    velocity_max_mps: f64,
    velocity_min_mps: f64,
    peak_uplift_m: f64,
    pre_passage: TimeSpan,
    passing: TimeSpan,
    post_passage: TimeSpan,
    spectrum_window: TimeSpan,
    diagnostics: &'a [PassageDiagnostic],
    /// Natural frequency nearest f_c (`None` with `--no-modes`).
    nearest_mode: Option<NearestMode>,
}

/// The JSON report of `catenary wave`.
#[derive(Debug, Serialize)]
struct WaveReport<'a> {
    line: &'a str,
    speed_kmh: f64,
    settings: &'a WaveSettings,
    element_length_m: f64,
    dofs: usize,
    steps: usize,
    wall_s: f64,
    max_slack_droppers: usize,
    passage_settings: &'a PassageSettings,
    points: Vec<PointReport<'a>>,
    combined: &'a CombinedPassage,
    interval_inputs: &'a IntervalInputs,
    intervals: &'a IntervalTable,
}

/// A setting the wave run refused, named as the option that gave it (`--speed-kmh`,
/// `--force-n`, `--time-step-s`, `--start-m`) with a readable value; other errors as what
/// stopped the run.
fn option_error(
    e: WaveError,
    args: &WaveArgs,
    settings: &WaveSettings,
    line: &Line,
) -> anyhow::Error {
    let WaveError::BadSetting {
        name,
        value,
        expected,
    } = &e
    else {
        return anyhow::Error::new(e).context("running the moving force");
    };
    let (option, value) = match *name {
        "speed_mps" => ("--speed-kmh", args.speed_kmh),
        "force_n" => ("--force-n", *value),
        "time_step_s" => ("--time-step-s", *value),
        "start_x_m" => {
            let [(_, support_m), _] = catenary::method::wave::observation_points(line);
            return anyhow::anyhow!(
                "--start-m {}: expected a position {expected} (the observation support is at {} \
                 m, the run ends at {} m)",
                Sig(*value),
                Sig(support_m),
                Sig(settings.end_x_m)
            );
        }
        _ => return anyhow::Error::new(e).context("running the moving force"),
    };
    anyhow::anyhow!("{option} {}: expected {expected}", Sig(value))
}

/// Runs the command.
pub fn run(args: &WaveArgs) -> Result<ExitCode> {
    let mut line = LineSpec::load(&args.line)?;
    if let Some(h) = args.element_length_m {
        super::checks::element_length_m("--element-length-m", h, &line)?;
        line = line.with_element_length(h);
    }
    if !(1..=catenary::method::intervals::MAX_K).contains(&args.k_max) {
        anyhow::bail!(
            "--k-max {}: expected 1 to {}",
            args.k_max,
            catenary::method::intervals::MAX_K
        );
    }
    // The speed is checked here, in the km/h of `--speed-kmh` (the library names m/s).
    let speed_mps = super::speed::checked_mps("--speed-kmh", args.speed_kmh)?;
    super::speed::below_wave_speed(
        "--speed-kmh",
        args.speed_kmh,
        line.contact.wave_speed_mps(),
        "the method needs waves ahead of the force",
    )?;
    let mut settings = WaveSettings::for_line(&line, speed_mps, args.force_n, args.time_step_s)?;
    if let Some(x) = args.start_m {
        settings.start_x_m = x;
    }
    super::overwrite::output_dir("--out", &args.out)?;
    let t0 = Instant::now();
    let prepared = prepare(&line)?;
    // The analysis settings are checked before the (long) run.
    let passage_settings = PassageSettings {
        lowpass_cutoff_hz: args.lowpass_cutoff_hz,
        drop_hysteresis_fraction: args.drop_hysteresis,
        ..PassageSettings::default()
    };
    passage_settings
        .validate()
        .context("--lowpass-cutoff-hz / --drop-hysteresis")?;
    // The uplift is recorded every step: the smoothing must stay below its Nyquist frequency.
    // (A time step out of range is refused by the run itself, naming --time-step-s.)
    let nyquist_hz = 0.5 / args.time_step_s;
    let step_ok =
        args.time_step_s > 0.0 && args.time_step_s <= catenary::spec::run::MAX_TIME_STEP_S;
    if step_ok && args.lowpass_cutoff_hz >= nyquist_hz {
        anyhow::bail!(
            "--lowpass-cutoff-hz {}: expected below the record's Nyquist frequency, {} Hz at \
             --time-step-s {}",
            Sig(args.lowpass_cutoff_hz),
            Sig(nyquist_hz),
            Sig(args.time_step_s)
        );
    }
    let bar = fraction_bar(&format!("wave {:.0} km/h", args.speed_kmh));
    let record = run_wave(&prepared.structure, &line, &settings, &mut |f| {
        bar.set_position((f * 1000.0) as u64)
    })
    .map_err(|e| option_error(e, args, &settings, &line))?;
    bar.finish_and_clear();
    let wall_s = t0.elapsed().as_secs_f64();
    let analysis = analyse_record(&record, &line, &passage_settings, args.k_max)?;
    // Natural frequencies up to twice the largest f_c: enough to bracket every f_c.
    let modes_hz = if args.no_modes {
        Vec::new()
    } else {
        let f_top = analysis
            .points
            .iter()
            .map(|p| p.report.f_c_hz)
            .fold(0.0_f64, f64::max);
        super::modes::frequencies_below(&prepared.structure, 2.0 * f_top + 1.0)?
    };
    write_outputs(&line, &record, &analysis, &args.out)?;
    let report = WaveReport {
        line: &line.name,
        speed_kmh: args.speed_kmh,
        settings: &settings,
        element_length_m: line.element_length_m,
        dofs: prepared.structure.dof_count(),
        steps: settings.steps(),
        wall_s,
        max_slack_droppers: record.max_slack_droppers,
        passage_settings: &passage_settings,
        points: analysis
            .points
            .iter()
            .map(|p| {
                let r = &p.report;
                PointReport {
                    name: p.name,
                    x_m: p.x_m,
                    pass_time_s: r.pass_time_s,
                    l_c_m: r.l_c_m,
                    f_c_hz: r.f_c_hz,
                    t_max_s: r.t_max_s,
                    t_min_s: r.t_min_s,
                    velocity_max_mps: r.velocity_max_mps,
                    velocity_min_mps: r.velocity_min_mps,
                    peak_uplift_m: r.peak_uplift_m,
                    pre_passage: r.pre_passage,
                    passing: r.passing,
                    post_passage: r.post_passage,
                    spectrum_window: r.spectrum_window,
                    diagnostics: &r.diagnostics,
                    nearest_mode: super::modes::nearest_frequency(&modes_hz, r.f_c_hz).map(
                        |(mode, f)| NearestMode {
                            mode,
                            frequency_hz: f,
                            relative_difference: (f - r.f_c_hz) / r.f_c_hz,
                        },
                    ),
                }
            })
            .collect(),
        combined: &analysis.combined,
        interval_inputs: &analysis.inputs,
        intervals: &analysis.table,
    };
    let json = serde_json::to_string_pretty(&report)?;
    std::fs::write(args.out.join("report.json"), &json).context("writing report.json")?;
    if args.json {
        println!("{json}");
    } else {
        print_summary(&report, &analysis);
        println!("outputs in {}", args.out.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(r: &WaveReport<'_>, a: &WaveAnalysis) {
    let s = r.settings;
    println!(
        "{}: {:.0} N at {} km/h from {:.0} m to {:.0} m, {} DOFs ({} m elements), dt {} s, \
         {} steps in {:.1} s, at most {} slack droppers",
        r.line,
        s.force_n,
        Sig(r.speed_kmh),
        s.start_x_m,
        s.end_x_m,
        r.dofs,
        Sig(r.element_length_m),
        Sig(s.time_step_s),
        r.steps,
        r.wall_s,
        r.max_slack_droppers
    );
    let mut t = super::table::Table::new(&[
        "point",
        "x [m]",
        "t_pass [s]",
        "t_max [s]",
        "t_min [s]",
        "L_c [m]",
        "f_c [Hz]",
        "nearest mode [Hz]",
        "notes",
    ]);
    for p in &r.points {
        t.row(vec![
            p.name.to_owned(),
            format!("{:.1}", p.x_m),
            format!("{:.3}", p.pass_time_s),
            format!("{:.3}", p.t_max_s),
            format!("{:.3}", p.t_min_s),
            format!("{:.2}", p.l_c_m),
            format!("{:.3}", p.f_c_hz),
            p.nearest_mode.as_ref().map_or("-".into(), |m| {
                format!(
                    "{:.3} (mode {}, {:+.1} %)",
                    m.frequency_hz,
                    m.mode,
                    100.0 * m.relative_difference
                )
            }),
            format!("{} diagnostic(s)", p.diagnostics.len()),
        ]);
    }
    let c = &a.combined;
    t.row(vec![
        "combined (median)".into(),
        String::new(),
        String::new(),
        String::new(),
        String::new(),
        format!("{:.2}", c.l_c_m.median),
        format!("{:.3}", c.f_c_hz.median),
        String::new(),
        format!("spread {:.2} m / {:.3} Hz", c.l_c_m.spread, c.f_c_hz.spread),
    ]);
    print!("{}", t.render());
    println!(
        "intervals (span {:.1} m, wave speed {:.1} m/s, v = {:.2} m/s; as method.md reads them, \
         L_c = {:.2} m at the support, f_c = {:.3} Hz at mid-span):",
        a.inputs.span_length_m,
        a.inputs.wave_speed_mps,
        a.inputs.speed_mps,
        a.inputs.l_c_m.unwrap_or(f64::NAN),
        a.inputs.f_c_hz.unwrap_or(f64::NAN)
    );
    print!("{}", super::table::interval_table(&a.table).render());
}

fn write_outputs(line: &Line, rec: &WaveRecord, a: &WaveAnalysis, dir: &Path) -> Result<()> {
    let s = &rec.settings;
    // Uplift field: one row per sampled time, one column per position.
    let headers: Vec<String> = std::iter::once("time_s".to_owned())
        .chain(rec.field_x_m.iter().map(|x| format!("uplift_m_at_{x}m")))
        .collect();
    let nx = rec.field_x_m.len();
    let mut columns: Vec<Vec<f64>> = vec![rec.field_time_s.clone()];
    for ix in 0..nx {
        columns.push(
            rec.field_uplift_m
                .iter()
                .skip(ix)
                .step_by(nx)
                .copied()
                .collect(),
        );
    }
    let hr: Vec<&str> = headers.iter().map(String::as_str).collect();
    let cr: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
    write_columns(&dir.join("uplift_field.csv"), &hr, &cr)?;
    let t_end = rec.field_time_s.last().copied().unwrap_or(0.0);
    let contour = ContourPlot {
        title: format!(
            "{}: uplift under {:.0} N moving at {:.0} km/h",
            line.name,
            s.force_n,
            s.speed_mps * 3.6
        ),
        x_label: "position [m]".into(),
        y_label: "time [s]".into(),
        x: rec.field_x_m.clone(),
        y: rec.field_time_s.clone(),
        z: rec.field_uplift_m.iter().map(|u| u * 1e3).collect(),
        colour_label: "uplift [mm]".into(),
        overlay_lines: vec![LineSeries::line(
            "force",
            vec![
                (s.start_x_m, 0.0),
                (s.start_x_m + s.speed_mps * t_end, t_end),
            ],
            7,
        )],
        ..ContourPlot::default()
    };
    contour.write_png(&dir.join("uplift_contour.png"), 1400, 900)?;

    // Observation points: uplift and velocity with the three stages.
    let mut headers = vec!["time_s".to_owned()];
    let mut columns: Vec<&[f64]> = vec![&rec.time_s];
    let mut spectra = Vec::new();
    for (p, pa) in rec.points.iter().zip(&a.points) {
        let key = p.name.replace('-', "");
        headers.push(format!("{key}_uplift_m"));
        headers.push(format!("{key}_velocity_mps"));
        columns.push(&p.uplift_m);
        columns.push(&pa.report.velocity_mps);
        let r = &pa.report;
        let stages = vec![
            Band {
                x0: r.pre_passage.start_s,
                x1: r.pre_passage.end_s,
                label: "pre-passage".into(),
            },
            Band {
                x0: r.passing.start_s,
                x1: r.passing.end_s,
                label: "passing".into(),
            },
            Band {
                x0: r.post_passage.start_s,
                x1: r.post_passage.end_s,
                label: "post-passage".into(),
            },
        ];
        let pass = vec![Marker {
            x: r.pass_time_s,
            label: "force at the point".into(),
            colour: 7,
            dashed: true,
        }];
        let uplift_mm: Vec<f64> = p.uplift_m.iter().map(|u| u * 1e3).collect();
        let figure = MultiPanel {
            title: format!(
                "{} at x = {:.1} m: L_c = {:.2} m, f_c = {:.3} Hz",
                p.name, p.x_m, r.l_c_m, r.f_c_hz
            ),
            panels: vec![
                LinePlot {
                    series: vec![LineSeries::from_xy("uplift", &rec.time_s, &uplift_mm, 0)],
                    bands: stages.clone(),
                    vertical_markers: pass.clone(),
                    ..LinePlot::new("", "time [s]", "uplift [mm]")
                },
                LinePlot {
                    series: vec![LineSeries::from_xy(
                        "uplift velocity (smoothed)",
                        &rec.time_s,
                        &r.velocity_mps,
                        1,
                    )],
                    bands: stages,
                    vertical_markers: pass,
                    ..LinePlot::new("", "time [s]", "uplift velocity [m/s]")
                },
            ],
            shared_x: true,
        };
        figure.write_png(&dir.join(format!("stages_{key}.png")), 1400, 900)?;
        // The same around the passage, where the passing stage (often a few hundredths of a
        // second) is visible: from 0.4 s before it to 0.6 s after.
        let zoom = (r.passing.start_s - 0.4, r.passing.end_s + 0.6);
        let mut close = figure;
        close.title = format!(
            "{} at x = {:.1} m, around the passage: passing stage {:.3} s, L_c = {:.2} m",
            p.name,
            p.x_m,
            r.passing.duration_s(),
            r.l_c_m
        );
        for panel in &mut close.panels {
            panel.x_range = Some(zoom);
        }
        close.write_png(&dir.join(format!("passage_{key}.png")), 1400, 900)?;
        // Spectrum of the post-passage velocity (the window that gave f_c).
        let i0 = ((r.spectrum_window.start_s - rec.time_s[0]) / r.dt_s).round() as usize;
        let i1 = ((r.spectrum_window.end_s - rec.time_s[0]) / r.dt_s).round() as usize;
        let window = &r.velocity_mps[i0.min(i1)..=i1.min(r.velocity_mps.len() - 1)];
        let spectrum = amplitude_spectrum(window, 1.0 / r.dt_s);
        spectra.push((p.name, r.f_c_hz, spectrum));
    }
    let hr: Vec<&str> = headers.iter().map(String::as_str).collect();
    write_columns(&dir.join("observation.csv"), &hr, &columns)?;
    let mut plot = LinePlot::new(
        format!(
            "{}: spectrum of the post-passage uplift velocity",
            line.name
        ),
        "frequency [Hz]",
        "amplitude [m/s]",
    );
    plot.x_range = Some((0.0, 20.0));
    for (k, (name, f_c_hz, sp)) in spectra.iter().enumerate() {
        let keep: Vec<(f64, f64)> = sp
            .frequency_hz
            .iter()
            .copied()
            .zip(sp.amplitude.iter().copied())
            .filter(|(f, _)| *f <= 20.0)
            .collect();
        plot.series.push(LineSeries::line(*name, keep, k));
        plot.vertical_markers.push(Marker {
            x: *f_c_hz,
            label: format!("f_c {name} = {f_c_hz:.3} Hz"),
            colour: k,
            dashed: true,
        });
        let (f, amp): (Vec<f64>, Vec<f64>) = sp
            .frequency_hz
            .iter()
            .zip(&sp.amplitude)
            .filter(|(f, _)| **f <= 50.0)
            .map(|(f, a)| (*f, *a))
            .unzip();
        let key = name.replace('-', "");
        write_columns(
            &dir.join(format!("spectrum_{key}.csv")),
            &["frequency_hz", "amplitude_mps"],
            &[&f, &amp],
        )?;
    }
    plot.write_png(&dir.join("spectrum.png"), 1400, 600)?;
    Ok(())
}
