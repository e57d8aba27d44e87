#!/usr/bin/python3
"""rig compare RUN_A RUN_B: two runs' metrics side by side, as a Markdown table on stdout."""
import argparse
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree, which rig runs from

import runlib


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("run_a")
    parser.add_argument("run_b")
    parser.add_argument("--out", help="also write the table to this file")
    args = parser.parse_args()
    a = runlib.load_summary(args.run_a)
    b = runlib.load_summary(args.run_b)
    metrics_a = runlib.flat_metrics(a)
    metrics_b = dict(runlib.flat_metrics(b))
    names = [n for n, _ in metrics_a] + [n for n in metrics_b if n not in dict(metrics_a)]
    values_a = dict(metrics_a)
    lines = [f"# rig compare", "",
             f"- A: `{args.run_a}` ({a.get('experiment')}, {a.get('kind')}, {a.get('status')})",
             f"- B: `{args.run_b}` ({b.get('experiment')}, {b.get('kind')}, {b.get('status')})", "",
             "| metric | A | B | B - A |", "|---|---|---|---|"]
    for name in names:
        va, vb = values_a.get(name), metrics_b.get(name)
        diff = "-"
        if isinstance(va, (int, float)) and isinstance(vb, (int, float)) and not isinstance(va, bool) \
                and not isinstance(vb, bool):
            diff = runlib.fmt(vb - va)
        lines.append(f"| {name} | {runlib.fmt(va)} | {runlib.fmt(vb)} | {diff} |")
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(text)
    return 0


if __name__ == "__main__":
    runlib.run_main("rig compare", main)
