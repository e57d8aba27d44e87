#!/usr/bin/python3
"""rig run / report / compare end to end.

usage: rig_cli_test.py RIG SYNTHETIC_RUN EXPERIMENTS_DIR REFERENCE_CASES_JSON

Expected forces come from the optimizer's independent numpy/cvxopt fixtures
(controllers/gfo/tests/data/gfo_reference_cases.json, case "paper"), not from rig.
"""
import csv
import hashlib
import json
import math
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile

RIG, SYNTHETIC, EXPERIMENTS, REFERENCE = sys.argv[1:5]
ALGORITHMS = ["dikin-euclidean", "dikin-riemannian", "newton-estimated", "newton-recursive", "interior-point",
              "dual-newton"]
PAPER_TABLE_III = {"dikin-euclidean": 5, "dikin-riemannian": 2, "newton-estimated": 6, "newton-recursive": 2,
                   "interior-point": 2}
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def run(*args, expect=0, env=None):
    result = subprocess.run([RIG, *args], capture_output=True, text=True, timeout=300, env=env)
    check(result.returncode == expect,
          f"rig {' '.join(args)}: exit {result.returncode}, expected {expect}\n{result.stdout}\n{result.stderr}")
    return result


def run_dirs(out):
    return sorted(os.path.join(out, d) for d in os.listdir(out)) if os.path.isdir(out) else []


def tree_digest(path):
    h = hashlib.sha256()
    for root, _, files in sorted(os.walk(path)):
        for name in sorted(files):
            with open(os.path.join(root, name), "rb") as f:
                h.update(name.encode() + f.read())
    return h.hexdigest()


def close(a, b, tol):
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def md_table_rows(text, columns):
    rows = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        header = cells[0] in ("algorithm", "metric")
        if line.startswith("|") and len(cells) == columns and not set(cells[0]) <= set("-") and not header:
            rows.append(cells)
    return rows


