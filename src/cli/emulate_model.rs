//! The emulator's modal model: loaded from a cache file keyed by the line's hash, the
//! cut-off and the dropper augmentation (`out/cache/`), or computed and cached.

use anyhow::{Context, Result};
use catenary::emulator::config::Emulation;
use catenary::modal::ReducedModel;
use catenary::modal::file::{decode_checked, encode};
use catenary::modal::reduced::{hash_hex, line_hash};
use std::path::PathBuf;
use std::time::Instant;

/// Cache file of the model of `e`'s line at its cut-off.
pub fn cache_path(e: &Emulation) -> PathBuf {
    let hash = hash_hex(&line_hash(&e.run.line));
    let aug = if e.spec.augment_droppers { "-mta" } else { "" };
    PathBuf::from("out/cache").join(format!("{}-{}hz{aug}.modal", &hash[..16], e.spec.max_hz))
}

/// The model of `e`'s line, from the cache or computed (and then cached).
pub fn model_for(e: &Emulation, verbose: bool) -> Result<ReducedModel> {
    let path = cache_path(e);
    let hash = line_hash(&e.run.line);
    if let Ok(bytes) = std::fs::read(&path) {
        match decode_checked(&bytes, &path.display().to_string(), &hash) {
            Ok(m) if (m.pseudo_mode_count > 0) == e.spec.augment_droppers => return Ok(m),
            Ok(_) => eprintln!(
                "warning: ignoring the cached model {}: its dropper augmentation differs from the emulation's `augment_droppers`",
                path.display()
            ),
            Err(err) => eprintln!("warning: ignoring the cached model: {err}"),
        }
    }
    if verbose {
        eprintln!(
            "computing the modal model of {} below {} Hz (cached in {} for later runs)…",
            e.run.line.name,
            e.spec.max_hz,
            path.display()
        );
    }
    let t0 = Instant::now();
    let m = catenary::modal::reduce_with(&e.run.line, e.spec.max_hz, e.spec.augment_droppers)
        .context("computing the modal model")?;
    if verbose {
        eprintln!(
            "{} modes in {:.1} s",
            m.mode_count(),
            t0.elapsed().as_secs_f64()
        );
    }
    if let Some(dir) = path.parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    if let Err(err) = std::fs::write(&path, encode(&m)) {
        eprintln!(
            "warning: cannot cache the model in {}: {err}",
            path.display()
        );
    }
    Ok(m)
}
