#!/usr/bin/python3
"""The campaign's own cost: rig sweep's overhead per run, and what a second worker buys.

Runs one campaign of N full in-process paper lifts (11 s simulated each, the record written) on
the embedded local cluster with 1 worker and with 2, and prints per configuration:
- the cluster's start-up (once per sweep, not per run);
- the wall time from the first task given to the last result;
- the time spent inside `rig run` (the child process: start, set-up, the loop, the record),
  summed over the runs, as the tasks measured it;
- the overhead per run with 1 worker: (wall - inside rig run) / N, the scheduling, the task's own
  bookkeeping and the collection; against one lift's own time (inside rig run, mean).

Each with the full record (signals.csv and plant.csv, 43 MB a lift) and with run.record: summary
(summary.json and events.jsonl only).

usage: sweep_bench.py RIG [N]   (N runs, 20 by default; the runs differ by the compliance c)
"""
import os
import re
import subprocess
import sys
import tempfile

rig = sys.argv[1]
n = int(sys.argv[2]) if len(sys.argv) > 2 else 20
here = os.path.dirname(os.path.abspath(__file__))
lift = os.path.normpath(os.path.join(here, "..", "..", "experiments", "paper-lift.yaml"))
tmp = tempfile.mkdtemp(prefix="sweep-bench-")
def write_campaign(record):
    path = os.path.join(tmp, f"bench-{record}.yaml")
    with open(path, "w") as f:
        f.write(f"campaign: bench-{record}\nexperiment: {lift}\nmode: in-process\nset: {{run.record: {record}}}\n"
                f"axes:\n  controller.compliance_m_per_n_s: {{from: 0.0005, to: 0.0015, count: {n}}}\n")
    return path
print(f"sweep_bench: {n} paper lifts in process (11 s simulated each), {os.cpu_count()} cores")
print("| record | workers | cluster up [s] | runs, first task to last result [s] | inside rig run, summed [s] | "
      "one lift inside rig run, mean [s] | overhead per run [s] | overhead / lift |")
print("|---|---|---|---|---|---|---|---|")
walls = {}
for record, workers in (("full", 1), ("full", 2), ("summary", 1), ("summary", 2)):
    out = os.path.join(tmp, f"{record}-w{workers}")
    done = subprocess.run([rig, "sweep", write_campaign(record), "--out", out, "--workers", str(workers), "--no-progress"],
                          capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"sweep_bench: rig sweep failed: {done.stderr}")
    m = re.search(r"cluster up in ([0-9.]+) s; (\d+) runs in ([0-9.]+) s .*; ([0-9.]+) s inside rig run", done.stdout)
    if not m:
        sys.exit(f"sweep_bench: no timing line in {done.stdout!r}")
    up, runs, wall, inside = float(m.group(1)), int(m.group(2)), float(m.group(3)), float(m.group(4))
    walls[record, workers] = wall
    lift_s = inside / runs
    overhead = (wall * workers - inside) / runs
    print(f"| {record} | {workers} | {up:.2f} | {wall:.2f} | {inside:.2f} | {lift_s:.3f} | {overhead:.4f} | "
          f"{100 * overhead / lift_s:.1f} % |")
for record in ("full", "summary"):
    one, two = walls[record, 1], walls[record, 2]
    print(f"\nrun.record: {record}: 2 workers against 1: {one / two:.2f} times as fast ({one:.2f} s -> {two:.2f} s)")
print("(with 2 workers the overhead column also holds the tail, where one worker waits for the other's last run)")
