#!/usr/bin/python3
"""`rig sweep` on Dask distributed, for real: the embedded local cluster, a scheduler and two
workers started here as processes on 127.0.0.1, a worker killed mid-campaign, Ctrl-C and --resume.

The runs are lockstep in process, so deterministic: campaign.csv must be the same, byte for byte,
whoever ran them. Nothing here waits on a clock for an outcome; it waits for files the sweep
writes (a run's attempt record) and for processes to end.

usage: sweep_dask_test.py RIG CAMPAIGN.yaml
"""
import csv
import glob
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

rig, campaign_file = sys.argv[1], os.path.abspath(sys.argv[2])
tmp = tempfile.mkdtemp(prefix="sweep-dask-")
failures = []
children = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print(f"FAIL: {what}", flush=True)


def start(command, **kw):
    p = subprocess.Popen(command, start_new_session=True, **kw)
    children.append(p)
    return p


def stop_all():
    for p in children:
        if p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait()


def sweep(out, *extra, timeout=600):
    done = subprocess.run([rig, "sweep", campaign_file, "--out", out, "--no-progress", *extra],
                          capture_output=True, text=True, timeout=timeout)
    return done


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def finished_dirs(out):
    """run folder -> the run directories in it whose summary says the run finished."""
    found = {}
    for summary in glob.glob(os.path.join(out, "runs", "*", "*", "summary.json")):
        status = json.loads(read(summary)).get("status")
        if status in ("completed", "aborted"):
            found.setdefault(summary.split(os.sep)[-3], []).append(os.path.dirname(summary))
    return found


def wait_for(predicate, what, limit_s=300):
    # A guard against a hang, not a measure: the outcome is the predicate's.
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.02)
    raise SystemExit(f"FAIL: gave up waiting for {what}")


def rig_runs_in(out):
    """`rig run` processes still writing into the campaign."""
    left = []
    for cmdline in glob.glob("/proc/[0-9]*/cmdline"):
        try:
            words = read(cmdline).split("\0")
        except OSError:
            continue
        if len(words) > 2 and words[1] == "run" and any(out in w for w in words):
            left.append(words)
    return left


def external_cluster(name):
    """A scheduler and two workers (no nanny: a killed worker stays dead) as processes here."""
    scheduler_file = os.path.join(tmp, f"{name}-scheduler.json")
    logs = open(os.path.join(tmp, f"{name}-cluster.log"), "w")
    start(["/usr/bin/dask-scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
           "--scheduler-file", scheduler_file], stdout=logs, stderr=logs)
    wait_for(lambda: os.path.exists(scheduler_file) and read(scheduler_file).strip().endswith("}"), "the scheduler")
    address = json.loads(read(scheduler_file))["address"]
    workers = [start(["/usr/bin/dask-worker", address, "--nthreads", "1", "--no-dashboard", "--no-nanny",
                      "--name", f"{name}-w{i}"], stdout=logs, stderr=logs) for i in range(2)]
    from distributed import Client
    with Client(address, timeout="60s") as client:
        client.wait_for_workers(2, timeout=120)
    return address, workers


