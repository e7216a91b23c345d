//! `catenary sweep-merge <shard files…> -o FILE`: merges the shard files of a sweep into the
//! table of the whole sweep (the same bytes as the unsharded sweep writes).

use super::sweep_output::{summary_table, write_result};
use anyhow::{Context, Result};
use catenary::method::sweep::{SweepResult, merge};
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
    let merged = merge(&parts)?;
    if let Some(parent) = args.output.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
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
