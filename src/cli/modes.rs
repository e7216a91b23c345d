//! `catenary modes <line.toml>`: natural frequencies and mode shapes of a line (all droppers
//! taut, linearised about the static state), by the sparse eigensolver of [`catenary::modal`].

use super::output::csv::write_columns;
use super::output::plot::{LinePlot, LineSeries, MultiPanel};
use super::table::Table;
use anyhow::{Context, Result, bail};
use catenary::fem::{Dof, Structure};
use catenary::modal::eigen::{EigenOptions, Eigenpairs, export_matrix_market, solve_generalized};
use catenary::spec::LineSpec;
use catenary::statics::prepare;
use faer::Par;
use std::fs;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `catenary modes`.
#[derive(clap::Args, Debug)]
pub struct ModesArgs {
    /// Line config (TOML).
    pub line: PathBuf,
    /// All modes below this frequency [Hz].
    #[arg(long, default_value_t = 60.0)]
    pub max_hz: f64,
    /// At most this many (the lowest) modes.
    #[arg(long)]
    pub max_modes: Option<usize>,
    /// Mode shapes written to CSV and plotted (the lowest N).
    #[arg(long, default_value_t = 12)]
    pub shapes: usize,
    /// Output directory.
    #[arg(long, default_value = "out/modes")]
    pub out: PathBuf,
    /// Also write K and M as MatrixMarket files (`stiffness.mtx`, `mass.mtx`) to this directory,
    /// e.g. for `tools/eigsh_bench.py`.
    #[arg(long)]
    pub export_mm: Option<PathBuf>,
    /// Machine-readable JSON report on stdout.
    #[arg(long)]
    pub json: bool,
}

/// One mode in the report.
#[derive(Debug, serde::Serialize)]
struct ModeRow {
    index: usize,
    frequency_hz: f64,
    /// Share of the modal kinetic energy in the contact wire (vertical and rotation DOFs).
    contact_wire_energy_share: f64,
    relative_residual: f64,
    backward_error: f64,
}

#[derive(Debug, serde::Serialize)]
struct ModesReport {
    line: String,
    dofs: usize,
    max_hz: f64,
    modes: usize,
    expected_modes_from_inertia: usize,
    solve_s: f64,
    factorizations: usize,
    slices: usize,
    lanczos_steps: usize,
    max_relative_residual: f64,
    max_backward_error: f64,
    max_orthogonality_error: f64,
    warnings: Vec<String>,
    rows: Vec<ModeRow>,
}

