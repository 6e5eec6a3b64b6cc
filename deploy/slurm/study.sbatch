#!/bin/bash
# A large `coherence study` as a Slurm job array: one task per shard, then one merge.
#
#   sbatch deploy/slurm/study.sbatch                 # the shards (array tasks 0..SHARDS-1)
#   sbatch --dependency=afterok:<jobid> --export=ALL,MERGE=1 --array=0 deploy/slurm/study.sbatch
#
# Every task runs `coherence study --shard K/SHARDS` with the same flags (seed, subjects,
# laps), so the merge is byte-identical to an unsharded run of the same flags. Keep
# `--array` and SHARDS in step: tests/deploy.rs in crates/cli runs every index locally and
# checks that.
#SBATCH --job-name=coherence-study
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=01:00:00
#SBATCH --output=coherence-study-%A_%a.log
set -euo pipefail

SHARDS=4
SUBJECTS="${SUBJECTS:-300}"
SEED="${SEED:-1}"
OUT="${OUT:-study-runs/seed-${SEED}}"
COHERENCE="${COHERENCE:-coherence}"
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-2}"

if [[ "${MERGE:-0}" == "1" ]]; then
  "$COHERENCE" merge "$OUT"/shard-* --out "$OUT/study"
else
  INDEX="${SLURM_ARRAY_TASK_ID:?run as an array job}"
  "$COHERENCE" study --subjects "$SUBJECTS" --seed "$SEED" \
    --shard "$INDEX/$SHARDS" --out "$OUT/shard-$INDEX"
fi
