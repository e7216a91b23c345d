//! `catenary static <line.toml>`: dropper lengths, pre-sag and elasticity.

use super::table::Table;
use anyhow::{Context, Result};
use catenary::spec::LineSpec;
use catenary::statics::{StaticReport, analyse};
use std::path::Path;
use std::process::ExitCode;

/// Largest elasticity test force \[N\]: many times any pantograph's contact force (EN 50318
/// tests with 200 N); far above it the "elasticity" of a wire lifted off every dropper is not
/// a property of the line.
const MAX_TEST_FORCE_N: f64 = 5000.0;

/// Runs the command.
pub fn run(path: &Path, force_n: f64, json: bool) -> Result<ExitCode> {
    anyhow::ensure!(
        force_n.is_finite() && force_n > 0.0 && force_n <= MAX_TEST_FORCE_N,
        "--force-n {force_n}: expected an upward test force above 0 and at most \
         {MAX_TEST_FORCE_N} N"
    );
    let line = LineSpec::load(path)?;
    let report = analyse(&line, force_n)
        .with_context(|| format!("static analysis of {}", path.display()))?;
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", render(&report));
    }
    Ok(ExitCode::SUCCESS)
}

/// Human-readable rendering of a static report.
pub fn render(r: &StaticReport) -> String {
    let mut out = format!(
        "{}: {} spans, {} stations, {} DOFs; shape found in {} iterations\n\
         evaluated span: {} of {} (`evaluated_span` = {} in --json, counted from 0), test force \
         {:.0} N\n\n",
        r.line,
        r.spans,
        r.stations,
        r.dofs,
        r.shape_iterations,
        r.evaluated_span + 1,
        r.spans,
        r.evaluated_span,
        r.elasticity_force_n
    );
    let mut t = Table::new(&[
        "dropper",
        "x in span [m]",
        "length [m]",
        "to cut [m]",
        "tension [N]",
        "stiffness [kN/m]",
    ]);
    for d in &r.droppers {
        t.row(vec![
            format!("{}", d.index + 1),
            format!("{:.3}", d.x_m - r.points[0].x_m),
            format!("{:.4}", d.length_m),
            format!("{:.4}", d.unstretched_length_m),
            format!("{:.1}", d.tension_n),
            format!("{:.1}", d.stiffness_n_per_m / 1e3),
        ]);
    }
    out.push_str(&t.render());
    out.push('\n');
    let mut t = Table::new(&[
        "point",
        "x in span [m]",
        "pre-sag [mm]",
        "design [mm]",
        "elasticity [mm/N]",
        "linear [mm/N]",
        "slack droppers",
    ]);
    for p in &r.points {
        t.row(vec![
            p.label.clone(),
            format!("{:.2}", p.x_in_span_m),
            format!("{:.2}", p.presag_m * 1e3),
            format!("{:.2}", p.design_presag_m * 1e3),
            format!("{:.4}", p.elasticity_m_per_n * 1e3),
            format!("{:.4}", p.linear_elasticity_m_per_n * 1e3),
            format!("{}", p.slack_droppers),
        ]);
    }
    out.push_str(&t.render());
    out.push_str(&format!(
        "\nmessenger support force {:.1} N, steady-arm static force {:.1} N\n",
        r.messenger_support_force_n, r.steady_arm_force_n
    ));
    out
}
