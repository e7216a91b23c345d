//! `catenary sweep <run.toml> --spacing-m A:B:STEP [--speed-kmh LIST] [--shard i/n]`: the EN
//! 50318 statistics of every pantograph versus the spacing of the second pantograph (and the
//! speed), in parallel over the cases on all cores.

use super::progress::count_bar;
use super::simulate::{ModelArgs, ModelKind, load_or_reduce, override_time_step};
use super::sweep_output::{shard_file_name, summary_table, write_result};
use anyhow::{Context, Result};
use catenary::fem::Structure;
use catenary::method::intervals::IntervalInputs;
use catenary::method::passage::PassageSettings;
use catenary::method::sweep::{
    Shard, SpacingRange, SpeedIntervals, SweepCase, SweepModel, SweepPlan, SweepResult, SweepRow,
    evaluate, evaluate_modal,
};
use catenary::method::wave::{WaveSettings, analyse_record, run as run_wave};
use catenary::modal::ReducedModel;
use catenary::model::kmh_to_mps;
use catenary::spec::{Run, RunSpec};
use catenary::statics::prepare;
use rayon::prelude::*;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `catenary sweep`.
#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// Run config (TOML): line, pantographs (at least two), section, time step.
    run: PathBuf,
    /// Spacings of the second pantograph behind the leading one, START:END:STEP [m].
    #[arg(long)]
    spacing_m: SpacingRange,
    /// Speeds [km/h], comma-separated (default: the run's speed).
    #[arg(long, value_delimiter = ',')]
    speed_kmh: Vec<f64>,
    /// Output directory.
    #[arg(long, default_value = "out/sweep")]
    out: PathBuf,
    /// Run only the i-th of n disjoint subsets of the cases and write a shard file
    /// (merge the shards with `catenary sweep-merge`).
    #[arg(long)]
    shard: Option<Shard>,
    /// f_c [Hz] for the Xu–Song–Liu overlay (one speed), instead of a wave run.
    #[arg(long, requires = "l_c_m")]
    f_c_hz: Option<f64>,
    /// L_c [m] for the Xu–Song–Liu overlay, with --f-c-hz.
    #[arg(long, requires = "f_c_hz")]
    l_c_m: Option<f64>,
    /// Skip the moving-force run per speed that gives f_c and L_c (no Xu–Song–Liu overlay).
    #[arg(long, conflicts_with = "f_c_hz")]
    no_wave: bool,
    /// The model of the cases (the wave runs use the full FEM either way).
    #[command(flatten)]
    model: ModelArgs,
    /// Time step of every case instead of the run's `simulation.time_step_s` [s] (the modal
    /// model holds its statistics within 1 % at 1 ms; docs/validation.md).
    #[arg(long)]
    time_step_s: Option<f64>,
}

/// A unit of parallel work.
enum Job {
    /// The moving-force run of one speed (for the Xu–Song–Liu overlay).
    Wave(f64),
    /// One case of the sweep.
    Case(SweepCase),
}

/// What a job gives back.
enum Outcome {
    Wave(SpeedIntervals),
    Case(Vec<SweepRow>),
}

