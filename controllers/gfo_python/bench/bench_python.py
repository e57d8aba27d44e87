#!/usr/bin/python3
"""What a call from Python costs over the C++ solve it makes (a benchmark run by hand for
docs/gfo.md, not a test).

Per call: the Python wall time of the call (time.perf_counter_ns around it) and the C++ solve's own
time (Result.solve_time_us: steady_clock around gfo::solve / solve_warm alone, inside the call).
Their difference is the module's overhead: converting the inputs, Formulation::update (G, the cone
maps and the orthonormalized B_i, which gfo solve --repeat does once and not per solve), releasing
and retaking the GIL and the Solver's lock, and building the Result with its numpy arrays. The
median and p99 over many calls; Python's garbage collector stays on, as a user has it.

On the paper's problem and on random grasps: the distribution of `gfo bench`'s random_user_grasp
(k contacts on a sphere of radius 30-100 mm, normals tilted up to 0.2 rad, mu 0.3-1.0, pcwf, soft
(mu_t 5-20 mm) or mixed by grasp index, a force of 1-50 N and a torque up to half the force times
the radius; kept when interior-point or dual-newton certifies an optimum), drawn here with numpy's
default_rng(seed). With --gfo, also `gfo solve paper.json --repeat N` for the C++ figure of the
command (the same library the module links).

Usage: PYTHONPATH=build/controllers/gfo_python /usr/bin/python3 controllers/gfo_python/bench/bench_python.py \\
           [--gfo build/controllers/gfo_cli/gfo] [--calls 20000] [--grasps 50] [--calls-per-grasp 200] \\
           [--seed 20040901] [--json-out FILE]
"""
import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import time

import numpy as np

import handrig_gfo as gfo

HERE = os.path.dirname(os.path.abspath(__file__))
PAPER = os.path.join(HERE, "..", "..", "gfo_cli", "tests", "problems", "paper.json")


def unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def rotate(v, axis, angle):  # Rodrigues
    return v * np.cos(angle) + np.cross(axis, v) * np.sin(angle) + axis * np.dot(axis, v) * (1 - np.cos(angle))


def random_user_grasp(k, index, rng):
    while True:
        radius = 0.03 + 0.07 * rng.random()
        contacts = []
        for i in range(k):
            d = unit(rng)
            tilt = np.cross(unit(rng), d)
            mix = index % 3
            soft = mix == 1 or (mix == 2 and i % 2 == 1)
            c = {"position": radius * d, "normal": rotate(-d, tilt / np.linalg.norm(tilt), 0.2 * rng.random()),
                 "model": "soft" if soft else "pcwf", "mu": 0.3 + 0.7 * rng.random()}
            mu_t = 0.005 + 0.015 * rng.random()
            if soft:
                c["mu_t"] = mu_t
            contacts.append(c)
        force = (1.0 + 49.0 * rng.random()) * unit(rng)
        torque = 0.5 * radius * np.linalg.norm(force) * rng.random() * unit(rng)
        wrench = np.concatenate([force, torque])
        for judge in ("interior-point", "dual-newton"):
            if gfo.solve(contacts, wrench, algorithm=judge).status == "optimal":
                return contacts, wrench


def timed(call, n, warmup=100):
    for _ in range(warmup):
        call()
    calls, solves, statuses = np.empty(n), np.empty(n), set()
    clock = time.perf_counter_ns
    for i in range(n):
        t0 = clock()
        r = call()
        t1 = clock()
        calls[i] = (t1 - t0) * 1e-3
        solves[i] = r.solve_time_us
        statuses.add(r.status)
    return calls, solves, statuses


