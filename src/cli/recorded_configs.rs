//! The config files of an emulation, kept in its recording: the run, the line and pantograph
//! files the run names, and the rig. `catenary replay` resolves the recorded spec from these
//! copies, so a recording replays as it was made wherever it is replayed (another machine, a
//! checkout where the configs moved or changed); `--from-disk` replays on the files as they
//! are today instead. The SHA-256 of the run and rig files is kept as well
//! ([`super::emulate::config_digests`]), so that a replay can say which of them changed.

use anyhow::Result;
use catenary::emulator::config::{EmulateSpec, Emulation, read_config_file};
use catenary::spec::ConfigError;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::Path;

/// Name of the metadata record that carries the config files (path → text).
pub const CONFIG_FILES_METADATA: &str = "catenary.config_files";

/// Every file `e`'s spec reads, path → text (none for the built-in run and rig).
///
/// # Errors
/// A file that can no longer be read or no longer resolves, named.
pub fn config_files(e: &Emulation) -> Result<BTreeMap<String, String>> {
    let files = RefCell::new(BTreeMap::new());
    e.spec
        .resolve_with(Path::new("<the run's config>"), &|p: &Path| {
            let text = read_config_file(p)?;
            files
                .borrow_mut()
                .insert(p.display().to_string(), text.clone());
            Ok(text)
        })?;
    Ok(files.into_inner())
}

/// Resolves `spec` from the copies in `files` (a recording's [`CONFIG_FILES_METADATA`]);
/// `recording` names the recording in errors.
///
/// # Errors
/// A file the spec names that the recording does not carry, or a copy that does not resolve.
pub fn resolve_from_copies(
    spec: &EmulateSpec,
    files: &BTreeMap<String, String>,
    recording: &Path,
) -> Result<Emulation, ConfigError> {
    spec.resolve_with(recording, &|p: &Path| {
        files.get(&p.display().to_string()).cloned().ok_or_else(|| {
            ConfigError::new(
                p,
                "",
                format!(
                    "not among the config files {} carries (`--from-disk` reads today's file)",
                    recording.display()
                ),
            )
        })
    })
}
