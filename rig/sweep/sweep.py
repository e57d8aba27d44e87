#!/usr/bin/python3
"""rig sweep CAMPAIGN.yaml: every run of a campaign (docs/campaigns.md) as a task on Dask distributed.

1. The campaign is read and expanded (campaign.py), and every run is checked and resolved by
   `rig run --check` in one process, before anything is written: a bad key, in the campaign or
   in any run's overrides, stops the sweep naming it.
2. The runs go to a Dask cluster: an embedded local one (one worker per core, or --workers N), or
   the running cluster at --scheduler ADDRESS. Both take the same path: what the tests run here
   runs on a lab's cluster. Each task runs `rig run` as a child (sweep_task.py).
3. A run that fails (crash, exit status, time limit) is given once more to another worker; a run
   lost with its worker is given once more by the scheduler and its second attempt says so. The
   others go on.
4. The campaign directory holds every run's folder (runs/<id>/, id = the run's resolved
   configuration's fingerprint), campaign.csv (one row per run: parameters, status, the summary's
   deterministic metrics), campaign-runs.csv (where, when and how long each ran) and the campaign
   as expanded (campaign.yaml). --resume skips the runs whose resolved configuration already has a
   finished run there.
"""
import argparse
import csv
import hashlib
import json
import logging
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import uuid

sys.dont_write_bytecode = True  # no __pycache__ in the source tree, which rig runs from

import campaign as campaign_file  # noqa: E402
import sweep_task  # noqa: E402

MODE_FLAGS = {"in-process": ["--in-process"], "virtual-bus": ["--virtual-bus"], "bus": []}
# A run's summary keys that are wall-clock measurements or prose: campaign-runs.csv's, not
# campaign.csv's, which holds what a deterministic run reproduces to the last digit.
WALL_CLOCK_KEYS = ("started_utc", "finished_utc", "duration_s", "deadline_misses", "solve_time_us",
                   "cycle_compute_us", "compute_us", "wake_lateness_us", "system")
PROSE_KEYS = ("deadline_rule", "description", "effect", "source", "bus")


class SweepError(Exception):
    pass


def fingerprint(resolved):
    """The run's identity: its resolved configuration without config.yaml's comment lines (which
    name the file it was read from and the --set that made it)."""
    body = "\n".join(line for line in resolved.splitlines() if not line.lstrip().startswith("#"))
    return hashlib.sha256(body.strip().encode("utf-8")).hexdigest()


def check_runs(rig, experiment, mode, variants):
    """`rig run --check --variants`: the resolved configuration of every run, or the first errors."""
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(variants, f)
        path = f.name
    try:
        done = subprocess.run([rig, "run", experiment, "--check", *MODE_FLAGS[mode], "--variants", path],
                              capture_output=True, text=True)
    finally:
        os.unlink(path)
    lines = [json.loads(line) for line in done.stdout.splitlines() if line.strip()]
    if len(lines) != len(variants):
        raise SweepError(f"rig run --check answered {len(lines)} of {len(variants)} runs: {done.stderr.strip()}")
    return lines


def flatten(value, prefix, out, wall):
    if isinstance(value, dict):
        for key in sorted(value):
            if key in PROSE_KEYS and not isinstance(value[key], (dict, list)):
                continue
            target = wall if key in WALL_CLOCK_KEYS else out
            flatten(value[key], f"{prefix}{key}.", target, wall)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            flatten(v, f"{prefix}{i}.", out, wall)
    else:
        out[prefix[:-1]] = value


def summary_metrics(summary):
    """(deterministic metrics, wall-clock figures) of a run's summary.json, flat, dotted keys."""
    metrics, wall = {}, {}
    # status and reason are the row's own columns (an aborted run's reason is the summary's).
    top = {k: v for k, v in summary.items() if k not in ("experiment", "kind", "mode", "status", "reason")}
    flatten(top, "", metrics, wall)
    return metrics, wall


def cell(value):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def result_on_disk(i, fp, run_dir, summary, worker):
    """A run's result read from its finished run directory (not returned by a task)."""
    return {"run": i, "id": fp, "status": summary["status"], "reason": "", "run_dir": run_dir, "summary": summary,
            "attempts": [], "worker": worker}


def finished_runs(runs_dir):
    """fingerprint -> (run_dir, summary) for every finished run in the campaign's folders."""
    found = {}
    if not os.path.isdir(runs_dir):
        return found
    for folder in sorted(os.listdir(runs_dir)):
        base = os.path.join(runs_dir, folder)
        if not os.path.isdir(base):
            continue
        for name in sorted(os.listdir(base)):
            run_dir = os.path.join(base, name)
            try:
                with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
                    summary = json.load(f)
                with open(os.path.join(run_dir, "config.yaml"), encoding="utf-8") as f:
                    fp = fingerprint(f.read())
            except (OSError, ValueError):
                continue
            if summary.get("status") in ("completed", "aborted"):
                found[fp] = (run_dir, summary)
    return found


