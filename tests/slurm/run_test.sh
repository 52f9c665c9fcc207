#!/usr/bin/env bash
# The Slurm job-array test (ctest: slurm_job_array, label slurm).
#
# On a real one-node Slurm cluster on localhost (tests/slurm/cluster):
#  1. map first: submits the experiment through scripts/slurm/submit as a map
#     array (one task per world: `msnav map --shard K/2`), a dependent 2-task
#     array of trial shards run on the saved networks (`msnav run --networks`),
#     and the dependent merge and analysis job; all must succeed, and the merged
#     file must equal an unsharded local run of the same experiment, which maps
#     itself (scripts/compare_results.py: /trials, every trajectory and
#     dominant_scale, /maps, /worlds, config).
#  2. failed shard, without the map array (`submit --no-map`: every shard maps its
#     worlds itself): shard 1 fails once on purpose (the msnav command is wrapped
#     the way `apptainer exec IMAGE msnav` would be, and the wrapper exits 1 the
#     first time task 1 runs); the merge job must then never run, a merge-only
#     job must refuse the incomplete shard set, `submit --rerun 1 --no-merge`
#     re-runs that shard alone (NUM_SHARDS stays 2 while Slurm's task count is
#     1), `submit --merge-only` merges, and the result must again equal the
#     unsharded run. Shard 0 starts from step 1's finished file (msnav resumes).
#  3. failed mapping: mapping 1 fails once on purpose (the same kind of wrapper);
#     the shard array and the merge job must never run and no network or shard
#     file may appear, `submit --rerun 1` must refuse while networks_1.h5 is
#     missing, and the whole experiment submitted again (mapping 0 starting from
#     step 1's finished file) must equal the unsharded run.
#
# Environment: MSNAV_BIN (default build/msnav), MSNAV_SLURM_TEST_EXPERIMENT
# (default experiments/smoke.yaml), MSNAV_SLURM_TEST_TIMEOUT (seconds for all
# job waits together, default 300; the local run is not counted), MSNAV_SLURM_TEST_KEEP=1 keeps the work dir,
# MSNAV_SLURM_DIR etc. as for tests/slurm/cluster. Needs root.
# Ends with "slurm: N passed, M failed"; exit 0 only if all passed.
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cluster="$here/cluster"
submit="$root/scripts/slurm/submit"
compare="$root/scripts/compare_results.py"
MSNAV_BIN="${MSNAV_BIN:-$root/build/msnav}"
experiment="${MSNAV_SLURM_TEST_EXPERIMENT:-$root/experiments/smoke.yaml}"
budget="${MSNAV_SLURM_TEST_TIMEOUT:-300}"
python=/usr/bin/python3

passed=0 failed=0
t_start=$SECONDS
log() { echo "[slurm-test +$((SECONDS - t_start))s] $*"; }
finish() {
  echo "slurm: $passed passed, $failed failed"
  [ "$failed" -eq 0 ] && [ "$passed" -gt 0 ]
  exit $?
}
# abort MESSAGE: a precondition failed; nothing ran, which is a failure too.
abort() {
  echo "slurm-test: $*" >&2
  failed=$((failed + 1))
  finish
}

# --- preconditions ----------------------------------------------------------------
[ "$(id -u)" -eq 0 ] || abort "must run as root (the test cluster's daemons need it)"
[ -x "$MSNAV_BIN" ] || abort "MSNAV_BIN=$MSNAV_BIN is not an executable; build msnav first (scripts/build)"
MSNAV_BIN="$(realpath "$MSNAV_BIN")"
"$MSNAV_BIN" run --help 2>/dev/null | grep -q -- '--shard' ||
  abort "$MSNAV_BIN has no 'run --shard': msnav run is not implemented yet"
"$MSNAV_BIN" merge --help >/dev/null 2>&1 || abort "$MSNAV_BIN has no 'merge' command yet"
[ -f "$experiment" ] || abort "no experiment file $experiment"
"$python" -c 'import h5py, numpy' 2>/dev/null || abort "$python lacks h5py/numpy (scripts/setup installs them)"

work="$(mktemp -d "${TMPDIR:-/tmp}/msnav-slurm-test.XXXXXX")" || abort "mktemp failed"
chmod 755 "$work"

# --- the cluster ------------------------------------------------------------------
reused=0
if "$cluster" status >/dev/null 2>&1; then
  reused=1
  log "reusing the test cluster that is already running (it is left running)"
fi
cleanup() {
  local rc=$?
  if [ "$reused" -eq 0 ]; then
    log "stopping the test cluster"
    "$cluster" stop || echo "slurm-test: warning: tests/slurm/cluster stop failed" >&2
  fi
  if [ "$failed" -eq 0 ] && [ "${MSNAV_SLURM_TEST_KEEP:-0}" != 1 ]; then
    rm -rf "$work"
  else
    echo "slurm-test: work dir kept: $work" >&2
  fi
  return "$rc"
}
trap cleanup EXIT
trap 'echo "slurm-test: interrupted" >&2; failed=$((failed + 1)); exit 130' INT TERM HUP

