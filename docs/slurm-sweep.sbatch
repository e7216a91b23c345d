#!/usr/bin/env bash
# Interval sweep of the double-pantograph method as a Slurm job array (an example: adapt the
# partition, time and paths to your cluster). Each array task runs one of N disjoint shards of
# the case list on all the cores it was given; a second job, started when every task has
# succeeded, merges the shard files into the table and figures of the whole sweep.
#
# Submit from the repository root, with the release binary built (cargo build --release):
#     sbatch docs/slurm-sweep.sbatch
# The merge job is submitted by task 1 (see the end of this script). Or merge by hand:
#     target/release/catenary sweep-merge out/sweep-shards/shard-*-of-8.json \
#         -o out/sweep/sweep.csv --plots out/sweep
#
#SBATCH --job-name=catenary-sweep
#SBATCH --array=1-8
#SBATCH --cpus-per-task=8
#SBATCH --mem-per-cpu=1G
#SBATCH --time=02:00:00
#SBATCH --output=out/slurm/sweep-%A_%a.log

set -euo pipefail

SHARDS=8                                   # must match --array=1-N above
RUN=configs/runs/beijing-tianjin-double-350.toml
SPACING=95:320:5                           # method.md section 5: 95...320 m
SPEEDS=350                                 # e.g. 300,320,340,360,380 for the speed study
SHARD_DIR=out/sweep-shards
BIN=target/release/catenary

mkdir -p "$SHARD_DIR" out/slurm
# rayon uses every core it sees unless told otherwise: give it what Slurm allocated.
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"

"$BIN" sweep "$RUN" --spacing-m "$SPACING" --speed-kmh "$SPEEDS" \
    --shard "${SLURM_ARRAY_TASK_ID}/${SHARDS}" --out "$SHARD_DIR"

# Task 1 submits the merge, to run once every task of this array has finished successfully.
if [[ "${SLURM_ARRAY_TASK_ID}" == 1 ]]; then
    sbatch --dependency="afterok:${SLURM_ARRAY_JOB_ID}" --job-name=catenary-sweep-merge \
        --output=out/slurm/sweep-merge-%j.log --time=00:10:00 --cpus-per-task=1 \
        --wrap="$BIN sweep-merge $SHARD_DIR/shard-*-of-${SHARDS}.json -o out/sweep/sweep.csv --plots out/sweep"
fi
