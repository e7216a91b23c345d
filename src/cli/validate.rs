//! `catenary validate en50318`: the static targets (and, without `--static`, the dynamic
//! reference cases).

use super::table::Table;
use anyhow::{Result, bail};
use catenary::reference::en50318 as en;
use catenary::statics::analyse;
use serde::Serialize;
use std::process::ExitCode;

/// One compared value.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// What is compared.
    pub quantity: String,
    /// Where.
    pub point: String,
    /// Our value.
    pub value: f64,
    /// Target value.
    pub target: f64,
    /// value − target.
    pub error: f64,
    /// Relative error (NaN where the target is 0).
    pub error_rel: f64,
    /// Allowed |error|.
    pub tolerance: f64,
    /// Unit of value, target, error and tolerance.
    pub unit: String,
    /// Verdict.
    pub pass: bool,
}

/// The static part of the validation.
pub fn static_checks() -> Result<(Vec<Check>, catenary::statics::StaticReport)> {
    let line = en::line()?;
    let report = analyse(&line, 200.0)?;
    if report.points.len() != en::STATIC_POINTS.len() {
        bail!(
            "the reference span has {} evaluation points, expected {}",
            report.points.len(),
            en::STATIC_POINTS.len()
        );
    }
    let mut checks = Vec::new();
    for (i, p) in report.points.iter().enumerate() {
        let value = p.presag_m * 1e3;
        let target = en::PRESAG_MM[i];
        let tol = (en::PRESAG_TOLERANCE_REL * target.abs()).max(en::PRESAG_TOLERANCE_MM);
        checks.push(check("pre-sag", &p.label, value, target, tol, "mm"));
    }
    for (i, p) in report.points.iter().enumerate() {
        let value = p.elasticity_m_per_n * 1e3;
        let target = en::ELASTICITY_MM_PER_N[i];
        checks.push(check(
            "elasticity",
            &p.label,
            value,
            target,
            en::ELASTICITY_TOLERANCE_REL * target,
            "mm/N",
        ));
    }
    Ok((checks, report))
}

impl Check {
    /// A check that `value` lies inside `range` (target = its centre, tolerance = half width).
    pub fn range(quantity: &str, point: &str, value: f64, range: (f64, f64), unit: &str) -> Check {
        let target = 0.5 * (range.0 + range.1);
        let tol = 0.5 * (range.1 - range.0);
        check(quantity, point, value, target, tol, unit)
    }
}

fn check(
    quantity: &str,
    point: &str,
    value: f64,
    target: f64,
    tolerance: f64,
    unit: &str,
) -> Check {
    let error = value - target;
    Check {
        quantity: quantity.into(),
        point: point.into(),
        value,
        target,
        error,
        error_rel: if target != 0.0 {
            error / target
        } else {
            f64::NAN
        },
        tolerance,
        unit: unit.into(),
        pass: error.abs() <= tolerance,
    }
}

/// Renders checks as a table.
pub fn render_checks(title: &str, checks: &[Check]) -> String {
    let mut t = Table::new(&[
        "quantity",
        "point",
        "value",
        "target",
        "error",
        "error [%]",
        "tolerance",
        "verdict",
    ]);
    for c in checks {
        t.row(vec![
            c.quantity.clone(),
            c.point.clone(),
            format!("{:.4} {}", c.value, c.unit),
            format!("{:.4}", c.target),
            format!("{:+.4}", c.error),
            if c.error_rel.is_finite() {
                format!("{:+.2}", 100.0 * c.error_rel)
            } else {
                "-".into()
            },
            format!("{:.4}", c.tolerance),
            if c.pass { "pass".into() } else { "FAIL".into() },
        ]);
    }
    format!("{title}\n{}", t.render())
}

#[derive(Serialize)]
struct FullJson<'a> {
    statics: StaticJson<'a>,
    /// The model the dynamic cases ran on.
    model: String,
    cases: Vec<super::validate_dynamic::CaseResult>,
    double_pantograph_checks: usize,
    double_pantograph_failures: usize,
    /// What the verdicts depend on besides the model ([`SECTION_NOTE`]).
    section_note: &'static str,
    pass: bool,
}

#[derive(Serialize)]
struct StaticJson<'a> {
    checks: &'a [Check],
    pass: bool,
    max_presag_error_mm: f64,
    max_elasticity_error_percent: f64,
    dropper_lengths_m: Vec<f64>,
    nominal_dropper_lengths_m: [f64; 9],
}

/// What the verdicts of the double cases depend on besides the model (printed with them).
pub const SECTION_NOTE: &str = "the evaluation section (supports 7-15, 130 m after the leading pantograph's start) is our choice, the standard's was not found; the double cases' sigma moves by up to 11 % when the section starts later (10-16 of the 24 values then in range), and a 16-span section gives values up to 9 % higher (docs/validation.md, \"The lead-in\")";

