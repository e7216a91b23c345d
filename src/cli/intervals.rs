//! `catenary intervals`: the optimal and bad intervals of the three formulas for k = 1…K.
//!
//! The span length and the contact-wire wave speed `C = √(T/ρ)` come from a line config, or
//! from `--span-m` and `--wave-speed-mps` (or `--tension-n` with `--line-density-kg-per-m`).
//! Xu–Song–Liu needs `--f-c-hz` and `--l-c-m` (from `catenary wave`). Without a wave speed only
//! Xu–Song–Liu is listed.

use anyhow::{Result, bail};
use catenary::display::Sig;
use catenary::method::intervals::IntervalError;
use catenary::method::intervals::{Formula, IntervalInputs, IntervalTable};
use catenary::spec::LineSpec;
use catenary::spec::plausible::{self, Plausible};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `catenary intervals`.
#[derive(clap::Args, Debug)]
pub struct IntervalsArgs {
    /// Line config (TOML): span length and contact-wire wave speed.
    line: Option<PathBuf>,
    /// Train speed [km/h].
    #[arg(long)]
    speed_kmh: f64,
    /// Dominant post-passage frequency f_c [Hz] (Xu–Song–Liu).
    #[arg(long, requires = "l_c_m")]
    f_c_hz: Option<f64>,
    /// Passing-stage length L_c [m] (Xu–Song–Liu).
    #[arg(long, requires = "f_c_hz")]
    l_c_m: Option<f64>,
    /// Span length [m] (instead of, or overriding, the line's first span).
    #[arg(long)]
    span_m: Option<f64>,
    /// Contact-wire wave speed [m/s] (instead of the line's).
    #[arg(long, conflicts_with_all = ["tension_n", "line_density_kg_per_m"])]
    wave_speed_mps: Option<f64>,
    /// Contact-wire tension [N], with --line-density-kg-per-m (instead of the line's).
    #[arg(long, requires = "line_density_kg_per_m")]
    tension_n: Option<f64>,
    /// Contact-wire line density [kg/m], with --tension-n.
    #[arg(long, requires = "tension_n")]
    line_density_kg_per_m: Option<f64>,
    /// Zhang et al.'s correction factor α for the catenary type.
    #[arg(long, default_value_t = 1.0)]
    zhang_alpha: f64,
    /// Largest k.
    #[arg(long, default_value_t = 4)]
    k_max: u32,
    /// Machine-readable JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// The JSON output.
#[derive(Debug, Serialize)]
struct IntervalsReport<'a> {
    inputs: &'a IntervalInputs,
    formulas: Vec<FormulaNote>,
    table: &'a IntervalTable,
}

#[derive(Debug, Serialize)]
struct FormulaNote {
    formula: Formula,
    name: &'static str,
    expression: &'static str,
    citation: &'static str,
}

/// An input the calculator refused, named as the option (or line value) it came from, in the
/// units the user gave; other errors as they are.
fn option_error(e: IntervalError, args: &IntervalsArgs) -> anyhow::Error {
    let source = match &e {
        IntervalError::NotPositive { name, value } => {
            let option = match *name {
                "speed_mps" => {
                    return anyhow::anyhow!(
                        "--speed-kmh {}: expected a speed above 0 km/h",
                        Sig(args.speed_kmh)
                    );
                }
                "span_length_m" if args.span_m.is_some() => "--span-m".to_owned(),
                "span_length_m" => "the line's first span (span_lengths_m[0], in m)".to_owned(),
                "wave_speed_mps" if args.wave_speed_mps.is_some() => "--wave-speed-mps".to_owned(),
                "wave_speed_mps" if args.tension_n.is_some() => {
                    "the wave speed of --tension-n and --line-density-kg-per-m (in m/s)".to_owned()
                }
                "wave_speed_mps" => "the line's contact-wire wave speed (in m/s)".to_owned(),
                "zhang_alpha" => "--zhang-alpha".to_owned(),
                "f_c_hz" => "--f-c-hz".to_owned(),
                "l_c_m" => "--l-c-m".to_owned(),
                _ => return e.into(),
            };
            format!("{option} {}: expected a finite value above 0", Sig(*value))
        }
        IntervalError::InvalidK { k, max } => format!("--k-max {k}: expected 1 to {max}"),
        _ => return e.into(),
    };
    anyhow::anyhow!(source)
}

/// A contact wire's transverse wave speed √(T/ρ): 20 m/s would be a nearly slack wire, 1 km/s
/// would need ten times the tension of any line built.
const WAVE_SPEED_MPS: Plausible = Plausible {
    what: "a wave speed",
    min: 20.0,
    max: 1000.0,
    unit: "m/s",
};

/// A post-passage frequency f_c: the lowest span modes of built lines are near 1 Hz, the
/// droppers' local modes some tens of Hz.
const POST_PASSAGE_HZ: Plausible = Plausible {
    what: "a post-passage frequency",
    min: 0.01,
    max: 1000.0,
    unit: "Hz",
};

