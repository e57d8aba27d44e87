#!/usr/bin/python3
"""The in-process run's speed: `rig run EXPERIMENT --in-process` N times per experiment, the record
included, and the median of each measure (docs/experiments.md, "How fast in process").

    rig/run/bench/in_process_bench.py build/release/rig/cli/rig [-n 5] [--out DIR] [EXPERIMENT.yaml ...]

Per run: `process` is the wall time of the whole command (start-up, reading and resolving the
file, building the plant and the controller, the loop, the record written and fsynced, the
summary); `loop+record` is the summary's duration_s (from the run directory's creation to the
summary, the record included). x real time is the simulated time over each. The load average
is printed with each run, since the machine may be shared; the median is what to quote."""
import argparse
import glob
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

DEFAULT = ["rig/experiments/paper-lift.yaml", "rig/experiments/paper-regrasp.yaml",
           "rig/experiments/fault-ft-lost.yaml", "rig/experiments/off-equator-lift.yaml"]


def one_run(rig, experiment, out):
    started = time.monotonic()
    done = subprocess.run([rig, "run", experiment, "--in-process", "--out", out, "--no-progress"],
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    process_s = time.monotonic() - started
    if done.returncode != 0:
        sys.exit(f"{experiment}: rig run exited {done.returncode}: {done.stderr.strip()}")
    summaries = glob.glob(os.path.join(out, "*", "summary.json"))
    if len(summaries) != 1:
        sys.exit(f"{experiment}: expected one run directory in {out}")
    with open(summaries[0]) as f:
        summary = json.load(f)
    return process_s, summary["duration_s"], summary["simulated_s"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("rig", help="the rig command, e.g. build/release/rig/cli/rig")
    parser.add_argument("experiments", nargs="*", default=DEFAULT)
    parser.add_argument("-n", type=int, default=5, help="runs per experiment (default 5)")
    parser.add_argument("--out", help="where the run directories go (default: a temporary directory, removed)")
    args = parser.parse_intermixed_args()
    if args.n < 1:
        sys.exit("-n must be >= 1")
    with tempfile.TemporaryDirectory(prefix="in-process-bench-") as scratch:
        root = args.out or scratch
        print(f"{'experiment':<18} {'run':>3} {'process s':>9} {'x real':>6} {'loop+record s':>13} {'x real':>6} {'load':>5}")
        for experiment in args.experiments:
            name = os.path.splitext(os.path.basename(experiment))[0]
            process, loop, simulated = [], [], 0.0
            for i in range(1, args.n + 1):
                out = os.path.join(root, name, str(i))
                os.makedirs(out, exist_ok=True)
                p, d, simulated = one_run(args.rig, experiment, out)
                process.append(p)
                loop.append(d)
                load = os.getloadavg()[0]
                print(f"{name:<18} {i:>3} {p:>9.3f} {simulated / p:>6.1f} {d:>13.3f} {simulated / d:>6.1f} {load:>5.2f}")
            mp, ml = statistics.median(process), statistics.median(loop)
            print(f"{name:<18} {'med':>3} {mp:>9.3f} {simulated / mp:>6.1f} {ml:>13.3f} {simulated / ml:>6.1f}"
                  f"   ({simulated:.3f} s simulated, median of {args.n})")


if __name__ == "__main__":
    main()