try:
    # 1. The embedded local cluster: the reference.
    local = os.path.join(tmp, "local")
    done = sweep(local, "--workers", "2")
    check(done.returncode == 0, f"local sweep: rc {done.returncode}: {done.stderr}")
    check("4 of 4 runs on 2 workers (local cluster)" in done.stdout, f"local sweep says where: {done.stdout!r}")
    reference = read(os.path.join(local, "campaign.csv"))
    rows = list(csv.DictReader(open(os.path.join(local, "campaign.csv"))))
    check(len(rows) == 4 and all(r["status"] == "completed" for r in rows), f"4 completed rows: {rows}")
    check([(r["controller.mu"], r["controller.compliance_m_per_n_s"]) for r in rows] ==
          [("0.4", "0.0005"), ("0.4", "0.001"), ("0.6", "0.0005"), ("0.6", "0.001")], "the grid's rows in order")
    # The rows are the runs' own summaries (not the sweep's arithmetic).
    for r in rows:
        run_dir = [x for x in csv.DictReader(open(os.path.join(local, "campaign-runs.csv")))
                   if x["run"] == r["run"]][0]["run_dir"]
        summary = json.loads(read(os.path.join(local, run_dir, "summary.json")))
        check(r["object_position_error_mm.max"] == repr(summary["object_position_error_mm"]["max"]),
              f"run {r['run']}: campaign.csv has the summary's object error")
        config = read(os.path.join(local, run_dir, "config.yaml"))
        check(f"--set controller.mu={r['controller.mu']}" in config, f"run {r['run']}: its config.yaml has its --set")
    # Lower compliance, stiffer: the runs differ where their parameters do.
    check(len({r["force_tracking_error_n.max"] for r in rows}) == 4, "four different runs")
    check(sorted(finished_dirs(local)) == sorted(r["id"] for r in rows) and
          all(len(v) == 1 for v in finished_dirs(local).values()), "one finished run directory per run")

    # rig report on the campaign: the pass count from the runs' own summaries and the paper's
    # limits (force error max < 1 N, object position error max < 1 mm, the run completed).
    done = subprocess.run([rig, "report", local], capture_output=True, text=True, timeout=300)
    check(done.returncode == 0, f"rig report on the campaign: {done.stderr}")
    passing = 0
    for r in csv.DictReader(open(os.path.join(local, "campaign-runs.csv"))):
        s = json.loads(read(os.path.join(local, r["run_dir"], "summary.json")))
        passing += (s["status"] == "completed" and s["force_tracking_error_n"]["max"] < 1.0
                    and s["object_position_error_mm"]["max"] < 1.0)
    md = read(os.path.join(local, "report", "report.md"))
    check(f"{passing} of 4" in md, f"report.md counts {passing} of 4 within the paper's limits")
    for name in ("axis-controller.mu.png", "axis-controller.compliance_m_per_n_s.png",
                 "map-controller.mu-controller.compliance_m_per_n_s.png"):
        check(os.path.getsize(os.path.join(local, "report", name)) > 10000, f"the report drew {name}")
    done = subprocess.run([rig, "compare", local], capture_output=True, text=True, timeout=120)
    check(done.returncode == 0 and all(f"- {i + 1}: run {i} (controller.mu=" in done.stdout for i in range(4)),
          f"rig compare on the campaign lists its 4 runs: {done.stdout[:400]!r}")
    row = [l for l in done.stdout.splitlines() if l.startswith("| object_position_error_mm max [mm] |")]
    check(len(row) == 1 and len(row[0].split("|")) == 7, f"rig compare: one column per run: {row}")

    # 2. The same campaign on a cluster started as processes: the same campaign.csv.
    address, workers = external_cluster("remote")
    remote = os.path.join(tmp, "remote")
    # On a terminal (a pty here) the sweep keeps one progress line: done, failed, running, ETA.
    master, slave = os.openpty()
    runner = subprocess.Popen([rig, "sweep", campaign_file, "--out", remote, "--scheduler", address],
                              stdin=slave, stdout=slave, stderr=slave, close_fds=True)
    os.close(slave)
    screen = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # EIO: the terminal's last writer has gone
            break
        if not chunk:
            break
        screen += chunk
    os.close(master)
    check(runner.wait() == 0, f"remote sweep: rc {runner.returncode}: {screen[-500:]!r}")
    text = screen.decode("utf-8", "replace")
    check("\rrig sweep: 4/4 done (0 earlier), 0 failed, 0 running, ETA 0:00" in text and "running" in text,
          f"the progress line on a terminal: {text[-400:]!r}")
    check(read(os.path.join(remote, "campaign.csv")) == reference, "the cluster's campaign.csv is the local one")
    used = {r["worker"] for r in csv.DictReader(open(os.path.join(remote, "campaign-runs.csv")))}
    check(len(used) == 2, f"both workers ran runs: {used}")

    # 3. A worker killed with a run in flight: nothing lost, nothing duplicated.
    killed = os.path.join(tmp, "killed")
    runner = start([rig, "sweep", campaign_file, "--out", killed, "--no-progress", "--scheduler", address],
                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    victim = workers[0]

    def victim_in_flight():
        for path in glob.glob(os.path.join(killed, "runs", "*", "attempt-*.json")):
            try:
                a = json.loads(read(path))
            except (OSError, ValueError):
                continue
            if a.get("pid") == victim.pid and "ended_unix" not in a:
                return path
        return None

    lost_record = wait_for(victim_in_flight, "a run on the worker to kill")
    os.killpg(victim.pid, signal.SIGKILL)
    victim.wait()
    out, err = runner.communicate(timeout=600)
    check(runner.returncode == 0, f"the sweep with a worker killed: rc {runner.returncode}: {err}")
    check(read(os.path.join(killed, "campaign.csv")) == reference, "after the kill: the same campaign.csv")
    dirs = finished_dirs(killed)
    check(len(dirs) == 4 and all(len(v) == 1 for v in dirs.values()), f"one finished run per run: {dirs}")
    folder = os.path.basename(os.path.dirname(lost_record))
    history = [r for r in csv.DictReader(open(os.path.join(killed, "campaign-runs.csv"))) if r["id"] == folder][0]
    check(history["attempts"] == "2" and "lost with its worker" in history["history"],
          f"the killed run's history: {history}")
    check(not rig_runs_in(killed), f"no rig run left over from the killed worker: {rig_runs_in(killed)}")

    # 4. Ctrl-C, then --resume finishes the rest only.
    resumed = os.path.join(tmp, "resumed")
    runner = start([rig, "sweep", campaign_file, "--out", resumed, "--no-progress", "--workers", "1"],
                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for(lambda: len(finished_dirs(resumed)) >= 1, "a first finished run")
    os.killpg(runner.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
    out, err = runner.communicate(timeout=300)
    check(runner.returncode == 130 and "--resume" in err, f"Ctrl-C: rc {runner.returncode}: {err!r}")
    before = {k: [read(os.path.join(d, "summary.json")) for d in v] for k, v in finished_dirs(resumed).items()}
    check(1 <= len(before) < 4, f"some runs, not all, finished before Ctrl-C: {sorted(before)}")
    interrupted_csv = list(csv.DictReader(open(os.path.join(resumed, "campaign.csv"))))
    check(sum(r["status"] == "not run" for r in interrupted_csv) == 4 - len(before),
          "campaign.csv after Ctrl-C says which runs did not run")
    done = sweep(resumed, "--resume", "--workers", "2")
    check(done.returncode == 0, f"--resume: rc {done.returncode}: {done.stderr}")
    check(f"{4 - len(before)} of 4 runs" in done.stdout, f"--resume ran the rest only: {done.stdout!r}")
    after = finished_dirs(resumed)
    check(len(after) == 4 and all(len(v) == 1 for v in after.values()), f"one finished run per run: {after}")
    check(all([read(os.path.join(d, "summary.json")) for d in after[k]] == v for k, v in before.items()),
          "the runs finished before Ctrl-C were kept as they were")
    check(read(os.path.join(resumed, "campaign.csv")) == reference, "after --resume: the same campaign.csv")
    done = sweep(resumed, "--resume")
    check(done.returncode == 0 and "all 4 runs already done" in done.stdout, f"--resume when done: {done.stdout!r}")

    # 5. mode: virtual-bus: each run on the in-process bus with the wire's timing.
    virtual = os.path.join(tmp, "virtual-bus.yaml")
    with open(virtual, "w") as f:
        f.write(read(campaign_file).replace("campaign: small", "campaign: small-virtual-bus")
                .replace("experiment: ../../", "experiment: " + os.path.join(os.path.dirname(campaign_file), "../../"))
                .replace("time_limit_s:", "mode: virtual-bus\ntime_limit_s:"))
    vb_out = os.path.join(tmp, "virtual-bus")
    done = subprocess.run([rig, "sweep", virtual, "--out", vb_out, "--no-progress", "--workers", "2"],
                          capture_output=True, text=True, timeout=600)
    check(done.returncode == 0, f"virtual-bus sweep: rc {done.returncode}: {done.stderr}")
    for r in csv.DictReader(open(os.path.join(vb_out, "campaign-runs.csv"))):
        run_dir = os.path.join(vb_out, r["run_dir"])
        check(r["status"] == "completed" and "mode: virtual-bus" in read(os.path.join(run_dir, "config.yaml"))
              and os.path.isfile(os.path.join(run_dir, "timing.csv")), f"run {r['run']} ran on the in-process bus")
finally:
    stop_all()

if failures:
    print(f"{len(failures)} failure(s); files in {tmp}")
    sys.exit(1)
print("sweep_dask_test: all passed")
