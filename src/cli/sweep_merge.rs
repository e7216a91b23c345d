//! `catenary sweep-merge <shard files…> -o FILE`: merges the shard files of a sweep into the
//! table of the whole sweep (the same bytes as the unsharded sweep writes).

use super::sweep_output::{summary_table, write_result};
use anyhow::{Context, Result};
use catenary::method::sweep::{SweepError, SweepResult, merge};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `catenary sweep-merge`.
#[derive(clap::Args, Debug)]
pub struct SweepMergeArgs {
    /// Shard files written by `catenary sweep --shard i/n` (all n of them, any order).
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// Merged CSV table; the merged JSON result is written next to it (same name, `.json`).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// Also write the figures into this directory.
    #[arg(long)]
    plots: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: &SweepMergeArgs) -> Result<ExitCode> {
    // The JSON goes next to the CSV under the same name: neither may be a shard.
    let json = args.output.with_extension("json");
    if args.output == json {
        anyhow::bail!(
            "-o {}: expected the CSV table's name (the merged JSON is written next to it, as {})",
            args.output.display(),
            json.display()
        );
    }
    let inputs: Vec<&std::path::Path> = args.shards.iter().map(PathBuf::as_path).collect();
    super::overwrite::not_an_input("-o", &args.output, &inputs)?;
    super::overwrite::not_an_input("-o (its JSON)", &json, &inputs)?;
    let parts = args
        .shards
        .iter()
        .map(|path| -> Result<SweepResult> {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading {}", path.display()))?;
            serde_json::from_str(&text)
                .with_context(|| format!("{} is not a sweep shard file", path.display()))
        })
        .collect::<Result<Vec<_>>>()?;
    let merged = merge(&parts).map_err(|e| name_files(e, &args.shards, &parts))?;
    if let Some(parent) = args.output.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    // The figures' directory before any output, so that a bad one leaves nothing half written.
    if let Some(dir) = &args.plots {
        std::fs::create_dir_all(dir).with_context(|| format!("--plots {}", dir.display()))?;
    }
    write_result(&merged, &args.output, args.plots.as_deref())?;
    print!("{}", summary_table(&merged).render());
    println!(
        "{} shards, {} cases, {} rows merged into {}",
        parts.len(),
        merged.plan.case_count(),
        merged.rows.len(),
        args.output.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The merge error with the files it is about: the library counts parts in the order given
/// and shards by index; the user knows them by file name.
fn name_files(e: SweepError, paths: &[PathBuf], parts: &[SweepResult]) -> anyhow::Error {
    let path = |part: usize| paths[part - 1].display().to_string();
    let with_index = |index: usize| -> Vec<String> {
        paths
            .iter()
            .zip(parts)
            .filter(|(_, p)| p.shard.is_some_and(|s| s.index == index))
            .map(|(f, _)| f.display().to_string())
            .collect()
    };
    match &e {
        SweepError::NotAShard { part }
        | SweepError::FormatVersion { part, .. }
        | SweepError::PantographCount { part, .. }
        | SweepError::Mismatch { part, .. } => {
            anyhow::anyhow!("{}: {e} (part 1: {})", path(*part), path(1))
        }
        SweepError::DuplicateShard { index, .. } | SweepError::BadShardContent { index, .. } => {
            anyhow::anyhow!("{}: {e}", with_index(*index).join(", "))
        }
        SweepError::MissingShards { .. } => {
            let given: Vec<String> = paths
                .iter()
                .zip(parts)
                .filter_map(|(f, p)| {
                    p.shard
                        .map(|s| format!("{} = {}/{}", f.display(), s.index, s.count))
                })
                .collect();
            anyhow::anyhow!("{e}; given: {}", given.join(", "))
        }
        _ => e.into(),
    }
}
