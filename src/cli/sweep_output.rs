//! Files of a whole (or merged) sweep: the CSV table, the JSON result and the PNG figures
//! (trailing σ versus spacing with the interval formulas overlaid; a speed × spacing map).

use super::output::contour::ContourPlot;
use super::output::csv::write_rows;
use super::output::plot::{LinePlot, LineSeries, Marker};
use super::output::stale::Family;
use anyhow::{Context, Result};
use catenary::method::intervals::{Formula, IntervalKind, IntervalTable};
use catenary::method::sweep::{Shard, SweepResult, SweepRow};
use serde::Serialize;
use std::path::Path;

/// One CSV row: the speed in km/h (for people) before the library's row (SI).
#[derive(Serialize)]
struct CsvRow<'a> {
    speed_kmh: f64,
    #[serde(flatten)]
    row: &'a SweepRow,
}

/// Name of the shard file of `shard`.
pub fn shard_file_name(shard: Shard) -> String {
    format!("shard-{}-of-{}.json", shard.index, shard.count)
}

/// Writes the CSV table at `csv`, the JSON result next to it (same name, `.json`) and, when
/// `plots` is given, the figures into that directory.
pub fn write_result(result: &SweepResult, csv: &Path, plots: Option<&Path>) -> Result<()> {
    let rows: Vec<CsvRow<'_>> = result
        .rows
        .iter()
        .map(|row| CsvRow {
            speed_kmh: row.speed_mps * 3.6,
            row,
        })
        .collect();
    write_rows(csv, &rows)?;
    let json_path = csv.with_extension("json");
    std::fs::write(&json_path, serde_json::to_string_pretty(result)?)
        .with_context(|| format!("writing {}", json_path.display()))?;
    if let Some(dir) = plots {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        write_plots(result, dir)?;
    }
    Ok(())
}

/// The leading and trailing σ (and the trailing pantograph's mean force and contact loss) of
/// every case, for the terminal.
pub fn summary_table(result: &SweepResult) -> super::table::Table {
    let trailing = result.trailing_index();
    let mut t = super::table::Table::new(&[
        "speed [km/h]",
        "spacing [m]",
        "sigma lead [N]",
        "sigma trail [N]",
        "F_m trail [N]",
        "loss trail [%]",
    ]);
    for lead in result.rows.iter().filter(|r| r.pantograph == 0) {
        let Some(trail) = result
            .rows
            .iter()
            .find(|r| r.case == lead.case && r.pantograph == trailing)
        else {
            continue;
        };
        t.row(vec![
            format!("{:.0}", lead.speed_mps * 3.6),
            format!("{}", lead.spacing_m),
            format!("{:.2}", lead.std_n),
            format!("{:.2}", trail.std_n),
            format!("{:.1}", trail.mean_n),
            format!("{:.2}", trail.contact_loss_percent),
        ]);
    }
    t
}

/// Palette index of each formula's markers.
fn formula_colour(f: Formula) -> usize {
    match f {
        Formula::Zhang => 2,
        Formula::Liu => 4,
        Formula::XuSongLiu => 3,
    }
}

fn write_plots(result: &SweepResult, dir: &Path) -> Result<()> {
    // A reused directory: an earlier sweep's figures of other speeds, or its map when this
    // sweep draws none, would pass for this sweep's.
    super::output::stale::remove_stale(
        dir,
        &[
            Family::numbered("sigma_vs_spacing_", "kmh.png"),
            Family::one("sigma_map", ".png"),
        ],
    )?;
    let trailing = result.trailing_index();
    let spacings = &result.plan.spacings_m;
    let (lo, hi) = (
        spacings.first().copied().unwrap_or(0.0),
        spacings.last().copied().unwrap_or(0.0),
    );
    for &speed_mps in &result.plan.speeds_mps {
        let kmh = speed_mps * 3.6;
        let sigma = |p: usize| -> Vec<(f64, f64)> {
            result
                .series(speed_mps, p)
                .iter()
                .map(|r| (r.spacing_m, r.std_n))
                .collect()
        };
        let mut plot = LinePlot::new(
            format!(
                "contact-force sigma vs spacing at {kmh:.0} km/h (solid: optimal, dashed: bad)"
            ),
            "spacing of the second pantograph [m]",
            "sigma of the contact force [N]",
        );
        plot.series
            .push(LineSeries::line("trailing", sigma(trailing), 0));
        plot.series.push(LineSeries::points("", sigma(trailing), 0));
        plot.series.push(LineSeries::line("leading", sigma(0), 1));
        if let Some(si) = result.intervals.iter().find(|s| s.speed_mps == speed_mps)
            && let Ok(table) = IntervalTable::covering(&si.inputs, lo, hi)
        {
            let mut labelled = Vec::new();
            for m in table.in_range(lo, hi) {
                let key = (m.formula, m.kind);
                let label = if labelled.contains(&key) {
                    String::new()
                } else {
                    labelled.push(key);
                    let kind = match m.kind {
                        IntervalKind::Optimal => "optimal",
                        IntervalKind::Bad => "bad",
                    };
                    format!("{} {kind}", m.formula.name())
                };
                plot.vertical_markers.push(Marker {
                    x: m.interval_m,
                    label,
                    colour: formula_colour(m.formula),
                    dashed: m.kind == IntervalKind::Bad,
                });
            }
        }
        plot.x_range = Some((lo - 0.02 * (hi - lo) - 1.0, hi + 0.02 * (hi - lo) + 1.0));
        plot.write_png(
            &dir.join(format!("sigma_vs_spacing_{kmh:.0}kmh.png")),
            1400,
            700,
        )?;
    }
    let mut speeds = result.plan.speeds_mps.clone();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    if speeds.len() > 1 && spacings.len() > 1 {
        let mut z = Vec::with_capacity(speeds.len() * spacings.len());
        for &v in &speeds {
            let series = result.series(v, trailing);
            z.extend(spacings.iter().map(|&s| {
                series
                    .iter()
                    .find(|r| r.spacing_m == s)
                    .map_or(f64::NAN, |r| r.std_n)
            }));
        }
        // Xu–Song–Liu optimal intervals per speed, as dots on the map.
        let optima: Vec<(f64, f64)> = speeds
            .iter()
            .filter_map(|&v| result.intervals.iter().find(|s| s.speed_mps == v))
            .filter_map(|si| {
                let table = IntervalTable::covering(&si.inputs, lo, hi).ok()?;
                Some(
                    table
                        .in_range(lo, hi)
                        .into_iter()
                        .filter(|m| {
                            m.formula == Formula::XuSongLiu && m.kind == IntervalKind::Optimal
                        })
                        .map(|m| (m.interval_m, si.speed_mps * 3.6))
                        .collect::<Vec<_>>(),
                )
            })
            .flatten()
            .collect();
        let map = ContourPlot {
            // The run's own name may state its configured speed, which the map overrides.
            title: format!(
                "Trailing-pantograph sigma over speed and spacing (run \"{}\" at each speed)",
                result.plan.run_name
            ),
            x_label: "spacing of the second pantograph [m]".into(),
            y_label: "speed [km/h]".into(),
            x: spacings.clone(),
            y: speeds.iter().map(|v| v * 3.6).collect(),
            z,
            colour_label: "sigma [N]".into(),
            overlay_lines: vec![LineSeries::points("Xu-Song-Liu optimal", optima, 7)],
            ..ContourPlot::default()
        };
        map.write_png(&dir.join("sigma_map.png"), 1400, 800)?;
    }
    Ok(())
}
