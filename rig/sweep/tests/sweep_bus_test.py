#!/usr/bin/python3
"""`rig sweep` with `mode: bus`: each task's `rig run` on a bus of its own, two at once.

Each row of campaign.csv must be its run's summary (the bus counters included), the runs must
have run on the bus (config.yaml's mode, frames counted) and both must complete.

usage: sweep_bus_test.py RIG CAMPAIGN.yaml
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

rig, campaign = sys.argv[1], sys.argv[2]
out = os.path.join(tempfile.mkdtemp(prefix="sweep-bus-"), "bus")
done = subprocess.run([rig, "sweep", campaign, "--out", out, "--workers", "2", "--no-progress"],
                      capture_output=True, text=True, timeout=1500)
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print(f"FAIL: {what}")


check(done.returncode == 0, f"rig sweep: rc {done.returncode}: {done.stderr}")
rows = {r["run"]: r for r in csv.DictReader(open(os.path.join(out, "campaign.csv")))}
places = {r["run"]: r for r in csv.DictReader(open(os.path.join(out, "campaign-runs.csv")))}
check(sorted(rows) == ["0", "1"], f"two rows: {sorted(rows)}")
for run, row in rows.items():
    run_dir = os.path.join(out, places[run]["run_dir"])
    summary = json.load(open(os.path.join(run_dir, "summary.json")))
    config = open(os.path.join(run_dir, "config.yaml")).read()
    check(row["status"] == "completed" == summary["status"], f"run {run} completed: {row['status']}")
    check("mode: bus" in config, f"run {run} ran on the bus")
    frames = [k for k in row if k.startswith("bus.") and k.endswith(".frames") and k.count(".") == 2]
    check(frames and all(int(row[k]) == summary["bus"][k.split(".")[1]]["frames"] > 1000 for k in frames),
          f"run {run}: the bus counters are the summary's: {[(k, row[k]) for k in frames]}")
    check(row["object_position_error_mm.max"] == repr(summary["object_position_error_mm"]["max"]),
          f"run {run}: the object error is the summary's")
if failures:
    print(f"{len(failures)} failure(s); files in {out}")
    sys.exit(1)
print("sweep_bus_test: all passed")
