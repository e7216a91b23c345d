//! `catenary reduce <line.toml> --max-hz F -o FILE`: computes the modes of the line (every
//! dropper taut) below the cut-off, adds one pseudo-mode per dropper (modal truncation
//! augmentation, unless `--no-augment`) and writes the reduced modal model file.

use anyhow::{Context, Result};
use catenary::modal::file::encode;
use catenary::modal::reduced::hash_hex;
use catenary::spec::LineSpec;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

/// Runs the command. `element_length_m` overrides the line's mesh (as a run file's
/// `simulation.element_length_m` does; the model must be built with the run's mesh).
pub fn run(
    line_path: &Path,
    max_hz: f64,
    element_length_m: Option<f64>,
    out: &Path,
    augment_droppers: bool,
) -> Result<ExitCode> {
    super::overwrite::not_an_input("-o", out, &[line_path])?;
    super::overwrite::only_replaces("-o", out, catenary::modal::file::MAGIC, "a model file")?;
    super::overwrite::directory_exists("-o", out)?;
    super::checks::cut_off_hz("--max-hz", max_hz)?;
    let mut line = LineSpec::load(line_path)?;
    if let Some(h) = element_length_m {
        super::checks::element_length_m("--element-length-m", h, &line)?;
        line = line.with_element_length(h);
    }
    if let Some(w) = catenary::modal::cut_off_warning(max_hz) {
        eprintln!("warning: --max-hz {max_hz}: {w}");
    }
    let t0 = Instant::now();
    let model = catenary::modal::reduce_with(&line, max_hz, augment_droppers)
        .with_context(|| format!("reducing {}", line_path.display()))?;
    let bytes = encode(&model);
    std::fs::write(out, &bytes).with_context(|| format!("writing {}", out.display()))?;
    let hz = |k: usize| model.omega2[k].sqrt() / (2.0 * std::f64::consts::PI);
    let eig = model.eigenmode_count();
    let pseudo = if model.pseudo_mode_count > 0 {
        format!(
            " and {} dropper pseudo-modes ({:.1}–{:.1} Hz)",
            model.pseudo_mode_count,
            hz(eig),
            hz(model.mode_count() - 1)
        )
    } else {
        String::new()
    };
    println!(
        "{}: {} modes below {max_hz} Hz ({:.2}–{:.2} Hz){pseudo}, {} stations, {} droppers, residual flexibility within {:.1} m; {:.1} MB written to {} in {:.1} s",
        line.name,
        eig,
        hz(0),
        hz(eig - 1),
        model.station_x_m.len(),
        model.droppers.len(),
        model.residual_reach_m,
        bytes.len() as f64 / 1e6,
        out.display(),
        t0.elapsed().as_secs_f64()
    );
    println!("line hash {}", hash_hex(&model.line_hash));
    Ok(ExitCode::SUCCESS)
}
