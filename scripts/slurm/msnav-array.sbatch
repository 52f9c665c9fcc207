#!/usr/bin/env bash
#SBATCH --job-name=msnav
#SBATCH --cpus-per-task=1
# One shard of an msnav experiment per array task: task K of an array over
# 0..NUM_SHARDS-1 runs slice K of the task list into $OUTDIR/shard_K.h5.
# Normally submitted by scripts/slurm/submit; by hand:
#
#   EXPERIMENT=$PWD/experiments/smoke.yaml OUTDIR=$PWD/results/smoke NUM_SHARDS=8 \
#     sbatch --array=0-7 --cpus-per-task=4 --output="$PWD/results/smoke/logs/%x-%A_%a.out" \
#     scripts/slurm/msnav-array.sbatch
#
# Re-running one failed shard K alone: the same command with --array=K and the
# SAME NUM_SHARDS (never derived from SLURM_ARRAY_TASK_COUNT, which counts only
# the current submission). msnav resumes: trials already in shard_K.h5 are kept.
#
# Environment (sbatch exports the submitter's environment by default):
#   EXPERIMENT   experiment YAML (absolute path: the job may start elsewhere)
#   OUTDIR       directory for shard_K.h5 (must exist, on a shared file system)
#   NUM_SHARDS   total number of shards N of the whole experiment
#   MSNAV        the msnav command (default: msnav on PATH); may carry words,
#                e.g. MSNAV="apptainer exec /path/msnav.sif msnav"
#   MSNAV_SET    optional `--set key=value` overrides, one per line; every
#                shard (and a re-run) needs the same ones, or merge refuses
#   NUM_MAPPINGS when set, the shard runs on the saved networks
#                $OUTDIR/networks/networks_0.h5 .. networks_{NUM_MAPPINGS-1}.h5
#                (msnav-map.sbatch) instead of mapping its worlds itself
#   MSNAV_PROGRESS_EVERY  seconds between the log's progress lines (default 30)
# Exit code: msnav's (0 all trials finished, 1 a trial failed, 2 usage/config).
set -euo pipefail

fail() { echo "msnav-array: $*" >&2; exit 2; }

: "${EXPERIMENT:?msnav-array: set EXPERIMENT to the experiment YAML}"
: "${OUTDIR:?msnav-array: set OUTDIR to the output directory}"
: "${NUM_SHARDS:?msnav-array: set NUM_SHARDS to the total shard count}"
[ -n "${SLURM_ARRAY_TASK_ID:-}" ] || fail "not an array task (submit with --array=0-$((NUM_SHARDS - 1)))"
[[ "$NUM_SHARDS" =~ ^[1-9][0-9]*$ ]] || fail "NUM_SHARDS must be a positive integer, got '$NUM_SHARDS'"
[ "$SLURM_ARRAY_TASK_ID" -lt "$NUM_SHARDS" ] ||
  fail "array task $SLURM_ARRAY_TASK_ID is outside 0..$((NUM_SHARDS - 1))"

read -r -a msnav <<<"${MSNAV:-msnav}"
sets=()
if [ -n "${MSNAV_SET:-}" ]; then
  while IFS= read -r kv; do
    [ -z "$kv" ] || sets+=(--set "$kv")
  done <<<"$MSNAV_SET"
fi

# Cluster file systems often lack the POSIX locks HDF5 wants by default.
export HDF5_USE_FILE_LOCKING="${HDF5_USE_FILE_LOCKING:-FALSE}"

# Saved networks (msnav map), when the mappings ran first: every file must be there.
networks=()
if [ -n "${NUM_MAPPINGS:-}" ]; then
  [[ "$NUM_MAPPINGS" =~ ^[1-9][0-9]*$ ]] || fail "NUM_MAPPINGS must be a positive integer, got '$NUM_MAPPINGS'"
  for ((k = 0; k < NUM_MAPPINGS; k++)); do
    f="$OUTDIR/networks/networks_$k.h5"
    [ -f "$f" ] || fail "missing network file $f (mapping $k of $NUM_MAPPINGS): run msnav-map.sbatch first"
    networks+=(--networks "$f")
  done
fi

progress=()
[ -z "${MSNAV_PROGRESS_EVERY:-}" ] || progress=(--progress-every "$MSNAV_PROGRESS_EVERY")

out="$OUTDIR/shard_${SLURM_ARRAY_TASK_ID}.h5"
echo "msnav-array: job ${SLURM_ARRAY_JOB_ID:-?}_${SLURM_ARRAY_TASK_ID} on $(hostname -s):" \
     "shard $SLURM_ARRAY_TASK_ID/$NUM_SHARDS of $EXPERIMENT -> $out" >&2

exec "${msnav[@]}" run "$EXPERIMENT" --out "$out" \
  --shard "$SLURM_ARRAY_TASK_ID/$NUM_SHARDS" --threads "${SLURM_CPUS_PER_TASK:-1}" \
  "${sets[@]}" "${networks[@]}" "${progress[@]}"
