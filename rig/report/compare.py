#!/usr/bin/python3
"""rig compare RUN... | CAMPAIGN_DIR: runs' metrics side by side, as a Markdown table on stdout.

Two runs: A, B and B - A. More runs: one column each. A campaign directory (rig sweep) stands for
its runs, each labelled by its parameters (campaign.csv), in the campaign's order.
"""
import argparse
import csv
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree, which rig runs from

import runlib


def expand(paths):
    """(label, run directory) for every argument; a campaign directory gives its finished runs."""
    runs = []
    for path in paths:
        table = os.path.join(path, "campaign-runs.csv")
        if not os.path.isfile(os.path.join(path, "campaign.csv")):
            runs.append(("", path))
            continue
        params = {}
        rows = list(csv.DictReader(runlib.read_text(os.path.join(path, "campaign.csv")).splitlines()))
        head = list(rows[0]) if rows else []
        keys = head[head.index("id") + 1:head.index("status")] if "id" in head and "status" in head else []
        for r in rows:
            params[r["run"]] = ", ".join(f"{k}={r[k]}" for k in keys)
        for r in csv.DictReader(runlib.read_text(table).splitlines()):
            if r.get("run_dir"):
                runs.append((f"run {r['run']} ({params.get(r['run'], '')})", os.path.join(path, r["run_dir"])))
        if not rows:
            raise runlib.RunError(f"{path}/campaign.csv: no runs")
    return runs


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--out", help="also write the table to this file")
    args = parser.parse_args()
    runs = expand(args.runs)
    if len(runs) < 2:
        raise runlib.RunError(f"{args.runs[0]}: one run has nothing to compare with: give two or more runs, or a "
                              "campaign directory of two or more")
    summaries = [runlib.load_summary(d) for _, d in runs]
    metrics = [dict(runlib.flat_metrics(s)) for s in summaries]
    names = []
    for s in summaries:
        for n, _ in runlib.flat_metrics(s):
            if n not in names:
                names.append(n)
    lines = ["# rig compare", ""]
    if len(runs) == 2:
        (_, a_dir), (_, b_dir) = runs
        a, b = summaries
        lines += [f"- A: `{a_dir}` ({a.get('experiment')}, {a.get('kind')}, {a.get('status')})",
                  f"- B: `{b_dir}` ({b.get('experiment')}, {b.get('kind')}, {b.get('status')})", "",
                  "| metric | A | B | B - A |", "|---|---|---|---|"]
        for name in names:
            va, vb = metrics[0].get(name), metrics[1].get(name)
            diff = "-"
            if isinstance(va, (int, float)) and isinstance(vb, (int, float)) and not isinstance(va, bool) \
                    and not isinstance(vb, bool):
                diff = runlib.fmt(vb - va)
            lines.append(f"| {name} | {runlib.fmt(va)} | {runlib.fmt(vb)} | {diff} |")
    else:
        for i, ((label, d), s) in enumerate(zip(runs, summaries)):
            lines.append(f"- {i + 1}: {label + ' ' if label else ''}`{d}` ({s.get('experiment')}, {s.get('status')})")
        lines += ["", "| metric | " + " | ".join(str(i + 1) for i in range(len(runs))) + " |",
                  "|---" * (len(runs) + 1) + "|"]
        for name in names:
            lines.append(f"| {name} | " + " | ".join(runlib.fmt(m.get(name)) for m in metrics) + " |")
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(text)
    return 0


if __name__ == "__main__":
    runlib.run_main("rig compare", main)