/// Runs the command.
pub fn run(a: &ModesArgs) -> Result<ExitCode> {
    super::checks::cut_off_hz("--max-hz", a.max_hz)?;
    if a.max_modes == Some(0) {
        bail!("--max-modes 0: expected at least one mode");
    }
    let spec = LineSpec::load(&a.line)?;
    super::overwrite::output_dir("--out", &a.out)?;
    let prepared =
        prepare(&spec).with_context(|| format!("static state of {}", a.line.display()))?;
    let st = &prepared.structure;
    if let Some(dir) = &a.export_mm {
        fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        for (name, m) in [("stiffness.mtx", &st.stiffness), ("mass.mtx", &st.mass)] {
            let path = dir.join(name);
            export_matrix_market(&path, m.as_ref())
                .with_context(|| format!("writing {}", path.display()))?;
        }
        eprintln!("wrote {0}/stiffness.mtx and {0}/mass.mtx", dir.display());
    }
    let opts = EigenOptions {
        max_frequency_hz: Some(a.max_hz),
        max_modes: a.max_modes,
        parallelism: Par::rayon(0),
        ..EigenOptions::default()
    };
    let t0 = Instant::now();
    let pairs = solve_generalized(st.stiffness.as_ref(), st.mass.as_ref(), &opts)
        .with_context(|| format!("eigenvalues of {}", a.line.display()))?;
    let solve_s = t0.elapsed().as_secs_f64();
    let shares = contact_wire_shares(st, &pairs);
    let r = &pairs.report;
    let report = ModesReport {
        line: spec.name.clone(),
        dofs: st.dof_count(),
        max_hz: a.max_hz,
        modes: pairs.frequency_hz.len(),
        expected_modes_from_inertia: r.expected_modes,
        solve_s,
        factorizations: r.factorizations,
        slices: r.slices.len(),
        lanczos_steps: r.lanczos_steps,
        max_relative_residual: r.max_residual,
        max_backward_error: r.max_backward_error,
        max_orthogonality_error: r.max_orthogonality_error,
        warnings: r.warnings.clone(),
        rows: (0..pairs.frequency_hz.len())
            .map(|j| ModeRow {
                index: j + 1,
                frequency_hz: pairs.frequency_hz[j],
                contact_wire_energy_share: shares[j],
                relative_residual: pairs.residuals[j],
                backward_error: pairs.backward_errors[j],
            })
            .collect(),
    };
    write_outputs(a, st, &pairs, &report)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", render(&report));
        eprintln!("outputs in {}", a.out.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Share of each mode's kinetic energy φᵀMφ (= 1) carried by the contact-wire DOFs.
fn contact_wire_shares(st: &Structure, pairs: &Eigenpairs) -> Vec<f64> {
    let n = st.dof_count();
    let mut is_cw = vec![false; n];
    for s in 0..st.mesh.station_count() {
        for kind in [Dof::ContactW, Dof::ContactRot] {
            if let Some(i) = st.mesh.dof(s, kind) {
                is_cw[i] = true;
            }
        }
    }
    let mut mphi = vec![0.0; n];
    (0..pairs.frequency_hz.len())
        .map(|j| {
            let phi = pairs.modes.col(j);
            let phi: Vec<f64> = (0..n).map(|i| phi[i]).collect();
            catenary::fem::sparse::matvec_into(&st.mass, &phi, &mut mphi, 0.0, 1.0);
            let total: f64 = phi.iter().zip(&mphi).map(|(p, q)| p * q).sum();
            let cw: f64 = (0..n).filter(|&i| is_cw[i]).map(|i| phi[i] * mphi[i]).sum();
            if total > 0.0 { cw / total } else { 0.0 }
        })
        .collect()
}

/// Vertical displacement of `wire` at every station for mode `j`, scaled to max |·| = 1 over
/// both wires (sign: the largest value positive).
fn shape(st: &Structure, pairs: &Eigenpairs, j: usize) -> (Vec<f64>, Vec<f64>) {
    let phi = pairs.modes.col(j);
    let at = |kind| -> Vec<f64> {
        (0..st.mesh.station_count())
            .map(|s| st.mesh.dof(s, kind).map_or(0.0, |i| phi[i]))
            .collect()
    };
    let (mut cw, mut mw) = (at(Dof::ContactW), at(Dof::MessengerW));
    let peak = cw
        .iter()
        .chain(&mw)
        .copied()
        .fold(0.0_f64, |m, v| if v.abs() > m.abs() { v } else { m });
    if peak != 0.0 {
        cw.iter_mut().chain(mw.iter_mut()).for_each(|v| *v /= peak);
    }
    (cw, mw)
}

fn write_outputs(a: &ModesArgs, st: &Structure, pairs: &Eigenpairs, r: &ModesReport) -> Result<()> {
    fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    fs::write(a.out.join("modes.json"), serde_json::to_string_pretty(r)?)
        .with_context(|| format!("writing {}", a.out.join("modes.json").display()))?;
    let col = |f: &dyn Fn(&ModeRow) -> f64| r.rows.iter().map(f).collect::<Vec<f64>>();
    let index = col(&|m| m.index as f64);
    let freq = col(&|m| m.frequency_hz);
    let share = col(&|m| m.contact_wire_energy_share);
    let res = col(&|m| m.relative_residual);
    write_columns(
        &a.out.join("frequencies.csv"),
        &[
            "mode",
            "frequency_hz",
            "contact_wire_energy_share",
            "relative_residual",
        ],
        &[&index, &freq, &share, &res],
    )?;
    let mut density = LinePlot::new(
        format!("{}: {} modes below {} Hz", r.line, r.modes, r.max_hz),
        "mode number",
        "natural frequency [Hz]",
    );
    density
        .series
        .push(LineSeries::from_xy("frequency", &index, &freq, 0));
    density.write_png(&a.out.join("frequencies.png"), 1000, 600)?;

    let shown = a.shapes.min(r.modes);
    if shown == 0 {
        return Ok(());
    }
    let x = &st.mesh.x_m;
    let mut headers = vec!["x_m".to_owned()];
    let mut columns: Vec<Vec<f64>> = vec![x.clone()];
    let mut panels = Vec::new();
    for j in 0..shown {
        let (cw, mw) = shape(st, pairs, j);
        headers.push(format!("mode{}_cw", j + 1));
        headers.push(format!("mode{}_mw", j + 1));
        let mut p = LinePlot::new(
            format!("mode {}: {:.3} Hz", j + 1, pairs.frequency_hz[j]),
            "position along the line [m]",
            "normalised",
        );
        p.series
            .push(LineSeries::from_xy("contact wire", x, &cw, 0));
        p.series.push(LineSeries::from_xy("messenger", x, &mw, 1));
        panels.push(p);
        columns.push(cw);
        columns.push(mw);
    }
    let h: Vec<&str> = headers.iter().map(String::as_str).collect();
    let c: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
    write_columns(&a.out.join("mode_shapes.csv"), &h, &c)?;
    let figure = MultiPanel {
        title: format!("{}: lowest mode shapes", r.line),
        panels: panels.into_iter().take(6).collect(),
        shared_x: true,
    };
    figure.write_png(&a.out.join("mode_shapes.png"), 1200, 1400)?;
    Ok(())
}

fn render(r: &ModesReport) -> String {
    let mut out = format!(
        "{}: {} DOFs, {} modes below {} Hz (inertia count {}), solved in {:.1} s\n\
         {} slices, {} factorisations, {} Lanczos steps; max residual {:.1e}, \
         backward error {:.1e}, M-orthogonality error {:.1e}\n\n",
        r.line,
        r.dofs,
        r.modes,
        r.max_hz,
        r.expected_modes_from_inertia,
        r.solve_s,
        r.slices,
        r.factorizations,
        r.lanczos_steps,
        r.max_relative_residual,
        r.max_backward_error,
        r.max_orthogonality_error,
    );
    for w in &r.warnings {
        out.push_str(&format!("warning: {w}\n"));
    }
    let mut t = Table::new(&["mode", "f [Hz]", "CW energy share", "residual"]);
    let head = 20.min(r.rows.len());
    for m in r.rows.iter().take(head) {
        t.row(vec![
            format!("{}", m.index),
            format!("{:.4}", m.frequency_hz),
            format!("{:.2}", m.contact_wire_energy_share),
            format!("{:.1e}", m.relative_residual),
        ]);
    }
    out.push_str(&t.render());
    if r.rows.len() > head {
        out.push_str(&format!(
            "… {} more in frequencies.csv (last {:.4} Hz)\n",
            r.rows.len() - head,
            r.rows.last().map_or(0.0, |m| m.frequency_hz)
        ));
    }
    out
}

/// Natural frequencies of `st` below `max_hz` (all droppers taut) [Hz], ascending.
pub fn frequencies_below(st: &Structure, max_hz: f64) -> Result<Vec<f64>> {
    let opts = EigenOptions {
        max_frequency_hz: Some(max_hz),
        parallelism: Par::rayon(0),
        ..EigenOptions::default()
    };
    Ok(
        solve_generalized(st.stiffness.as_ref(), st.mass.as_ref(), &opts)
            .context("natural frequencies")?
            .frequency_hz,
    )
}

/// The natural frequency nearest `f_hz`: (1-based mode number, frequency), `None` if there are
/// none.
pub fn nearest_frequency(frequencies_hz: &[f64], f_hz: f64) -> Option<(usize, f64)> {
    frequencies_hz
        .iter()
        .copied()
        .enumerate()
        .min_by(|a, b| (a.1 - f_hz).abs().total_cmp(&(b.1 - f_hz).abs()))
        .map(|(i, f)| (i + 1, f))
}

#[cfg(test)]
mod tests {
    use super::nearest_frequency;

    #[test]
    fn nearest_frequency_picks_the_closest() {
        let f = [1.0, 1.5, 2.4, 3.0];
        assert_eq!(nearest_frequency(&f, 2.0), Some((3, 2.4)));
        assert_eq!(nearest_frequency(&f, 0.0), Some((1, 1.0)));
        assert_eq!(nearest_frequency(&[], 1.0), None);
    }
}
