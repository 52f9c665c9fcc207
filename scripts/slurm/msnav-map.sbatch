#!/usr/bin/env bash
#SBATCH --job-name=msnav-map
#SBATCH --cpus-per-task=1
# One mapping of an msnav path-efficiency experiment per array task: task K of an
# array over 0..NUM_MAPPINGS-1 runs the mapping phases and goal discovery of the
# K-th distinct mapping (world x root seed x mapping configuration; `msnav map
# EXPERIMENT --count` says how many) and saves its network to
# $OUTDIR/networks/networks_K.h5. The trial shards (msnav-array.sbatch with
# NUM_MAPPINGS set) then run against these networks instead of mapping again.
# Normally submitted by scripts/slurm/submit; by hand:
#
#   M=$(msnav map $PWD/experiments/smoke.yaml --count)
#   EXPERIMENT=$PWD/experiments/smoke.yaml OUTDIR=$PWD/results/smoke NUM_MAPPINGS=$M \
#     sbatch --array=0-$((M - 1)) --output="$PWD/results/smoke/logs/%x-%A_%a.out" \
#     scripts/slurm/msnav-map.sbatch
#
# Environment: EXPERIMENT, OUTDIR, MSNAV, MSNAV_SET as for msnav-array.sbatch;
#   NUM_MAPPINGS  the experiment's distinct mapping count (never derived from
#                 SLURM_ARRAY_TASK_COUNT, which counts only the current submission)
# Exit code: msnav's (0 mapped, or already there; 1 the mapping failed; 2 usage/config).
set -euo pipefail

fail() { echo "msnav-map: $*" >&2; exit 2; }

: "${EXPERIMENT:?msnav-map: set EXPERIMENT to the experiment YAML}"
: "${OUTDIR:?msnav-map: set OUTDIR to the output directory}"
: "${NUM_MAPPINGS:?msnav-map: set NUM_MAPPINGS to the distinct mapping count (msnav map EXPERIMENT --count)}"
[ -n "${SLURM_ARRAY_TASK_ID:-}" ] || fail "not an array task (submit with --array=0-$((NUM_MAPPINGS - 1)))"
[[ "$NUM_MAPPINGS" =~ ^[1-9][0-9]*$ ]] || fail "NUM_MAPPINGS must be a positive integer, got '$NUM_MAPPINGS'"
[ "$SLURM_ARRAY_TASK_ID" -lt "$NUM_MAPPINGS" ] ||
  fail "array task $SLURM_ARRAY_TASK_ID is outside 0..$((NUM_MAPPINGS - 1))"

read -r -a msnav <<<"${MSNAV:-msnav}"
sets=()
if [ -n "${MSNAV_SET:-}" ]; then
  while IFS= read -r kv; do
    [ -z "$kv" ] || sets+=(--set "$kv")
  done <<<"$MSNAV_SET"
fi
export HDF5_USE_FILE_LOCKING="${HDF5_USE_FILE_LOCKING:-FALSE}"

progress=()
[ -z "${MSNAV_PROGRESS_EVERY:-}" ] || progress=(--progress-every "$MSNAV_PROGRESS_EVERY")

out="$OUTDIR/networks/networks_${SLURM_ARRAY_TASK_ID}.h5"
echo "msnav-map: job ${SLURM_ARRAY_JOB_ID:-?}_${SLURM_ARRAY_TASK_ID} on $(hostname -s):" \
     "mapping $SLURM_ARRAY_TASK_ID/$NUM_MAPPINGS of $EXPERIMENT -> $out" >&2

exec "${msnav[@]}" map "$EXPERIMENT" --out "$out" \
  --shard "$SLURM_ARRAY_TASK_ID/$NUM_MAPPINGS" --threads "${SLURM_CPUS_PER_TASK:-1}" \
  "${sets[@]}" "${progress[@]}"