/// Runs the command.
pub fn run(args: &SweepArgs) -> Result<ExitCode> {
    args.model.check()?;
    let mut base = RunSpec::load(&args.run)?;
    override_time_step(&mut base, args.time_step_s)?;
    let speeds_mps = (!args.speed_kmh.is_empty())
        .then(|| args.speed_kmh.iter().copied().map(kmh_to_mps).collect());
    let mut plan = SweepPlan::new(&base, speeds_mps, &args.spacing_m)?;
    if args.speed_kmh.is_empty() {
        if let Some(w) = base.wave_speed_warning() {
            eprintln!("warning: {}: {w}", args.run.display());
        }
    } else {
        let wave_speed_mps = base.line.contact.wave_speed_mps();
        for (&kmh, &v) in args.speed_kmh.iter().zip(&plan.speeds_mps) {
            if let Some(w) = catenary::spec::run::wave_speed_warning(v, wave_speed_mps) {
                eprintln!("warning: --speed-kmh {kmh}: {w}");
            }
        }
    }
    super::overwrite::output_dir("--out", &args.out)?;
    let modal = match args.model.model {
        ModelKind::Full => None,
        ModelKind::Modal => {
            let (m, source) = load_or_reduce(&base, &args.model)?;
            eprintln!(
                "modal model ({source}): {} modes below {} Hz and {} dropper pseudo-modes",
                m.eigenmode_count(),
                m.max_frequency_hz,
                m.pseudo_mode_count
            );
            plan.model = SweepModel::Modal {
                max_hz: m.max_frequency_hz,
                pseudo_modes: m.pseudo_mode_count,
                eigenmodes: m.eigenmode_count(),
            };
            Some(m)
        }
    };
    let cases = plan.cases();
    // A case the run cannot make is the range's fault: name the options, then what the run
    // file's check found (its key holds the sweep's value, not the file's).
    for case in &cases {
        if let Err(e) = case.apply(&base).check_geometry(&args.run) {
            anyhow::bail!(
                "--spacing-m / --speed-kmh: {} is not a valid run of {}: `{}` {}",
                case_label(case),
                args.run.display(),
                e.key,
                e.message
            );
        }
    }
    if let Some((f_c_hz, l_c_m)) = args.f_c_hz.zip(args.l_c_m) {
        anyhow::ensure!(
            f_c_hz.is_finite() && f_c_hz > 0.0,
            "--f-c-hz {f_c_hz}: expected a frequency > 0 Hz"
        );
        anyhow::ensure!(
            l_c_m.is_finite() && l_c_m >= 0.0,
            "--l-c-m {l_c_m}: expected a length >= 0 m"
        );
    }
    if args.f_c_hz.is_some() {
        anyhow::ensure!(
            plan.speeds_mps.len() == 1,
            "--f-c-hz and --l-c-m hold for one speed; give one --speed-kmh or let the sweep \
             run the wave analysis per speed"
        );
    }
    let selected: Vec<SweepCase> = match args.shard {
        Some(s) => s
            .select(cases.len())
            .into_iter()
            .map(|i| cases[i])
            .collect(),
        None => cases.clone(),
    };
    // The wave runs feed the plots, which only the whole sweep or the merge of shards draws:
    // shard 1 carries them, the other shards skip them.
    let waves = !args.no_wave && args.f_c_hz.is_none() && args.shard.is_none_or(|s| s.index == 1);
    let mut jobs: Vec<Job> = Vec::new();
    if waves {
        jobs.extend(plan.speeds_mps.iter().map(|&v| Job::Wave(v)));
    }
    jobs.extend(selected.iter().copied().map(Job::Case));

    let t0 = Instant::now();
    let prepared = prepare(&base.line)?;
    let structure = &prepared.structure;
    let what = args
        .shard
        .map_or_else(|| "sweep".to_owned(), |s| format!("sweep shard {s}"));
    eprintln!(
        "{what}: {} of {} cases{} on {} threads, {}",
        selected.len(),
        cases.len(),
        if waves { " + a wave run per speed" } else { "" },
        rayon::current_num_threads(),
        match &modal {
            None => format!("full FEM, {} DOFs", structure.dof_count()),
            Some(m) => format!("modal model, {} modes", m.mode_count()),
        }
    );
    let bar = count_bar(jobs.len() as u64, &what);
    let outcomes: Vec<Outcome> = jobs
        .par_iter()
        .map(|job| {
            let out = run_job(&base, structure, modal.as_ref(), job);
            bar.inc(1);
            out
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    let wall_s = t0.elapsed().as_secs_f64();

    let mut intervals = Vec::new();
    let mut rows = Vec::new();
    for o in outcomes {
        match o {
            Outcome::Wave(w) => intervals.push(w),
            Outcome::Case(r) => rows.extend(r),
        }
    }
    if let Some((f_c_hz, l_c_m)) = args.f_c_hz.zip(args.l_c_m) {
        let speed_mps = plan.speeds_mps[0];
        intervals.push(SpeedIntervals {
            speed_mps,
            inputs: line_inputs(&base, speed_mps)?.with_passage(f_c_hz, l_c_m),
        });
    } else if !waves && args.shard.is_none_or(|s| s.index == 1) {
        for &speed_mps in &plan.speeds_mps {
            intervals.push(SpeedIntervals {
                speed_mps,
                inputs: line_inputs(&base, speed_mps)?,
            });
        }
    }
    let result = SweepResult::new(plan, args.shard, intervals, rows);
    match args.shard {
        Some(s) => {
            let path = args.out.join(shard_file_name(s));
            let json = serde_json::to_string_pretty(&result)?;
            std::fs::write(&path, json).with_context(|| format!("writing {}", path.display()))?;
            println!(
                "shard {s}: {} cases in {wall_s:.1} s, written to {}",
                selected.len(),
                path.display()
            );
        }
        None => {
            write_result(&result, &args.out.join("sweep.csv"), Some(&args.out))?;
            print!("{}", summary_table(&result).render());
            println!(
                "{} cases in {wall_s:.1} s on {} threads; outputs in {}",
                selected.len(),
                rayon::current_num_threads(),
                args.out.display()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn run_job(
    base: &Run,
    structure: &Structure,
    modal: Option<&ReducedModel>,
    job: &Job,
) -> Result<Outcome> {
    match job {
        Job::Case(case) => match modal {
            None => evaluate(base, structure, case).map_err(anyhow::Error::from),
            Some(m) => evaluate_modal(base, m, case).map_err(anyhow::Error::from),
        }
        .map(Outcome::Case)
        .with_context(|| case_label(case)),
        Job::Wave(speed_mps) => Ok(Outcome::Wave(wave_intervals(base, structure, *speed_mps)?)),
    }
}

/// How errors name a case: its index, speed and spacing.
fn case_label(case: &SweepCase) -> String {
    format!(
        "case {} ({:.0} km/h, spacing {} m)",
        case.index,
        case.speed_mps * 3.6,
        case.spacing_m
    )
}

/// The interval inputs at `speed_mps`, with `f_c` and `L_c` from a moving-force run on the
/// run's line, mesh and time step; without them (and a warning) when the analysis fails.
fn wave_intervals(base: &Run, structure: &Structure, speed_mps: f64) -> Result<SpeedIntervals> {
    let inputs = line_inputs(base, speed_mps)?;
    let analysed = WaveSettings::for_line(
        &base.line,
        speed_mps,
        catenary::method::wave::DEFAULT_FORCE_N,
        base.time_step_s,
    )
    .and_then(|settings| run_wave(structure, &base.line, &settings, &mut |_| {}))
    .and_then(|record| analyse_record(&record, &base.line, &PassageSettings::default(), 1));
    let inputs = match analysed {
        Ok(a) => a.inputs,
        Err(e) => {
            eprintln!(
                "warning: wave analysis at {:.0} km/h failed ({e}); no Xu-Song-Liu overlay",
                speed_mps * 3.6
            );
            inputs
        }
    };
    Ok(SpeedIntervals { speed_mps, inputs })
}

fn line_inputs(base: &Run, speed_mps: f64) -> Result<IntervalInputs> {
    Ok(IntervalInputs::from_line(&base.line, speed_mps)?)
}