/// A passing length L_c: centimetres to kilometres covers every measured one by far.
const PASSING_LENGTH_M: Plausible = Plausible {
    what: "a passing length",
    min: 0.01,
    max: 10_000.0,
    unit: "m",
};

/// The given numbers within plausible ranges (a 300-digit interval is a typo's result, not a
/// design value).
fn check_given(args: &IntervalsArgs) -> Result<()> {
    use super::checks::plausible as check;
    let given = [
        ("--span-m", args.span_m, &plausible::SPAN_LENGTH_M),
        ("--wave-speed-mps", args.wave_speed_mps, &WAVE_SPEED_MPS),
        ("--tension-n", args.tension_n, &plausible::WIRE_TENSION_N),
        (
            "--line-density-kg-per-m",
            args.line_density_kg_per_m,
            &plausible::WIRE_LINE_DENSITY_KG_PER_M,
        ),
        ("--f-c-hz", args.f_c_hz, &POST_PASSAGE_HZ),
        ("--l-c-m", args.l_c_m, &PASSING_LENGTH_M),
    ];
    for (option, value, range) in given {
        if let Some(v) = value {
            check(option, v, range)?;
        }
    }
    Ok(())
}

/// Runs the command.
pub fn run(args: &IntervalsArgs) -> Result<ExitCode> {
    let speed_mps = super::speed::checked_mps("--speed-kmh", args.speed_kmh)?;
    check_given(args)?;
    let line = args.line.as_deref().map(LineSpec::load).transpose()?;
    let span_length_m = args.span_m.or_else(|| {
        line.as_ref()
            .and_then(|l| l.span_lengths_m.first().copied())
    });
    let wave_speed_mps = match (
        args.wave_speed_mps,
        args.tension_n,
        args.line_density_kg_per_m,
    ) {
        (Some(c), _, _) => Some(c),
        (None, Some(t), Some(rho)) => Some((t / rho).sqrt()),
        _ => line.as_ref().map(|l| l.contact.wave_speed_mps()),
    };
    let passage = args.f_c_hz.zip(args.l_c_m);
    let formulas: Vec<Formula> = match (span_length_m, wave_speed_mps, passage) {
        (Some(_), Some(_), Some(_)) => Formula::ALL.to_vec(),
        (Some(_), Some(_), None) => vec![Formula::Zhang, Formula::Liu],
        (_, _, Some(_)) => vec![Formula::XuSongLiu],
        (None, _, None) => bail!(
            "no span length: give a line config or --span-m (or --f-c-hz and --l-c-m for \
             Xu-Song-Liu only)"
        ),
        (Some(_), None, None) => bail!(
            "no wave speed: give a line config, --wave-speed-mps, or --tension-n with \
             --line-density-kg-per-m (or --f-c-hz and --l-c-m for Xu-Song-Liu only)"
        ),
    };
    if let (true, Some(c)) = (formulas.contains(&Formula::Liu), wave_speed_mps) {
        if c.is_finite() && c > 0.0 {
            super::speed::below_wave_speed(
                "--speed-kmh",
                args.speed_kmh,
                c,
                "Liu et al. 2016 needs the train slower than the waves (its intervals are not \
                 positive otherwise)",
            )?;
        }
    }
    // Xu–Song–Liu alone does not use L or C; NaN marks them unknown in the JSON.
    let mut inputs = IntervalInputs::new(
        span_length_m.unwrap_or(f64::NAN),
        speed_mps,
        wave_speed_mps.unwrap_or(f64::NAN),
    )
    .with_zhang_alpha(args.zhang_alpha);
    if let Some((f_c_hz, l_c_m)) = passage {
        inputs = inputs.with_passage(f_c_hz, l_c_m);
    }
    let table = IntervalTable::for_formulas(&inputs, &formulas, args.k_max)
        .map_err(|e| option_error(e, args))?;
    if args.json {
        let report = IntervalsReport {
            inputs: &inputs,
            formulas: formulas
                .iter()
                .map(|&f| FormulaNote {
                    formula: f,
                    name: f.name(),
                    expression: f.expression(),
                    citation: f.citation(),
                })
                .collect(),
            table: &table,
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(ExitCode::SUCCESS);
    }
    let known = |v: f64, unit: &str| {
        if v.is_finite() {
            format!("{v:.2} {unit}")
        } else {
            "not given".to_owned()
        }
    };
    println!(
        "speed {} km/h ({:.2} m/s), span {}, wave speed {}, alpha {}",
        Sig(args.speed_kmh),
        speed_mps,
        known(inputs.span_length_m, "m"),
        known(inputs.wave_speed_mps, "m/s"),
        Sig(inputs.zhang_alpha)
    );
    if let Some((f, l)) = passage {
        println!("f_c {} Hz, L_c {} m", Sig(f), Sig(l));
    }
    for f in &formulas {
        println!("  {}: {}", f.name(), f.expression());
    }
    print!("{}", super::table::interval_table(&table).render());
    Ok(ExitCode::SUCCESS)
}
