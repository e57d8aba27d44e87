"""Reading a run directory (docs/run-directory.md) for the report and compare scripts.

Only the Python standard library here, so `rig compare` works without matplotlib.
"""
import csv
import json
import math
import os


class RunError(Exception):
    """A run directory that cannot be read; the message names the file."""


def load_summary(run_dir):
    path = os.path.join(run_dir, "summary.json")
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except FileNotFoundError:
        raise RunError(f"{run_dir}: not a run directory (no summary.json)")
    except json.JSONDecodeError as e:
        raise RunError(f"{path}: not valid JSON: {e}")


def _value(text):
    # Page padding leaves trailing blanks on some lines (see rig/record/line_file.hpp).
    text = text.strip()
    try:
        return float(text)
    except ValueError:
        return text


def load_table(path):
    """A CSV of the run as {column: [values]} (numbers as float, labels as str)."""
    try:
        with open(path, encoding="utf-8", newline="") as f:
            rows = list(csv.reader(f))
    except FileNotFoundError:
        raise RunError(f"{path}: missing")
    if not rows:
        raise RunError(f"{path}: empty (no header)")
    header = [h.strip() for h in rows[0]]
    table = {h: [] for h in header}
    for number, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != len(header):
            raise RunError(f"{path}: line {number} has {len(row)} fields, the header {len(header)}")
        for h, v in zip(header, row):
            table[h].append(_value(v))
    return table


def finite(values):
    return [v for v in values if isinstance(v, float) and math.isfinite(v)]


def fmt(value):
    """How reports print a number: 6 significant digits (report tests compare at 1e-5)."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "-"
        return format(value, ".6g")
    return str(value)


def flat_metrics(summary):
    """The comparable numbers of a summary as an ordered list of (name, value)."""
    out = []
    kind = summary.get("kind")
    for key in ("status", "duration_s", "cycles"):
        if key in summary:
            out.append((key, summary[key]))
    if kind == "optimizer":
        for case in summary.get("cases", []):
            label = f"{case['algorithm']} ({case['representation']}, {case['stopping']})"
            out.append((f"{label} status", case.get("status")))
            out.append((f"{label} iterations", case.get("iterations")))
            out.append((f"{label} final cost", case.get("final_cost")))
            out.append((f"{label} solve time p50 [us]", case.get("solve_time_us", {}).get("p50")))
        return out
    for group, unit in (("force_tracking_error_n", "N"), ("object_position_error_mm", "mm")):
        g = summary.get(group, {})
        for stat in ("max", "rms"):
            if stat in g:
                out.append((f"{group} {stat} [{unit}]", g[stat]))
    gfo = summary.get("gfo", {})
    if gfo:
        out.append(("gfo algorithm", gfo.get("algorithm")))
        for stat in ("p50", "p99", "max"):
            out.append((f"gfo solve time {stat} [us]", gfo.get("solve_time_us", {}).get(stat)))
        for stat in ("mean", "max"):
            out.append((f"gfo iterations {stat}", gfo.get("iterations", {}).get(stat)))
        out.append(("gfo infeasible cycles", gfo.get("infeasible_cycles")))
    if "deadline_misses" in summary:
        out.append(("deadline misses", summary["deadline_misses"]))
    bus = summary.get("bus", {})
    if isinstance(bus, dict):
        for iface, counters in sorted(bus.items()):
            for stat in ("frames", "errors", "drops"):
                out.append((f"bus {iface} {stat}", counters.get(stat)))
    else:  # an in-process run says in words that there was no bus
        out.append(("bus", bus))
    faults = summary.get("faults_injected")
    if faults is not None:
        out.append(("faults injected", len(faults)))
    return out