def check_png(path):
    check(os.path.isfile(path), f"missing figure {path}")
    if not os.path.isfile(path):
        return
    with open(path, "rb") as f:
        head = f.read(8)
    check(head == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG header")
    check(os.path.getsize(path) > 10000, f"{path}: only {os.path.getsize(path)} bytes")


def whole_csv(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    check(text.endswith("\n"), f"{path}: truncated last line")
    rows = list(csv.reader(text.splitlines()))
    width = len(rows[0])
    for i, row in enumerate(rows):
        check(len(row) == width, f"{path}: line {i + 1} has {len(row)} fields, not {width}")
    header = [h.strip() for h in rows[0]]
    return [dict(zip(header, [c.strip() for c in row])) for row in rows[1:]]


tmp = tempfile.mkdtemp(prefix="rig-cli-test-")
try:
    out = os.path.join(tmp, "runs")
    simulation = os.path.join(EXPERIMENTS, "paper-simulation.yaml")

    # --- rig run paper-simulation ---------------------------------------------------------
    run("run", simulation, "--out", out)
    dirs = run_dirs(out)
    check(len(dirs) == 1, f"expected one run directory, found {dirs}")
    first = dirs[0]
    check(os.path.basename(first).startswith("paper-simulation-"), f"run directory name {first}")
    for name in ("summary.json", "config.yaml", "events.jsonl", "iterations.csv"):
        check(os.path.isfile(os.path.join(first, name)), f"{first}: no {name}")
    summary = json.load(open(os.path.join(first, "summary.json")))
    check(summary["status"] == "completed", f"status {summary['status']}")
    check(summary["experiment"] == "paper-simulation", "experiment name")
    reference = {c["name"]: c for c in json.load(open(REFERENCE))}["paper"]["expected"]
    cases = {(c["algorithm"], c["representation"], c["stopping"]): c for c in summary["cases"]}
    check(len(cases) == 6 * 2 * 2, f"{len(cases)} cases, expected 24")
    for algorithm in ALGORITHMS:
        for rep in ("hhm", "bhm"):
            for stopping in ("paper", "tight"):
                case = cases.get((algorithm, rep, stopping))
                if case is None:
                    check(False, f"no case {algorithm} {rep} {stopping}")
                    continue
                label = f"{algorithm}/{rep}/{stopping}"
                check(case["status"] == "optimal", f"{label}: status {case['status']}")
                expected = reference[rep]
                # The optimum is a lower bound on the cost of every admissible force.
                check(case["final_cost"] >= expected["objective"] - 1e-9, f"{label}: cost below the optimum")
                if stopping == "tight":
                    check(close(case["final_cost"], expected["objective"], 1e-9),
                          f"{label}: cost {case['final_cost']} vs reference {expected['objective']}")
                    for i, contact in enumerate(expected["contacts"]):
                        got = case["forces"][i]["contact_frame_n"]
                        for a in range(3):
                            check(abs(got[a] - contact["x"][a]) <= 1e-7,
                                  f"{label}: finger {i + 1} x{a + 1} = {got[a]}, reference {contact['x'][a]}")
                        obj = case["forces"][i]["object_frame_n"]
                        for a in range(3):
                            check(abs(obj[a] - contact["force"][a]) <= 1e-7,
                                  f"{label}: finger {i + 1} object-frame force {obj} vs {contact['force']}")
    check(summary["paper_table_iii_iterations"] == PAPER_TABLE_III, "paper Table III values")

    rows = whole_csv(os.path.join(first, "iterations.csv"))
    for key, case in cases.items():
        mine = [r for r in rows if (r["algorithm"], r["representation"], r["stopping"]) == key]
        check(len(mine) == case["iterations"] + 1, f"{key}: {len(mine)} rows for {case['iterations']} iterations")
        if mine:
            last = mine[-1]
            check(close(float(last["cost"]), case["final_cost"], 1e-12), f"{key}: last row cost")
            for i in range(3):
                check(close(float(last[f"finger{i + 1}_force_z_n"]), case["forces"][i]["contact_frame_n"][2], 1e-12),
                      f"{key}: last row finger {i + 1} normal force")
            check([int(float(r["iteration"])) for r in mine] == list(range(len(mine))), f"{key}: iteration numbers")
            costs = [float(r["cost"]) for r in mine]
            if key[0] != "dual-newton" and len(costs) > 1:
                # The initial point is not the optimum, and (Theorem 3) Algorithms 1-4 lower Phi
                # at every iteration.
                check(costs[0] > costs[-1] + 1e-6, f"{key}: the initial cost {costs[0]} is not above the final")
                if key[0] != "interior-point":
                    check(all(b <= a + 1e-12 * abs(a) for a, b in zip(costs, costs[1:])),
                          f"{key}: cost rose during the iterations {costs}")
    # Algorithm 4's inner recursion (Fig. 12): for every outer step a sequence from alpha = 0 up to
    # the step iterations.csv says was taken (docs/gfo.md: Algorithm 4 never halves it here).
    recursion = whole_csv(os.path.join(first, "step_recursion.csv"))
    check({r["algorithm"] for r in recursion} == {"newton-recursive"}, "step_recursion.csv: other algorithms")
    for key, case in cases.items():
        if key[0] != "newton-recursive":
            continue
        mine = [r for r in rows if (r["algorithm"], r["representation"], r["stopping"]) == key]
        for k in range(case["iterations"]):
            terms = [r for r in recursion if (r["representation"], r["stopping"]) == key[1:]
                     and int(float(r["iteration"])) == k]
            alphas = [float(r["alpha"]) for r in terms]
            check(len(terms) >= 2 and int(float(terms[0]["inner"])) == -1 and alphas[0] == 0.0,
                  f"{key} step {k}: the recursion does not start at alpha(-1) = 0")
            check(all(b >= a for a, b in zip(alphas, alphas[1:])), f"{key} step {k}: alpha fell {alphas}")
            check(close(alphas[-1], float(mine[k]["step"]), 1e-12),
                  f"{key} step {k}: the recursion ends at {alphas[-1]}, the step taken was {mine[k]['step']}")
    with open(os.path.join(first, "events.jsonl")) as f:
        events = [json.loads(line) for line in f]
    check(len(events) == 24 + 2, f"{len(events)} events")
    check("paper-simulation" in open(os.path.join(first, "config.yaml")).read(), "config.yaml content")

    # --- a second run never overwrites the first ----------------------------------------
    digest = tree_digest(first)
    run("run", simulation, "--out", out)
    dirs = run_dirs(out)
    check(len(dirs) == 2, f"after a second run: {dirs}")
    check(tree_digest(first) == digest, "the second run changed the first run's files")
    second = [d for d in dirs if d != first][0] if len(dirs) == 2 else first

    # --- refusals ------------------------------------------------------------------------
    r = run("run", simulation, "--out", first, expect=1)
    check("existing run directory" in r.stderr, f"--out a run: {r.stderr}")
    check(tree_digest(first) == digest, "a refused run changed the first run's files")
    text = open(simulation).read()
    bad_cases = [
        (text.replace("stopping: [paper, tight]", "stopping: [paper, loose]"), "optimizer.stopping[1]"),
        (text.replace("radius_m: 0.110", "radius_m: -1"), "grasp.radius_m"),
        (text.replace("  dikin_norm: g", "  dikin_nrom: g"), "optimizer.dikin_nrom"),
        (text.replace("mu: 0.5, model: pcwf}\n    - {u_deg: 0, v_deg: 0", "mu: zero, model: pcwf}\n    - {u_deg: 0, v_deg: 0"),
         "grasp.contacts[0].mu"),
        (text.replace("contacts:\n", "contacts: [\n", 1), "not valid YAML"),
    ]
    for i, (content, key) in enumerate(bad_cases):
        path = os.path.join(tmp, f"bad{i}.yaml")
        with open(path, "w") as f:
            f.write(content)
        r = run("run", path, "--out", out, expect=1)
        check(key in r.stderr and path in r.stderr, f"bad config {i}: message should name {key} and the file: {r.stderr}")
    check(len(run_dirs(out)) == 2, "a bad configuration made a run directory")

    # --- rig report on the simulation ------------------------------------------------------
    r = run("report", first)
    report_dir = os.path.join(first, "report")
    for (algorithm, rep, stopping) in cases:
        if algorithm in ("dikin-euclidean", "dikin-riemannian", "newton-estimated", "newton-recursive",
                         "interior-point"):
            conv, forces = {"dikin-euclidean": (4, 5), "dikin-riemannian": (6, 7), "newton-estimated": (8, 9),
                            "newton-recursive": (10, 11), "interior-point": (13, 14)}[algorithm]
            check_png(os.path.join(report_dir, f"fig{conv:02d}-convergence-{algorithm}-{rep}-{stopping}.png"))
            check_png(os.path.join(report_dir, f"fig{forces:02d}-forces-{algorithm}-{rep}-{stopping}.png"))
        else:
            check_png(os.path.join(report_dir, f"extra-convergence-{algorithm}-{rep}-{stopping}.png"))
            check_png(os.path.join(report_dir, f"extra-forces-{algorithm}-{rep}-{stopping}.png"))
    for rep in ("hhm", "bhm"):
        for stopping in ("paper", "tight"):
            check_png(os.path.join(report_dir, f"fig12-step-recursion-{rep}-{stopping}.png"))
    md = open(os.path.join(report_dir, "report.md")).read()
    table = md_table_rows(md, 9)
    check(len(table) == 24, f"report.md: {len(table)} algorithm rows")
    for cells in table:
        case = cases[(cells[0], cells[1], cells[2])]
        check(cells[3] == case["status"], f"report.md status {cells}")
        check(int(cells[4]) == case["iterations"], f"report.md iterations {cells}")
        check(cells[5] == str(PAPER_TABLE_III.get(cells[0], "-")), f"report.md Table III {cells}")
        check(close(float(cells[6]), case["final_cost"], 1e-5), f"report.md cost {cells}")
        check(close(float(cells[7]), case["solve_time_us"]["p50"], 1e-5), f"report.md time {cells}")
    for image in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md):
        check(os.path.isfile(os.path.join(report_dir, image)), f"report.md links a missing figure {image}")

    # --- synthetic manipulation runs: the lift and regrasp figures ------------------------
    synthetic_out = os.path.join(tmp, "synthetic")
    lift = subprocess.run([SYNTHETIC, synthetic_out, "lift"], capture_output=True, text=True, check=True).stdout.strip()
    regrasp = subprocess.run([SYNTHETIC, synthetic_out, "regrasp"], capture_output=True, text=True,
                             check=True).stdout.strip()
    for run_dir, figures in ((lift, ["fig15-finger-z-forces.png", "fig19-object-trajectory.png"]),
                             (regrasp, ["fig15-finger-z-forces.png", "fig19-object-trajectory.png",
                                        "fig16-finger1-contact-coordinates.png",
                                        "fig17-finger2-contact-coordinates.png",
                                        "fig18-finger3-contact-coordinates.png"])):
        run("report", run_dir)
        written = sorted(f for f in os.listdir(os.path.join(run_dir, "report")) if f.endswith(".png"))
        check(written == sorted(figures), f"{run_dir}: figures {written}, expected {sorted(figures)}")
        for name in figures:
            check_png(os.path.join(run_dir, "report", name))
        s = json.load(open(os.path.join(run_dir, "summary.json")))
        # The summary's force metrics recomputed here from signals.csv (t >= 0.5 s, all fingers).
        signals = whole_csv(os.path.join(run_dir, "signals.csv"))
        check(len(signals) == s["cycles"] == 2000, f"{run_dir}: {len(signals)} rows, {s['cycles']} cycles")
        errors = []
        for row in signals:
            if float(row["time_s"]) >= 0.5:
                for f in (1, 2, 3):
                    errors.append(math.sqrt(sum((float(row[f"finger{f}_force_desired_{a}_n"]) -
                                                 float(row[f"finger{f}_force_{a}_n"])) ** 2 for a in "xyz")))
        check(close(max(errors), s["force_tracking_error_n"]["max"], 1e-12), "force error max vs signals.csv")
        check(close(math.sqrt(sum(e * e for e in errors) / len(errors)), s["force_tracking_error_n"]["rms"], 1e-9),
              "force error rms vs signals.csv")
        md = open(os.path.join(run_dir, "report", "report.md")).read()
        metrics = {cells[0]: cells[1] for cells in md_table_rows(md, 2)}
        expected = {
            "force_tracking_error_n max [N]": s["force_tracking_error_n"]["max"],
            "force_tracking_error_n rms [N]": s["force_tracking_error_n"]["rms"],
            "object_position_error_mm max [mm]": s["object_position_error_mm"]["max"],
            "object_position_error_mm rms [mm]": s["object_position_error_mm"]["rms"],
            "gfo solve time p50 [us]": s["gfo"]["solve_time_us"]["p50"],
            "gfo solve time p99 [us]": s["gfo"]["solve_time_us"]["p99"],
            "gfo iterations mean": s["gfo"]["iterations"]["mean"],
            "deadline misses": s["deadline_misses"],
            "bus vcan1 drops": s["bus"]["vcan1"]["drops"],
        }
        for name, value in expected.items():
            check(name in metrics and close(float(metrics[name]), value, 1e-5),
                  f"{run_dir}: report.md {name} = {metrics.get(name)}, summary {value}")
        check(s["deadline_misses"] == 1, "synthetic deadline misses")
        # Graded against plant.csv's truth (by hand from synthetic_run.cpp: the truth lags the
        # desired height by 0.3 (1 - e^(-t / 0.1)) mm, the estimate by 0.5 (...) mm, so at the
        # last cycle, t = 1.999 s, the errors are 0.3 and 0.2 mm to 1e-9).
        lag = 1.0 - math.exp(-1.999 / 0.1)
        check(close(s["object_position_error_mm"]["max"], 0.3 * lag, 1e-6), f"synthetic: object error {s['object_position_error_mm']}")
        check(close(s["object_estimate_error_mm"]["max"], 0.2 * lag, 1e-6), f"synthetic: estimate error {s['object_estimate_error_mm']}")
        check(close(s["object_tracking_error_estimated_mm"]["max"], 0.5 * lag, 1e-6), "synthetic: tracking as estimated")

    # An incomplete run (killed before its summary): the report still draws what was recorded.
    killed = subprocess.run([SYNTHETIC, synthetic_out, "lift", "incomplete"], capture_output=True, text=True,
                            check=True).stdout.strip()
    # Without its plant.csv (a run on a real hand has none) the report draws the estimate and says so.
    os.remove(os.path.join(killed, "plant.csv"))
    run("report", killed)
    check_png(os.path.join(killed, "report", "fig15-finger-z-forces.png"))
    check_png(os.path.join(killed, "report", "fig19-object-trajectory.png"))
    md = open(os.path.join(killed, "report", "report.md")).read()
    check("status: **incomplete**" in md and "killed or crashed" in md, "report.md of an incomplete run")

    # --- rig compare ---------------------------------------------------------------------
    r = run("compare", first, second)
    check(first in r.stdout and second in r.stdout, "compare names both runs")
    for algorithm in ALGORITHMS:
        check(f"| {algorithm} (hhm, tight) iterations |" in r.stdout, f"compare lists {algorithm}")
    compare_rows = md_table_rows(r.stdout, 4)
    iteration_rows = [c for c in compare_rows if c[0].endswith(" iterations")]
    check(len(iteration_rows) == 24, f"compare: {len(iteration_rows)} iteration rows")
    for cells in iteration_rows:
        check(cells[1] == cells[2] and cells[3] == "0", f"compare: deterministic iterations differ {cells}")
    r = run("compare", lift, regrasp)
    rows = {c[0]: c for c in md_table_rows(r.stdout, 4)}
    sl = json.load(open(os.path.join(lift, "summary.json")))
    sr = json.load(open(os.path.join(regrasp, "summary.json")))
    cells = rows.get("force_tracking_error_n max [N]")
    check(cells is not None and close(float(cells[1]), sl["force_tracking_error_n"]["max"], 1e-5)
          and close(float(cells[2]), sr["force_tracking_error_n"]["max"], 1e-5), f"compare lift/regrasp {cells}")
    check(rows.get("gfo algorithm", [None, None, None])[1:3] == ["newton-recursive", "dual-newton"],
          "compare shows the algorithm change")
    run("compare", first, os.path.join(tmp, "nothing"), expect=1)
    run("report", os.path.join(tmp, "nothing"), expect=1)

    # --- damaged runs: one line naming the file and what is wrong, never a traceback ----------
    def damaged(base, name):
        """A copy of a real run, to damage (its report, derived, left out)."""
        path = os.path.join(tmp, "damaged", name)
        shutil.copytree(base, path, ignore=shutil.ignore_patterns("report"))
        return path

    def edit_summary(run_dir, change):
        path = os.path.join(run_dir, "summary.json")
        with open(path) as f:
            summary = json.load(f)
        with open(path, "w") as f:
            json.dump(change(summary), f, indent=2)

    def edit_lines(path, change):
        with open(path, "rb") as f:
            lines = f.read().split(b"\n")
        change(lines)
        with open(path, "wb") as f:
            f.write(b"\n".join(lines))

    def refused(args, *names, env=None):
        """rig ARGS exits 1 with exactly one line on stderr, from the command, naming every one of names."""
        r = run(*args, expect=1, env=env)
        label = f"rig {' '.join(args)}"
        check(len(r.stderr.splitlines()) == 1 and r.stderr.endswith("\n"),
              f"{label}: not one line on stderr: {r.stderr!r}")
        check(r.stderr.startswith(f"rig {args[0]}: "), f"{label}: stderr is not the command's: {r.stderr!r}")
        check("Traceback" not in r.stderr + r.stdout, f"{label}: a traceback: {r.stderr}")
        for name in names:
            check(name in r.stderr, f"{label}: stderr should name {name!r}: {r.stderr!r}")
        return r

    def set_key(keys, value):
        """A change of summary.json: the value at keys set (None: the key removed)."""
        def change(summary):
            inner = summary
            for key in keys[:-1]:
                inner = inner[key]
            if value is None:
                del inner[keys[-1]]
            else:
                inner[keys[-1]] = value
            return summary
        return change

    # summary.json of the wrong shape: the key path and what it should be.
    shapes = [
        (lift, lambda s: [1, 2], "the top level should be an object, is a list"),
        (lift, set_key(["gfo"], 5), '"gfo" should be an object, is a number'),
        (lift, set_key(["force_tracking_error_n"], "x"), '"force_tracking_error_n" should be an object, is a string'),
        (lift, set_key(["gfo", "solve_time_us"], 5), '"gfo.solve_time_us" should be an object, is a number'),
        (lift, set_key(["bus", "vcan1", "drops"], "two"), '"bus.vcan1.drops" should be a number, is a string'),
        (lift, set_key(["faults_injected"], 3), '"faults_injected" should be a list, is a number'),
        (lift, set_key(["kind"], None), '"kind" is missing'),
        (first, set_key(["cases", 0, "algorithm"], None), '"cases[0].algorithm" is missing'),
        (first, set_key(["cases", 2, "forces", 1, "contact_frame_n"], "x"),
         '"cases[2].forces[1].contact_frame_n" should be a list, is a string'),
    ]
    for i, (base, change, problem) in enumerate(shapes):
        bad = damaged(base, f"shape{i}")
        edit_summary(bad, change)
        refused(("report", bad), os.path.join(bad, "summary.json") + ": " + problem)
    # ... but the nulls the writers write for numbers that do not exist are a valid shape.
    no_samples = damaged(lift, "no-samples")
    edit_summary(no_samples, set_key(["object_position_error_mm"], {"max": None, "rms": None, "samples": 0,
                                                                   "not_measured": 0}))
    run("report", no_samples)
    md = open(os.path.join(no_samples, "report", "report.md")).read()
    check("| object_position_error_mm max [mm] | - |" in md, "report.md of a summary with null metrics")

    # Not UTF-8: the file and the line.
    bad = damaged(lift, "summary-binary")
    edit_lines(os.path.join(bad, "summary.json"), lambda lines: lines.__setitem__(2, lines[2] + b"\xff\xfe"))
    refused(("report", bad), os.path.join(bad, "summary.json") + ": line 3 is not UTF-8 text")
    bad = damaged(lift, "signals-random")
    with open(os.path.join(bad, "signals.csv"), "wb") as f:
        f.write(random.Random(11).randbytes(65536))
    refused(("report", bad), os.path.join(bad, "signals.csv") + ": line ", "is not UTF-8 text")
    bad = damaged(lift, "signals-binary-line")
    edit_lines(os.path.join(bad, "signals.csv"), lambda lines: lines.__setitem__(4, b"\x89PNG\x00\xff" + lines[4]))
    refused(("report", bad), os.path.join(bad, "signals.csv") + ": line 5 is not UTF-8 text")
    bad = damaged(lift, "signals-text")
    edit_lines(os.path.join(bad, "signals.csv"),  # time_s, the first column
               lambda lines: lines.__setitem__(6, b"soon" + lines[6][lines[6].index(b","):]))
    refused(("report", bad), os.path.join(bad, "signals.csv") + ': line 7, column "time_s": \'soon\' is not a number')

    # events.jsonl: a line that is not an event is an error, not skipped.
    bad = damaged(lift, "events-torn")
    edit_lines(os.path.join(bad, "events.jsonl"), lambda lines: lines.insert(1, b'{"t_s":0.5,"kind":"in'))
    refused(("report", bad), os.path.join(bad, "events.jsonl") + ": line 2 is not JSON (Unterminated string")
    bad = damaged(lift, "events-list")
    edit_lines(os.path.join(bad, "events.jsonl"), lambda lines: lines.insert(1, b"[1, 2]"))
    refused(("report", bad), os.path.join(bad, "events.jsonl") + ": line 2: the event should be an object, is a list")
    # Page padding (trailing blanks before the newline) and an empty log are what the recorder writes.
    padded = damaged(lift, "events-padded")
    edit_lines(os.path.join(padded, "events.jsonl"), lambda lines: lines.__setitem__(
        slice(0, -1), [line + b" " * (300 - len(line)) for line in lines[:-1]]))
    check(os.path.getsize(os.path.join(padded, "events.jsonl")) > 2 * 300, "the padded events.jsonl has its events")
    run("report", padded)
    check_png(os.path.join(padded, "report", "fig15-finger-z-forces.png"))
    empty = damaged(lift, "events-empty")
    open(os.path.join(empty, "events.jsonl"), "w").close()
    run("report", empty)

    # Killed in its first milliseconds: only summary.json.tmp (docs/run-directory.md, "Kill-safety").
    killed_at_start = os.path.join(tmp, "damaged", "paper-lift-20260101T000000Z")
    os.makedirs(killed_at_start)
    with open(os.path.join(killed_at_start, "summary.json.tmp"), "w") as f:
        f.write('{"experiment": "paper-lift", "kind": "manipulation", "status": "incomplete"')
    for args in (("report", killed_at_start), ("compare", lift, killed_at_start)):
        r = refused(args, killed_at_start, "killed as it started", "summary.json.tmp")
        check("not a run directory" not in r.stderr, f"rig {args[0]} of a run killed at its start: {r.stderr}")

    # rig compare reads the same way.
    bad = damaged(lift, "compare-shape")
    edit_summary(bad, set_key(["gfo"], 5))
    refused(("compare", lift, bad), os.path.join(bad, "summary.json") + ': "gfo" should be an object, is a number')
    refused(("compare", os.path.join(tmp, "damaged", "summary-binary"), lift),
            os.path.join(tmp, "damaged", "summary-binary", "summary.json") + ": line 3 is not UTF-8 text")

    # The safety net: a bug in the scripts is one line naming the exception, not a traceback.
    scripts = os.path.join(tmp, "broken-scripts")
    shutil.copytree(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), scripts,
                    ignore=shutil.ignore_patterns("tests", "__pycache__"))
    with open(os.path.join(scripts, "runlib.py"), "a") as f:
        f.write("\n\ndef flat_metrics(summary):  # rig_cli_test's bug\n    return 1 / 0\n")
    refused(("compare", lift, regrasp), "internal error: ZeroDivisionError",
            env=dict(os.environ, HANDRIG_REPORT_SCRIPTS=scripts))
finally:
    shutil.rmtree(tmp, ignore_errors=True)

if failures:
    print(f"{len(failures)} failures")
    sys.exit(1)
print("rig_cli_test: all checks passed")