def summary(calls, solves, statuses):
    over = calls - solves
    q = lambda a, p: float(np.percentile(a, p))
    return {"calls": int(len(calls)), "statuses": sorted(statuses),
            "call_us": {"p50": q(calls, 50), "p99": q(calls, 99)},
            "solve_us": {"p50": q(solves, 50), "p99": q(solves, 99)},
            "overhead_us": {"p50": q(over, 50), "p99": q(over, 99)}}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gfo", help="the gfo command, for gfo solve --repeat on the paper's problem")
    ap.add_argument("--calls", type=int, default=20000, help="timed calls per paper-problem entry")
    ap.add_argument("--grasps", type=int, default=50, help="random grasps per k")
    ap.add_argument("--calls-per-grasp", type=int, default=200)
    ap.add_argument("--seed", type=int, default=20040901)
    ap.add_argument("--json-out")
    args = ap.parse_args()

    load_start = os.getloadavg()[0]
    with open(PAPER) as f:
        paper = json.load(f)
    contacts, wrench = paper["contacts"], np.array(paper["wrench"])
    rows = []
    solver = gfo.Solver(contacts)
    dual = gfo.Solver(contacts)
    warm = gfo.Solver(contacts)
    warm.solve(wrench)
    entries = [
        ("paper", "Solver.solve(wrench)", lambda: solver.solve(wrench)),
        ("paper", "Solver.solve(wrench, contacts)", lambda: solver.solve(wrench, contacts)),
        ("paper", "Solver.solve_warm(wrench)", lambda: warm.solve_warm(wrench)),
        ("paper", "solve(contacts, wrench)", lambda: gfo.solve(contacts, wrench)),
        ("paper", "Solver.solve(wrench, algorithm='dual-newton')", lambda: dual.solve(wrench, algorithm="dual-newton")),
    ]
    for problem, call_name, call in entries:
        rows.append(dict(problem=problem, call=call_name, **summary(*timed(call, args.calls))))

    rng = np.random.default_rng(args.seed)
    for k in (3, 5, 10):
        sample = [random_user_grasp(k, g, rng) for g in range(args.grasps)]
        for call_name in ("Solver.solve(wrench)", "Solver.solve(wrench, contacts)"):
            parts = [[], [], set()]
            for g_contacts, g_wrench in sample:
                s = gfo.Solver(g_contacts)
                call = (lambda: s.solve(g_wrench)) if call_name == "Solver.solve(wrench)" else \
                       (lambda: s.solve(g_wrench, g_contacts))
                c, v, st = timed(call, args.calls_per_grasp, warmup=5)
                parts[0].append(c)
                parts[1].append(v)
                parts[2] |= st
            rows.append(dict(problem=f"random k={k} ({args.grasps} grasps)", call=call_name,
                             **summary(np.concatenate(parts[0]), np.concatenate(parts[1]), parts[2])))

    cli = None
    if args.gfo:
        out = subprocess.run([args.gfo, "solve", PAPER, "--repeat", str(args.calls)], check=True,
                             capture_output=True, text=True).stdout
        cli = json.loads(out)["repeated_solves"]

    report = {"date_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M"),
              "machine": f"{platform.machine()}, {os.cpu_count()} hardware threads",
              "python": platform.python_version(), "numpy": np.__version__, "seed": args.seed,
              "load_average_1min": {"start": load_start, "end": os.getloadavg()[0]},
              "rows": rows, "gfo_solve_repeat_paper": cli}
    print(f"bench_python: {report['date_utc']} UTC, {report['machine']}, Python {report['python']}, "
          f"numpy {report['numpy']}; load average {load_start:.2f} at the start, {os.getloadavg()[0]:.2f} at the end; "
          f"HHM, tight, default initial point; seed {args.seed}")
    print(f"{'problem':26} {'call':46} {'calls':>6}  {'call p50/p99 [us]':>17}  {'C++ solve p50/p99':>17}  "
          f"{'overhead p50/p99':>17}  statuses")
    for r in rows:
        fmt = lambda d: f"{d['p50']:7.2f} /{d['p99']:8.2f}"
        print(f"{r['problem']:26} {r['call']:46} {r['calls']:6}  {fmt(r['call_us'])}  {fmt(r['solve_us'])}  "
              f"{fmt(r['overhead_us'])}  {','.join(r['statuses'])}")
    if cli:
        print(f"gfo solve paper.json --repeat {cli['count']}: median {cli['median_us']:.2f} us, p99 {cli['p99_us']:.2f} us")
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump(report, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
