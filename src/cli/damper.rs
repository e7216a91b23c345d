//! `catenary damper-study <run.toml> [--damping-n-s-per-m 0:250:25]`: the run repeated with a
//! vertical damper of each value at every steady arm (method.md §5), in parallel; σ and
//! contact loss of every pantograph per value.

use super::output::csv::write_rows;
use super::output::plot::{LinePlot, LineSeries, MultiPanel};
use super::progress::count_bar;
use super::table::Table;
use anyhow::{Context, Result};
use catenary::dynamics::run::{RecordOptions, simulate};
use catenary::method::damper::{DamperRow, DampingRange, with_steady_arm_damper};
use catenary::spec::RunSpec;
use rayon::prelude::*;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `catenary damper-study`.
#[derive(clap::Args, Debug)]
pub struct DamperArgs {
    /// Run config (TOML): line, pantographs, speed, section (e.g.
    /// configs/runs/beijing-tianjin-double-350.toml).
    run: PathBuf,
    /// Steady-arm damper values START:END:STEP [N·s/m].
    #[arg(long, default_value = "0:250:25")]
    damping_n_s_per_m: DampingRange,
    /// Output directory.
    #[arg(long, default_value = "out/damper")]
    out: PathBuf,
    /// Machine-readable JSON rows on stdout (instead of the table).
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(a: &DamperArgs) -> Result<ExitCode> {
    let base = RunSpec::load(&a.run)?;
    if let Some(w) = base.wave_speed_warning() {
        eprintln!("warning: {}: {w}", a.run.display());
    }
    let values = a.damping_n_s_per_m.values_n_s_per_m();
    super::overwrite::output_dir("--out", &a.out)?;
    let bar = count_bar(values.len() as u64, "steady-arm damper");
    let results: Vec<Result<Vec<DamperRow>>> = values
        .par_iter()
        .map(|&c| {
            let run = with_steady_arm_damper(&base, c);
            let out = simulate(&run, RecordOptions { dropper_every: 0 }, &mut |_| {})
                .with_context(|| format!("{}: steady-arm damper {c} N·s/m", a.run.display()))?;
            bar.inc(1);
            Ok(out.stats.iter().map(|s| DamperRow::new(c, s)).collect())
        })
        .collect();
    bar.finish_and_clear();
    let mut rows = Vec::new();
    for r in results {
        rows.extend(r?);
    }
    write_rows(&a.out.join("damper.csv"), &rows)?;
    let json = serde_json::to_string_pretty(&rows)?;
    std::fs::write(a.out.join("damper.json"), &json).context("writing damper.json")?;
    plot(&base.name, &rows, &a.out)?;
    if a.json {
        println!("{json}");
    } else {
        print!("{}", render(&rows));
        eprintln!("outputs in {}", a.out.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn render(rows: &[DamperRow]) -> String {
    let mut t = Table::new(&[
        "damper [N·s/m]",
        "pantograph",
        "F_m [N]",
        "σ [N]",
        "σ(5-20) [N]",
        "F_max [N]",
        "F_min [N]",
        "contact loss",
    ]);
    for r in rows {
        t.row(vec![
            format!("{:.0}", r.damping_n_s_per_m),
            if r.pantograph == 0 {
                "leading".into()
            } else {
                format!("{} m behind", r.behind_leading_m)
            },
            format!("{:.1}", r.mean_n),
            format!("{:.2}", r.std_n),
            format!("{:.2}", r.std_5_20hz_n),
            format!("{:.1}", r.max_n),
            format!("{:.1}", r.min_n),
            if r.contact_lost {
                format!("yes ({:.2} %)", r.contact_loss_percent)
            } else {
                "no".into()
            },
        ]);
    }
    t.render()
}

fn plot(name: &str, rows: &[DamperRow], dir: &std::path::Path) -> Result<()> {
    let pantographs = rows.iter().map(|r| r.pantograph).max().map_or(0, |p| p + 1);
    let series = |f: &dyn Fn(&DamperRow) -> f64| -> Vec<LineSeries> {
        (0..pantographs)
            .map(|p| {
                let pts: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|r| r.pantograph == p)
                    .map(|r| (r.damping_n_s_per_m, f(r)))
                    .collect();
                let label = if p == 0 {
                    "leading".to_owned()
                } else {
                    format!("pantograph {}", p + 1)
                };
                LineSeries::line(label, pts, p)
            })
            .collect()
    };
    let mut sigma = LinePlot::new(
        "standard deviation of the contact force",
        "steady-arm damper [N·s/m]",
        "σ [N]",
    );
    sigma.series = series(&|r| r.std_n);
    let mut minimum = LinePlot::new(
        "smallest contact force (≤ 0: contact lost)",
        "steady-arm damper [N·s/m]",
        "F_min [N]",
    );
    minimum.series = series(&|r| r.min_n);
    MultiPanel {
        title: format!("{name}: steady-arm damper study"),
        panels: vec![sigma, minimum],
        shared_x: true,
    }
    .write_png(&dir.join("damper.png"), 1000, 900)
}