/// Runs the validation; exit code 1 if any check fails.
pub fn run(static_only: bool, json: bool, model: &super::simulate::ModelArgs) -> Result<ExitCode> {
    model.check()?;
    if static_only && model.model == super::simulate::ModelKind::Modal {
        anyhow::bail!("--model modal: applies to the dynamic cases, which --static leaves out");
    }
    let (checks, report) = static_checks()?;
    let pass = checks.iter().all(|c| c.pass);
    let max_presag = checks
        .iter()
        .filter(|c| c.quantity == "pre-sag")
        .map(|c| c.error.abs())
        .fold(0.0, f64::max);
    let max_el = checks
        .iter()
        .filter(|c| c.quantity == "elasticity")
        .map(|c| c.error_rel.abs() * 100.0)
        .fold(0.0, f64::max);
    let lengths: Vec<f64> = report.droppers.iter().map(|d| d.length_m).collect();
    let statics = StaticJson {
        checks: &checks,
        pass,
        max_presag_error_mm: max_presag,
        max_elasticity_error_percent: max_el,
        dropper_lengths_m: lengths.clone(),
        nominal_dropper_lengths_m: en::NOMINAL_DROPPER_LENGTHS_M,
    };
    if !static_only {
        if !json {
            eprintln!("running the four EN 50318 reference cases (in parallel) ...");
        }
        let reduced = match model.model {
            super::simulate::ModelKind::Full => None,
            super::simulate::ModelKind::Modal => {
                let run = en::case(en::CASES[0].0)?;
                Some(super::simulate::load_or_reduce(&run, model)?)
            }
        };
        let model_name = match &reduced {
            None => "full FEM".to_string(),
            Some((m, source)) => format!(
                "modal: {} modes below {} Hz and {} dropper pseudo-modes ({source})",
                m.eigenmode_count(),
                m.max_frequency_hz,
                m.pseudo_mode_count
            ),
        };
        let cases = super::validate_dynamic::run_cases(reduced.as_ref().map(|(m, _)| m))?;
        let n: usize = cases.iter().map(|c| c.checks.len()).sum();
        let failed: usize = cases
            .iter()
            .map(|c| c.checks.iter().filter(|k| !k.pass).count())
            .sum();
        let all = pass && failed == 0;
        if json {
            let j = FullJson {
                statics,
                model: model_name,
                cases,
                double_pantograph_checks: n,
                double_pantograph_failures: failed,
                section_note: SECTION_NOTE,
                pass: all,
            };
            println!("{}", serde_json::to_string_pretty(&j)?);
        } else {
            print!(
                "{}",
                render_statics(&checks, &lengths, max_presag, max_el, pass)
            );
            println!("\ndynamic cases on the {model_name}");
            for c in &cases {
                print!("{}", super::validate_dynamic::render(c));
            }
            println!(
                "\ndouble-pantograph values inside their ranges: {}/{}",
                n - failed,
                n
            );
            println!("note: {SECTION_NOTE}");
            println!(
                "EN 50318:2018 validation: {}",
                if all { "PASS" } else { "FAIL" }
            );
        }
        return Ok(if all {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(1)
        });
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&statics)?);
    } else {
        print!(
            "{}",
            render_statics(&checks, &lengths, max_presag, max_el, pass)
        );
    }
    Ok(if pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The static checks, the worst errors, the dropper lengths against nominal and the verdict.
fn render_statics(
    checks: &[Check],
    lengths: &[f64],
    max_presag_mm: f64,
    max_elasticity_percent: f64,
    pass: bool,
) -> String {
    let mut out = render_checks(
        "EN 50318:2018 statics (span in the middle of the line, 200 N)",
        checks,
    );
    out.push_str(&format!(
        "\nmax pre-sag error {max_presag_mm:.3} mm, max elasticity error {max_elasticity_percent:.2} %\n"
    ));
    let mut t = Table::new(&["dropper", "length [m]", "nominal [m]", "difference [mm]"]);
    for (i, (l, n)) in lengths
        .iter()
        .zip(en::NOMINAL_DROPPER_LENGTHS_M)
        .enumerate()
    {
        t.row(vec![
            format!("{}", i + 1),
            format!("{l:.4}"),
            format!("{n:.3}"),
            format!("{:+.1}", (l - n) * 1e3),
        ]);
    }
    out.push_str(&format!("\n{}", t.render()));
    out.push_str(&format!(
        "\nstatics: {}\n",
        if pass { "PASS" } else { "FAIL" }
    ));
    out
}