class Progress:
    def __init__(self, total, skipped, stream, dashboard):
        self.total, self.skipped, self.stream = total, skipped, stream
        self.tty = stream.isatty()
        self.done = self.failed = 0
        self.walls = []
        self.t0 = time.monotonic()
        self.dashboard = dashboard
        self.last = 0.0

    def line(self, running):
        left = self.total - self.skipped - self.done - self.failed
        eta = "-"
        elapsed = time.monotonic() - self.t0
        finished = self.done + self.failed
        if finished:
            seconds = elapsed / finished * left
            eta = f"{int(seconds // 60)}:{int(seconds % 60):02d}"
        text = (f"rig sweep: {self.done + self.skipped}/{self.total} done ({self.skipped} earlier), "
                f"{self.failed} failed, {running} running, ETA {eta}")
        return text + (f", dashboard {self.dashboard}" if self.dashboard else "")

    def update(self, running, result=None):
        if result is not None:
            if result["status"] == "failed":
                self.failed += 1
            else:
                self.done += 1
        if self.tty:
            now = time.monotonic()
            if result is not None or now - self.last > 0.5:
                self.stream.write("\r" + self.line(running) + "\033[K")
                self.stream.flush()
                self.last = now
        elif result is not None:
            note = f": {result['reason']}" if result["reason"] else ""
            self.stream.write(f"rig sweep: run {result['run']} {result['status']}{note} "
                              f"[{self.done + self.skipped + self.failed}/{self.total}]\n")
            self.stream.flush()

    def finish(self):
        if self.tty:
            self.stream.write("\n")


def reason_of(result):
    """Why a run failed (the sweep's words) or aborted (its summary's)."""
    if not result:
        return ""
    if result.get("reason"):
        return result["reason"]
    return str((result.get("summary") or {}).get("reason", ""))


def write_tables(out, c, runs, ids, results):
    keys = campaign_file.parameter_keys(c)
    metric_names, wall_names = set(), set()
    rows, wall_rows = [], []
    for i, params in enumerate(runs):
        r = results.get(i)
        metrics, wall = summary_metrics(r["summary"]) if r and r.get("summary") else ({}, {})
        metric_names.update(metrics)
        wall_names.update(wall)
        values = dict(params)
        row = {"run": i, "id": ids[i][:12], **{k: cell(values.get(k)) for k in keys},
               "status": r["status"] if r else "not run", "reason": " ".join(reason_of(r).split())}
        row.update({k: cell(v) for k, v in metrics.items()})
        rows.append(row)
        wall_row = {"run": i, "id": ids[i][:12], "status": row["status"]}
        if r:
            wall_row.update(worker=r.get("worker", ""), attempts=len(r.get("attempts", [])) or "",
                            history="; ".join(f"{a.get('attempt')}: {a.get('status', 'running')}"
                                              f"{' (' + a['reason'] + ')' if a.get('reason') else ''}"
                                              for a in r.get("attempts", [])),
                            wall_s=cell(r.get("wall_s")),
                            run_dir=os.path.relpath(r["run_dir"], out) if r.get("run_dir") else "")
        wall_row.update({k: cell(v) for k, v in wall.items()})
        wall_rows.append(wall_row)
    head = ["run", "id", *keys, "status", "reason"]
    _write_csv(os.path.join(out, "campaign.csv"), head + sorted(metric_names), rows)
    _write_csv(os.path.join(out, "campaign-runs.csv"),
               ["run", "id", "status", "worker", "attempts", "history", "wall_s", "run_dir"] + sorted(wall_names),
               wall_rows)


def _write_csv(path, columns, rows):
    tmp = path + ".tmp"
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=columns, restval="", lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, path)


def start_cluster(args):
    """(client, cluster or None, dashboard address or None)."""
    from distributed import Client, LocalCluster
    if args.scheduler:
        client = Client(args.scheduler, timeout="30s")
        cluster = None
    else:
        try:
            import bokeh  # noqa: F401  (the dashboard needs it; Debian's python3-bokeh)
            dashboard = ":0"
        except ImportError:
            dashboard = None
        # The workers' scratch space is the sweep's own, not the shared /tmp/dask-worker-space
        # whose stale locks another sweep would find (and log about).
        scratch = tempfile.mkdtemp(prefix="rig-sweep-dask-")
        cluster = LocalCluster(n_workers=args.workers or os.cpu_count() or 1, threads_per_worker=1,
                               processes=True, dashboard_address=dashboard, silence_logs=logging.ERROR,
                               local_directory=scratch)
        cluster.rig_scratch = scratch
        client = Client(cluster)
    services = client.scheduler_info().get("services", {})
    link = client.dashboard_link if "dashboard" in services else None
    return client, cluster, link


