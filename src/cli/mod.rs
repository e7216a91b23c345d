//! Command-line interface: argument parsing and dispatch. I/O happens here, at the edge.

mod damper;
mod emulate;
mod emulate_model;
mod emulate_report;
mod intervals;
mod links;
mod modes;
mod output;
mod progress;
mod reduce;
mod replay;
mod rig;
mod rt_check;
mod simulate;
mod static_cmd;
mod sweep;
mod sweep_merge;
mod sweep_output;
mod table;
mod validate;
mod validate_dynamic;
mod wave;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Pantograph–catenary simulator and HIL catenary emulator.
#[derive(Parser, Debug)]
#[command(name = "catenary", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Static shape finding and elasticity of a line.
    Static {
        /// Line config (TOML).
        line: PathBuf,
        /// Test force for the elasticity [N].
        #[arg(long, default_value_t = catenary::statics::DEFAULT_ELASTICITY_FORCE_N)]
        force_n: f64,
        /// Machine-readable JSON report on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Full nonlinear FEM run: JSON report, CSV histories, PNG plots.
    Simulate {
        /// Run config (TOML).
        run: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "out/simulate")]
        out: PathBuf,
        #[command(flatten)]
        model: simulate::ModelArgs,
    },
    /// Reduced modal model of a line: writes the model file `simulate --model modal` loads.
    Reduce {
        /// Line config (TOML).
        line: PathBuf,
        /// Cut-off frequency: every mode below it is kept [Hz].
        #[arg(long, default_value_t = catenary::modal::DEFAULT_MAX_FREQUENCY_HZ)]
        max_hz: f64,
        /// Mesh element length override [m] (match the run's `simulation.element_length_m`).
        #[arg(long)]
        element_length_m: Option<f64>,
        /// Output file.
        #[arg(short, long)]
        out: PathBuf,
    },
    /// Natural frequencies and mode shapes of a line (sparse eigensolver).
    Modes(modes::ModesArgs),
    /// Single moving force (double-pantograph method): uplift field, L_c, f_c, intervals.
    Wave(wave::WaveArgs),
    /// Optimal and bad pantograph intervals of the three formulas.
    Intervals(intervals::IntervalsArgs),
    /// EN 50318 statistics of every pantograph versus spacing (and speed), in parallel.
    Sweep(sweep::SweepArgs),
    /// Merge the shard files of a sweep into the whole sweep's table.
    SweepMerge(sweep_merge::SweepMergeArgs),
    /// The run with a vertical damper at every steady arm, for each value of a range.
    DamperStudy(damper::DamperArgs),
    /// HIL emulation: the modal catenary in a fixed-rate loop against a rig (default: the
    /// simulated rig over loopback, EN 50318 line, 2 kHz); the main job.
    Emulate(emulate::EmulateArgs),
    /// The simulated rig(s) of an emulation config as their own process, the peer of
    /// `catenary emulate --link …` in another process.
    Rig(rig::RigArgs),
    /// Re-runs the emulator on a recording's inputs; checks the outputs are bit-identical.
    Replay {
        /// MCAP file written by `catenary emulate --record`.
        file: PathBuf,
        /// Machine-readable JSON summary on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Real-time readiness of this machine (preemption, SCHED_FIFO, memlock, isolated CPUs,
    /// clocksource, RT throttling…) with advice.
    RtCheck {
        /// Machine-readable JSON report on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Validation against a standard.
    Validate {
        #[command(subcommand)]
        target: ValidateTarget,
    },
}

#[derive(Subcommand, Debug)]
enum ValidateTarget {
    /// EN 50318:2018 reference model (built-in configs).
    En50318 {
        /// Only the static checks (pre-sag and elasticity).
        #[arg(long = "static")]
        static_only: bool,
        /// Machine-readable JSON report on stdout.
        #[arg(long)]
        json: bool,
    },
}

/// Runs the program; the exit code is non-zero on failure or on a failed validation.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Static {
            line,
            force_n,
            json,
        }) => static_cmd::run(&line, force_n, json),
        Some(Command::Simulate { run, out, model }) => simulate::run(&run, &out, &model),
        Some(Command::Modes(args)) => modes::run(&args),
        Some(Command::Wave(args)) => wave::run(&args),
        Some(Command::Intervals(args)) => intervals::run(&args),
        Some(Command::Sweep(args)) => sweep::run(&args),
        Some(Command::SweepMerge(args)) => sweep_merge::run(&args),
        Some(Command::DamperStudy(args)) => damper::run(&args),
        Some(Command::Reduce {
            line,
            max_hz,
            element_length_m,
            out,
        }) => reduce::run(&line, max_hz, element_length_m, &out),
        Some(Command::Validate {
            target: ValidateTarget::En50318 { static_only, json },
        }) => validate::run(static_only, json),
        Some(Command::RtCheck { json }) => rt_check::run(json),
        Some(Command::Emulate(args)) => emulate::run(&args),
        Some(Command::Rig(args)) => rig::run(&args),
        Some(Command::Replay { file, json }) => replay::run(&file, json),
        None => emulate::run(&emulate::EmulateArgs {
            link: "loopback".into(),
            connect_timeout_s: emulate::DEFAULT_CONNECT_TIMEOUT_S,
            ..Default::default()
        }),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