t0=$SECONDS
env_line="$("$cluster" start)" || abort "tests/slurm/cluster start failed"
eval "$env_line"   # export SLURM_CONF=...
log "cluster up in $((SECONDS - t0)) s ($SLURM_CONF)"

deadline=$((SECONDS + budget))

# wait_jobs ID...: until squeue lists none of them (bounded by the test budget).
wait_jobs() {
  local ids
  ids="$(IFS=,; echo "$*")"
  while [ -n "$(squeue -h -j "$ids" -o %i 2>/dev/null)" ]; do
    if [ "$SECONDS" -ge "$deadline" ]; then
      echo "slurm-test: jobs $ids still queued after the ${budget} s budget:" >&2
      squeue -j "$ids" >&2 || true
      return 1
    fi
    sleep 0.5
  done
}

# job_states ID: "TASK STATE EXIT REASON" per job record (TASK - for a plain job).
job_states() {
  scontrol -o show job "$1" 2>/dev/null | awk '{
    task = "-"; state = "?"; code = "?"; reason = "?";
    for (i = 1; i <= NF; i++) {
      split($i, kv, "=");
      if (kv[1] == "ArrayTaskId") task = kv[2];
      else if (kv[1] == "JobState") state = kv[2];
      else if (kv[1] == "ExitCode") code = kv[2];
      else if (kv[1] == "Reason") reason = kv[2];
    }
    print task, state, code, reason }' | sort
}

# expect_states ID EXPECTED: the job's records equal EXPECTED ("TASK STATE EXIT"
# lines, sorted; the reason is not compared).
expect_states() {
  local got
  got="$(job_states "$1" | awk '{print $1, $2, $3}')"
  if [ "$got" != "$2" ]; then
    echo "slurm-test: job $1: expected" >&2; echo "$2" | sed 's/^/    /' >&2
    echo "  got" >&2; job_states "$1" | sed 's/^/    /' >&2
    return 1
  fi
}

# submit_ids ARGS...: runs scripts/slurm/submit, sets array_job_id / merge_job_id.
submit_ids() {
  local out
  map_job_id="" array_job_id="" merge_job_id=""
  out="$("$submit" "$@")" || { echo "slurm-test: submit $* failed" >&2; return 1; }
  map_job_id="$(sed -n 's/^map_job_id=//p' <<<"$out")"
  array_job_id="$(sed -n 's/^array_job_id=//p' <<<"$out")"
  merge_job_id="$(sed -n 's/^merge_job_id=//p' <<<"$out")"
  log "submitted: ${out//$'\n'/ }"
}