def main():
    parser = argparse.ArgumentParser(prog="rig sweep", description=__doc__.splitlines()[0])
    parser.add_argument("campaign")
    parser.add_argument("--scheduler")
    parser.add_argument("--workers", type=int)
    parser.add_argument("--out")
    parser.add_argument("--resume", action="store_true")
    parser.add_argument("--yes", action="store_true")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--check", action="store_true")
    parser.add_argument("--rig", required=True)
    args = parser.parse_args()
    if args.check:
        for flag, given in (("--scheduler", args.scheduler), ("--workers", args.workers is not None),
                            ("--out", args.out), ("--resume", args.resume)):
            if given:
                raise SweepError(f"{flag} does not apply with --check: no run is made")
    if args.scheduler and args.workers is not None:
        raise SweepError("--workers is for the embedded local cluster: a cluster at --scheduler has its own workers")
    if args.workers is not None and args.workers < 1:
        raise SweepError(f"--workers {args.workers}: must be at least 1")

    c = campaign_file.read_campaign(args.campaign)
    n = campaign_file.run_count(c)
    if n > campaign_file.MAX_RUNS:
        raise SweepError(f"{args.campaign}: {n} runs: more than the limit of {campaign_file.MAX_RUNS}")
    if n > campaign_file.RUNS_WITHOUT_YES and not args.yes:
        raise SweepError(f"{args.campaign}: {n} runs (more than {campaign_file.RUNS_WITHOUT_YES}): "
                         "give --yes to run them all")
    runs = campaign_file.expand(c)
    fixed = [f"{k}={campaign_file.set_value(v)}" for k, v in c["set"]]
    variants = [fixed + [f"{k}={campaign_file.set_value(v)}" for k, v in params] for params in runs]

    out = args.out or os.path.join("campaigns", c["name"])
    base = c["experiment"]
    if not args.check:
        if os.path.exists(out) and not os.path.isdir(out):
            raise SweepError(f"--out {out}: not a directory")
        if args.resume:
            if not os.path.isfile(os.path.join(out, "campaign.yaml")):
                raise SweepError(f"--resume: {out} holds no campaign (no campaign.yaml)")
            base = os.path.join(out, "experiment.yaml")
        elif os.path.isdir(out) and os.listdir(out):
            raise SweepError(f"--out {out}: not empty; --resume finishes the campaign there, or give another --out")
    # The runs are checked against the file they will run: on --resume, the campaign's copy.
    checks = check_runs(args.rig, base, c["mode"], variants)
    bad = [(i, line["error"]) for i, line in enumerate(checks) if not line["ok"]]
    if bad:
        shown = "\n".join(f"  run {i} ({', '.join(variants[i][len(fixed):])}): {e}" for i, e in bad[:5])
        more = f"\n  ... and {len(bad) - 5} more" if len(bad) > 5 else ""
        raise SweepError(f"{args.campaign}: {len(bad)} of {len(runs)} runs cannot run:\n{shown}{more}")
    ids = [fingerprint(line["resolved"]) for line in checks]
    seen = {}
    for i, fp in enumerate(ids):
        if fp in seen:
            raise SweepError(f"{args.campaign}: runs {seen[fp]} and {i} resolve to the same configuration "
                             f"({', '.join(variants[i][len(fixed):])}): each run must differ")
        seen[fp] = i
    if args.check:
        print(f"rig sweep: {args.campaign}: {len(runs)} runs, every one checked and resolved ({c['mode']})")
        return 0

    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    if not args.resume:
        shutil.copyfile(c["experiment"], os.path.join(out, "experiment.yaml"))
    with open(os.path.join(out, "campaign.yaml"), "w", encoding="utf-8") as f:
        f.write(campaign_file.resolved_text(c, runs))
    experiment = os.path.abspath(os.path.join(out, "experiment.yaml"))

    results = {}
    earlier = finished_runs(os.path.join(out, "runs"))
    for i, fp in enumerate(ids):
        if fp in earlier:
            results[i] = result_on_disk(i, fp, *earlier[fp], "(an earlier sweep)")
    todo = [i for i in range(len(runs)) if i not in results]
    sweep_id = uuid.uuid4().hex
    specs = {i: {"run": i, "id": ids[i], "rig": os.path.abspath(args.rig), "experiment": experiment,
                 "mode_flags": MODE_FLAGS[c["mode"]], "sets": variants[i],
                 "folder": os.path.abspath(os.path.join(out, "runs", ids[i][:12])),
                 "time_limit_s": c["time_limit_s"], "sweep": sweep_id} for i in todo}

    progress_stream = open(os.devnull, "w") if args.no_progress else sys.stderr
    if not todo:
        write_tables(out, c, runs, ids, results)
        print(f"rig sweep: {c['name']}: all {len(runs)} runs already done in {out}")
        return 0
    t_cluster = time.monotonic()
    client, cluster, dashboard = start_cluster(args)
    t_first = t_last = time.monotonic()
    from distributed import as_completed
    interrupted = False
    try:
        client.upload_file(os.path.join(os.path.dirname(os.path.abspath(__file__)), "sweep_task.py"))
        workers = list(client.scheduler_info()["workers"])
        print(f"rig sweep: {c['name']}: {len(todo)} of {len(runs)} runs on {len(workers)} workers "
              f"({args.scheduler or 'local cluster'}) -> {out}", flush=True)
        progress = Progress(len(runs), len(results), progress_stream, dashboard)
        futures = {}
        t_first = t_last = time.monotonic()  # the cluster is up and has the task's code
        for i in todo:
            f = client.submit(sweep_task.run_task, specs[i], key=f"rig-run-{i}-{ids[i][:12]}-{sweep_id[:8]}",
                              pure=False)
            futures[f] = i
        pending = as_completed(list(futures))
        retried = set()
        last_write = time.monotonic()
        for f in pending:
            i = futures[f]
            try:
                r = f.result()
            except Exception as e:  # the scheduler gave up on the task (KilledWorker and the like)
                r = {"run": i, "id": ids[i], "status": "failed", "reason": f"{type(e).__name__}: {e}",
                     "attempts": [], "worker": "", "run_dir": None, "summary": None}
            if r["status"] == "failed" and i not in retried and len(r.get("attempts", [])) < sweep_task.MAX_ATTEMPTS:
                retried.add(i)
                others = [w for w in client.scheduler_info()["workers"] if w != r.get("worker")]
                g = client.submit(sweep_task.run_task, specs[i], key=f"rig-run-{i}-{ids[i][:12]}-{sweep_id[:8]}-retry",
                                  pure=False, workers=others or None, allow_other_workers=not others)
                futures[g] = i
                pending.add(g)
                continue
            results[i] = r
            t_last = time.monotonic()
            progress.update(min(pending.count(), len(workers)), r)
            if time.monotonic() - last_write > 5.0:
                write_tables(out, c, runs, ids, results)
                last_write = time.monotonic()
        progress.finish()
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if interrupted:
            # Ctrl-C: stop the cluster's work; the runs in flight end incomplete and --resume runs them.
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            client.close()
            if cluster is not None:
                cluster.close()
                shutil.rmtree(cluster.rig_scratch, ignore_errors=True)
        except Exception:
            pass
        if interrupted:
            # A run that finished as the sweep stopped is on disk, not in a result: the table
            # says what the campaign directory holds, which is what --resume will keep.
            on_disk = finished_runs(os.path.join(out, "runs"))
            for i, fp in enumerate(ids):
                if i not in results and fp in on_disk:
                    results[i] = result_on_disk(i, fp, *on_disk[fp], "(finished as the sweep stopped)")
        write_tables(out, c, runs, ids, results)
    done = sum(1 for r in results.values() if r["status"] != "failed")
    failed = sum(1 for r in results.values() if r["status"] == "failed")
    if interrupted:
        print(f"\nrig sweep: interrupted: {done} of {len(runs)} runs done; `rig sweep {args.campaign} --out {out} "
              f"--resume` runs the rest", file=sys.stderr)
        return 130
    in_runs = sum(r["wall_s"] or 0.0 for i, r in results.items() if i in specs and r.get("wall_s"))
    print(f"rig sweep: {c['name']}: {done} of {len(runs)} runs done, {failed} failed -> {out}/campaign.csv")
    # What the sweep's own time was spent on (sweep_bench reads this line).
    print(f"rig sweep: timing: cluster up in {t_first - t_cluster:.3f} s; {len(todo)} runs in {t_last - t_first:.3f} s "
          f"from the first task given to the last result; {in_runs:.3f} s inside rig run, summed over the runs")
    return 1 if failed else 0


def run():
    try:
        sys.exit(main())
    except (campaign_file.CampaignError, SweepError) as e:
        print(f"rig sweep: {e}", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    run()
