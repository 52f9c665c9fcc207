#!/usr/bin/python3
"""Runs `scripts/bench --quick` and checks that its output is one JSON document with
every figure present and positive. Prints a closing 'N passed, N failed' line."""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
STRATEGIES = ["small", "medium", "large", "multiscale"]
COMPONENTS = ["scan", "physics_step", "bvc", "place_cells", "adjacency", "preplay", "decision"]


def main():
    proc = subprocess.run([os.path.join(ROOT, "scripts", "bench"), "--quick"], capture_output=True, text=True)
    failures = []
    if proc.returncode != 0:
        print(proc.stderr, file=sys.stderr)
        failures.append(f"scripts/bench exited {proc.returncode}")
        doc = {}
    else:
        try:
            doc = json.loads(proc.stdout)
        except json.JSONDecodeError as e:
            failures.append(f"output is not JSON: {e}")
            doc = {}

    def positive(path, value):
        if not isinstance(value, (int, float)) or isinstance(value, bool) or not value > 0:
            failures.append(f"{path} = {value!r}, expected a positive number")

    checks = 0
    for s in STRATEGIES:
        for kind in ("trial_steps_per_s", "mapping_steps_per_s"):
            checks += 1
            positive(f"steps_per_second.{s}.{kind}", doc.get("steps_per_second", {}).get(s, {}).get(kind))
    for c in COMPONENTS:
        checks += 1
        positive(f"component_median_us.{c}", doc.get("component_median_us", {}).get(c))
    for key in ("explore_step", "decision", "dense_explore_step", "dense_decision"):
        for s in STRATEGIES:
            checks += 1
            positive(f"model_median_us.{key}.{s}", doc.get("model_median_us", {}).get(key, {}).get(s))
    checks += 1
    positive("multiscale_agent_peak_rss_mib", doc.get("multiscale_agent_peak_rss_mib"))
    for key in ("wall_s_1_thread", "wall_s_2_threads", "speedup_2_over_1"):
        checks += 1
        positive(f"smoke.{key}", doc.get("smoke", {}).get(key))
    for key in ("cpu", "system"):
        checks += 1
        if not doc.get("machine", {}).get(key):
            failures.append(f"machine.{key} missing")
    checks += 1
    positive("machine.cores", doc.get("machine", {}).get("cores"))
    for key in ("compiler", "git_commit"):
        checks += 1
        if not doc.get(key) or doc.get(key) == "unknown":
            failures.append(f"{key} missing")
    for f in failures:
        print("FAIL:", f)
    print(f"bench: {checks - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
