#!/usr/bin/env bash
#SBATCH --job-name=msnav-merge
#SBATCH --cpus-per-task=1
# Merges the shards $OUTDIR/shard_0.h5 .. shard_{NUM_SHARDS-1}.h5 of an msnav
# array job into $OUTDIR/merged.h5 (`msnav merge` checks they share one config,
# none missing or duplicated), then writes the analysis report into
# $OUTDIR/report/. Normally submitted by scripts/slurm/submit after the array
# (--dependency=afterok:<array job>); by hand, once every shard is done:
#
#   OUTDIR=$PWD/results/smoke NUM_SHARDS=8 sbatch scripts/slurm/msnav-merge.sbatch
#
# Environment:
#   OUTDIR       directory holding the shards; merged.h5 and report/ go there
#   NUM_SHARDS   how many shards the experiment was split into
#   MSNAV        the msnav command (default: msnav on PATH), may carry words
#   ANALYZE      the analysis command, run as `$ANALYZE merged.h5 --out report`;
#                "none" skips it. Default: scripts/analyze.py of the submit
#                directory, else /opt/msnav/scripts/analyze.py (the image's),
#                else the analysis is skipped with a warning. In a container:
#                ANALYZE="apptainer exec msnav.sif python3 /opt/msnav/scripts/analyze.py"
#   MERGED       output file (default $OUTDIR/merged.h5)
#   REPORT_DIR   report directory (default $OUTDIR/report)
# Exit code: 0 merged (and analysed), 1 a shard is missing or merge/analysis
# failed, 2 usage error.
set -euo pipefail

say() { echo "msnav-merge: $*" >&2; }

: "${OUTDIR:?msnav-merge: set OUTDIR to the directory of the shards}"
: "${NUM_SHARDS:?msnav-merge: set NUM_SHARDS to the total shard count}"
[[ "$NUM_SHARDS" =~ ^[1-9][0-9]*$ ]] || { say "NUM_SHARDS must be a positive integer, got '$NUM_SHARDS'"; exit 2; }
merged="${MERGED:-$OUTDIR/merged.h5}"
report="${REPORT_DIR:-$OUTDIR/report}"
read -r -a msnav <<<"${MSNAV:-msnav}"
export HDF5_USE_FILE_LOCKING="${HDF5_USE_FILE_LOCKING:-FALSE}"

shards=() missing=()
for ((k = 0; k < NUM_SHARDS; k++)); do
  f="$OUTDIR/shard_$k.h5"
  if [ -f "$f" ]; then shards+=("$f"); else missing+=("$k"); fi
done
if [ "${#missing[@]}" -gt 0 ]; then
  say "missing shard(s) ${missing[*]} of $NUM_SHARDS in $OUTDIR; re-run them with" \
      "scripts/slurm/submit ... --shards $NUM_SHARDS --rerun $(IFS=,; echo "${missing[*]}")"
  exit 1
fi

# Merge into a temporary name and rename: merged.h5 is complete or absent.
tmp="$(dirname "$merged")/.$(basename "$merged" .h5).partial.h5"
rm -f "$tmp"
say "merging $NUM_SHARDS shard(s) of $OUTDIR -> $merged"
if ! "${msnav[@]}" merge "$tmp" "${shards[@]}"; then
  rm -f "$tmp"
  say "msnav merge failed"
  exit 1
fi
mv -f "$tmp" "$merged"

if [ -z "${ANALYZE+set}" ]; then
  if [ -n "${SLURM_SUBMIT_DIR:-}" ] && [ -f "$SLURM_SUBMIT_DIR/scripts/analyze.py" ]; then
    ANALYZE="/usr/bin/python3 $SLURM_SUBMIT_DIR/scripts/analyze.py"
  elif [ -f /opt/msnav/scripts/analyze.py ]; then
    ANALYZE="python3 /opt/msnav/scripts/analyze.py"
  else
    ANALYZE=none
    say "warning: no scripts/analyze.py found (set ANALYZE); skipping the analysis"
  fi
fi
if [ "$ANALYZE" = none ] || [ -z "$ANALYZE" ]; then
  say "done: $merged (no analysis)"
  exit 0
fi
read -r -a analyze <<<"$ANALYZE"
say "analysing: ${analyze[*]} $merged --out $report"
export MPLBACKEND="${MPLBACKEND:-Agg}"
if ! "${analyze[@]}" "$merged" --out "$report"; then
  say "analysis failed (the merged file $merged is complete)"
  exit 1
fi
say "done: $merged, report in $report"
