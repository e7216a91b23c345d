//! `catenary replay FILE.mcap`: re-runs the emulator on the recorded inputs and checks that
//! every recorded output is reproduced bit-exactly (exit 1 otherwise). The run and rig are
//! resolved from the config files the recording keeps ([`super::recorded_configs`]), or with
//! `--from-disk` from the files as they are today.

use super::emulate::{SPEC_METADATA, config_digests, cycle_topic, spec_of_recording};
use super::emulate_model::model_for;
use anyhow::{Context, Result};
use catenary::emulator::CycleRecord;
use catenary::emulator::replay::replay;
use catenary::emulator::setup;
use catenary_realtime::recording::McapReader;
use std::path::Path;
use std::process::ExitCode;

/// Runs the command.
pub fn run(file: &Path, json: bool, from_disk: bool) -> Result<ExitCode> {
    // The reader's errors name the file and, for a damaged one, the record and its bytes.
    let reader = McapReader::open(file)?;
    let uses_copies = !from_disk
        && reader
            .metadata_named(super::recorded_configs::CONFIG_FILES_METADATA)
            .is_some();
    let e = spec_of_recording(&reader, file, from_disk)?;
    let changed = changed_configs(&reader, &e);
    for what in &changed {
        if uses_copies {
            eprintln!(
                "warning: {what}: changed or missing since the recording (its SHA-256 differs); \
                 the replay uses the recording's copy (`--from-disk` replays on today's file)"
            );
        } else {
            eprintln!(
                "warning: {what}: its SHA-256 differs from the recording's (the file changed); \
                 the replay runs on today's file"
            );
        }
    }
    let model = model_for(&e, !json)?;
    let mut records: Vec<CycleRecord> = Vec::new();
    for i in 0..e.run.pantographs.len() {
        records.extend(
            reader
                .read_all::<CycleRecord>(&cycle_topic(i))?
                .into_iter()
                .map(|m| m.value),
        );
    }
    records.sort_by_key(|r| (r.cycle, r.pantograph));
    let mut emu = setup::emulator(&e, &model).map_err(anyhow::Error::msg)?;
    let s = replay(&mut emu, &records).with_context(|| format!("replaying {}", file.display()))?;
    if json {
        println!("{}", serde_json::to_string_pretty(&s)?);
    } else {
        println!(
            "{}: {} cycles, {} records replayed, {} differ{}",
            file.display(),
            s.cycles,
            s.records,
            s.mismatches,
            s.first_mismatch_cycle
                .map_or(String::new(), |c| format!(" (first at cycle {c})"))
        );
        if s.mismatches > 0 && !changed.is_empty() && !uses_copies {
            println!("(changed since the recording: {})", changed.join(", "));
        }
    }
    Ok(if s.mismatches == 0 && s.records > 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The config files whose SHA-256 differs from the one the recording kept (recordings made
/// before the digests were kept name none).
fn changed_configs(reader: &McapReader, e: &catenary::emulator::config::Emulation) -> Vec<String> {
    let Some(meta) = reader.metadata_named(SPEC_METADATA) else {
        return Vec::new();
    };
    let now: std::collections::BTreeMap<String, String> = config_digests(e).into_iter().collect();
    [("run_sha256", &e.spec.run), ("rig_sha256", &e.spec.rig)]
        .into_iter()
        .filter_map(|(key, path)| {
            let recorded = meta.get(key)?;
            let path = path.as_ref()?;
            (now.get(key) != Some(recorded)).then(|| path.display().to_string())
        })
        .collect()
}