show_logs() {
  local f
  for f in "$1"/logs/*.out; do
    [ -f "$f" ] || continue
    echo "----- $f" >&2
    tail -n 15 "$f" >&2
  done
}

compare_to_local() {
  "$python" "$compare" "$1" "$work/local.h5" --maps \
    --attr task_count --attr shard_index --attr shard_count --attr config_yaml
}

# expect_dependency_cancelled ID: a job whose afterok can no longer be met ends
# CANCELLED: Slurm cancels it (kill_invalid_depend in the test cluster); a cluster
# without it leaves it pending, so cancel it.
expect_dependency_cancelled() {
  local t=0
  while job_states "$1" | awk '{print $2}' | grep -q PENDING && [ "$t" -lt 20 ]; do
    sleep 0.5; t=$((t + 1))
  done
  if job_states "$1" | awk '{print $2}' | grep -q PENDING; then
    log "job $1 still pending ($(job_states "$1" | awk '{print $4}' | head -1)); cancelling it"
    scancel "$1"
    wait_jobs "$1" || return 1
  fi
  local got
  got="$(job_states "$1" | awk '{print $2}' | sort -u)"
  [ "$got" = CANCELLED ] || { echo "slurm-test: job $1 ended '$got', expected CANCELLED" >&2; return 1; }
}

pass() { passed=$((passed + 1)); log "PASS: $*"; }
fail() { failed=$((failed + 1)); log "FAIL: $*"; }

export MSNAV="$MSNAV_BIN"
export MSNAV_PROGRESS_EVERY=1

# --- 1. array + dependent merge and analysis -------------------------------------
scenario1() {
  local out="$work/array"
  submit_ids "$experiment" --shards 2 --out "$out" --cpus-per-task 1 || return 1
  [ -n "$map_job_id" ] && [ -n "$array_job_id" ] && [ -n "$merge_job_id" ] ||
    { echo "slurm-test: submit printed no job ids" >&2; return 1; }
  wait_jobs "$map_job_id" "$array_job_id" "$merge_job_id" || return 1
  log "map job $map_job_id, array job $array_job_id and merge job $merge_job_id done"
  expect_states "$map_job_id" $'0 COMPLETED 0:0\n1 COMPLETED 0:0' || { show_logs "$out"; return 1; }
  [ -f "$out/networks/networks_0.h5" ] && [ -f "$out/networks/networks_1.h5" ] ||
    { echo "slurm-test: network files missing in $out/networks" >&2; ls -la "$out" "$out/networks" >&2; return 1; }
  expect_states "$array_job_id" $'0 COMPLETED 0:0\n1 COMPLETED 0:0' || { show_logs "$out"; return 1; }
  expect_states "$merge_job_id" '- COMPLETED 0:0' || { show_logs "$out"; return 1; }
  [ -f "$out/shard_0.h5" ] && [ -f "$out/shard_1.h5" ] && [ -f "$out/merged.h5" ] ||
    { echo "slurm-test: shard or merged files missing in $out" >&2; ls -la "$out" >&2; return 1; }
  if [ -f "$root/scripts/analyze.py" ] && [ ! -f "$out/report/report.md" ]; then
    echo "slurm-test: the merge job wrote no report ($out/report/report.md)" >&2; show_logs "$out"; return 1
  fi
  # The logs show progress: a line per mapping, a line per task and the board's
  # progress lines (MSNAV_PROGRESS_EVERY, exported below, is 1 s here).
  local map_log
  map_log="$(ls "$out"/logs/*-"${map_job_id}"_0.out)"
  local shard_logs=("$out"/logs/*-"${array_job_id}"_*.out)
  grep -q '^\[1/1\] mapped ' "$map_log" ||
    { echo "slurm-test: $map_log has no line for its mapping" >&2; show_logs "$out"; return 1; }
  grep -Eq '^\[[0-9]+/[0-9]+\] [0-9]+ steps/s, elapsed ' "$map_log" "${shard_logs[@]}" ||
    { echo "slurm-test: no progress line in the map or shard logs" >&2; show_logs "$out"; return 1; }
  grep -Eq '^\[[0-9]+/[0-9]+\] .* trial [0-9]+: ' "${shard_logs[@]}" ||
    { echo "slurm-test: the shard logs have no line per task" >&2; show_logs "$out"; return 1; }

  local t0=$SECONDS
  "$MSNAV_BIN" run "$experiment" --out "$work/local.h5" --threads 2 --quiet ||
    { echo "slurm-test: the local unsharded run failed" >&2; return 1; }
  log "local unsharded run took $((SECONDS - t0)) s"
  deadline=$((deadline + SECONDS - t0))   # the budget is for job waits only
  compare_to_local "$out/merged.h5"
}

# make_flaky SUBCOMMAND: sets MSNAV to msnav wrapped the way "apptainer exec IMAGE
# msnav" would be (a command of several words), by a wrapper that fails array task 1
# of `msnav SUBCOMMAND` once (while its marker file exists) and otherwise runs msnav.
# Declare MSNAV local first: the caller's own scenario then uses it.
make_flaky() {
  cat >"$work/flaky-$1" <<EOF
#!/usr/bin/env bash
marker="\$(dirname "\$0")/fail-$1-1-once"
if [ "\$2" = $1 ] && [ "\${SLURM_ARRAY_TASK_ID:-}" = 1 ] && rm "\$marker" 2>/dev/null; then
  echo "flaky: failing array task 1 of msnav $1 on purpose" >&2
  exit 1
fi
exec "\$@"
EOF
  chmod +x "$work/flaky-$1"
  touch "$work/fail-$1-1-once"
  MSNAV="$work/flaky-$1 $MSNAV_BIN"
  export MSNAV
}

# --- 2. one shard fails, is re-run alone, then merged -----------------------------
scenario2() {
  local out="$work/rerun"
  mkdir -p "$out"
  # Shard 0 as step 1 left it: its task re-runs the same command, which resumes
  # a finished file at once (and so tests that too).
  cp "$work/array/shard_0.h5" "$out/shard_0.h5"
  local MSNAV
  make_flaky run

  submit_ids "$experiment" --shards 2 --out "$out" --no-analyze --no-map || return 1
  [ -z "$map_job_id" ] || { echo "slurm-test: --no-map submitted a map job" >&2; return 1; }
  local first_merge="$merge_job_id"
  wait_jobs "$array_job_id" || return 1
  expect_states "$array_job_id" $'0 COMPLETED 0:0\n1 FAILED 1:0' || { show_logs "$out"; return 1; }
  expect_dependency_cancelled "$first_merge" || return 1
  expect_states "$first_merge" '- CANCELLED 0:0' || return 1
  [ ! -e "$out/shard_1.h5" ] && [ ! -e "$out/merged.h5" ] ||
    { echo "slurm-test: shard_1.h5 or merged.h5 exists after the failure" >&2; return 1; }
  log "task 1 failed, merge job $first_merge cancelled, as expected"

  # A merge of the incomplete set must fail and say what is missing.
  submit_ids --shards 2 --out "$out" --merge-only --no-analyze || return 1
  wait_jobs "$merge_job_id" || return 1
  expect_states "$merge_job_id" '- FAILED 1:0' || { show_logs "$out"; return 1; }
  grep -q 'missing shard(s) 1 of 2' "$out"/logs/*-"$merge_job_id".out ||
    { echo "slurm-test: the merge of an incomplete set did not name shard 1" >&2; show_logs "$out"; return 1; }
  [ ! -e "$out/merged.h5" ] || { echo "slurm-test: merged.h5 written from an incomplete set" >&2; return 1; }

  submit_ids "$experiment" --shards 2 --out "$out" --rerun 1 --no-merge --no-map || return 1
  [ -z "$merge_job_id" ] || { echo "slurm-test: --no-merge submitted a merge job" >&2; return 1; }
  wait_jobs "$array_job_id" || return 1
  expect_states "$array_job_id" '1 COMPLETED 0:0' || { show_logs "$out"; return 1; }
  log "shard 1 re-run alone (job $array_job_id)"

  submit_ids --shards 2 --out "$out" --merge-only --no-analyze || return 1
  wait_jobs "$merge_job_id" || return 1
  expect_states "$merge_job_id" '- COMPLETED 0:0' || { show_logs "$out"; return 1; }
  compare_to_local "$out/merged.h5"
}

# --- 3. one mapping fails; the whole experiment submitted again completes ---------
scenario3() {
  local out="$work/remap"
  mkdir -p "$out/networks"
  # Mapping 0 as step 1 left it: its task finds the finished file and exits at once.
  cp "$work/array/networks/networks_0.h5" "$out/networks/networks_0.h5"
  local MSNAV
  make_flaky map

  submit_ids "$experiment" --shards 2 --out "$out" --no-analyze || return 1
  wait_jobs "$map_job_id" || return 1
  expect_states "$map_job_id" $'0 COMPLETED 0:0\n1 FAILED 1:0' || { show_logs "$out"; return 1; }
  # Nothing after a failed mapping runs: the shards and the merge wait on afterok.
  expect_dependency_cancelled "$array_job_id" || return 1
  expect_dependency_cancelled "$merge_job_id" || return 1
  [ ! -e "$out/networks/networks_1.h5" ] && [ -z "$(ls "$out"/shard_*.h5 2>/dev/null)" ] ||
    { echo "slurm-test: a network or shard file exists after the failed mapping" >&2; ls -la "$out" "$out/networks" >&2; return 1; }
  # --rerun runs shards on saved networks, so it refuses while one is missing.
  local err
  if err="$("$submit" "$experiment" --shards 2 --out "$out" --rerun 1 2>&1)"; then
    echo "slurm-test: --rerun was accepted with networks_1.h5 missing" >&2; return 1
  fi
  grep -q 'networks_1.h5 is missing' <<<"$err" ||
    { echo "slurm-test: --rerun's refusal did not name networks_1.h5: $err" >&2; return 1; }
  log "mapping 1 failed, the shards and the merge were cancelled, --rerun refused, as expected"

  # The documented recovery: submit the whole experiment again.
  submit_ids "$experiment" --shards 2 --out "$out" --no-analyze || return 1
  wait_jobs "$map_job_id" "$array_job_id" "$merge_job_id" || return 1
  expect_states "$map_job_id" $'0 COMPLETED 0:0\n1 COMPLETED 0:0' || { show_logs "$out"; return 1; }
  expect_states "$array_job_id" $'0 COMPLETED 0:0\n1 COMPLETED 0:0' || { show_logs "$out"; return 1; }
  expect_states "$merge_job_id" '- COMPLETED 0:0' || { show_logs "$out"; return 1; }
  compare_to_local "$out/merged.h5"
}

log "experiment $experiment, msnav $MSNAV_BIN, work dir $work, budget ${budget} s"
if scenario1; then
  pass "map array + dependent 2-task array on the saved networks + merge/analysis equals the unsharded run"
  if (scenario2); then
    pass "failed shard re-run alone (--rerun 1), then --merge-only, equals the unsharded run"
  else
    fail "failed-shard path"
  fi
  if (scenario3); then
    pass "failed mapping: shards and merge cancelled, --rerun refused; the experiment submitted again equals the unsharded run"
  else
    fail "failed-mapping path"
  fi
else
  fail "map array + 2-task array on the saved networks + merge/analysis"
  log "skipping the failed-shard path (it needs the unsharded run of step 1)"
  failed=$((failed + 1))
fi
log "total $((SECONDS - t_start)) s"
finish
