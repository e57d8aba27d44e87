"""One run of a campaign, as a Dask task runs it on a worker: `rig run` as a child process.

Shipped to every worker by the client (Client.upload_file), so a lab's cluster needs nothing of
the rig's Python installed; it needs the `rig` executable at the path the client names (the same
install on every host) and the campaign directory on a file system the workers share.

Each attempt is written down before it starts (attempt-N.json in the run's folder) and finished
when it ends. An attempt that started and never ended was lost with its worker: the scheduler
gives the task to another worker, whose attempt finds that record, names the lost worker in its
result, and is the one retry. A run gets at most two attempts, whatever the scheduler's own
retry count.
"""
import ctypes
import glob
import json
import os
import re
import signal
import socket
import subprocess
import time

MAX_ATTEMPTS = 2
# After the time limit, SIGTERM; after this grace, SIGKILL (a run on the bus stops its processes).
KILL_GRACE_S = 10.0


def _die_with_parent():
    """In the child before exec: SIGKILL when the worker thread that started it dies, so a worker
    killed mid-run leaves no `rig run` writing into the campaign after the run was given to
    another worker."""
    libc = ctypes.CDLL("libc.so.6", use_errno=True)
    PR_SET_PDEATHSIG = 1
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)


def _worker_address():
    try:
        from distributed import get_worker
        return get_worker().address
    except (ImportError, ValueError):
        return f"local:{socket.gethostname()}:{os.getpid()}"


def _write_json(path, value):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(value, f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(tmp, path)


def _read_attempts(folder):
    attempts = []
    for path in sorted(glob.glob(os.path.join(folder, "attempt-*.json")),
                       key=lambda p: int(re.search(r"attempt-(\d+)\.json$", p).group(1))):
        try:
            with open(path, encoding="utf-8") as f:
                attempts.append(json.load(f))
        except (OSError, ValueError):
            attempts.append({"attempt": len(attempts) + 1, "status": "failed", "reason": f"{path}: unreadable"})
    return attempts


def _describe_exit(code, log_path):
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = str(-code)
        return f"rig run killed by {name}"
    last = ""
    try:
        with open(log_path, encoding="utf-8", errors="replace") as f:
            lines = [l.strip() for l in f if l.strip()]
        last = lines[-1] if lines else ""
    except OSError:
        pass
    return f"rig run exit status {code}" + (f": {last}" if last else "")


def _run_directory(log_path):
    """The directory `rig run` made, from its first line: "rig run: NAME (...) -> PATH"."""
    try:
        with open(log_path, encoding="utf-8", errors="replace") as f:
            for line in f:
                m = re.match(r"rig run: \S+ .*-> (.+)$", line.rstrip("\n"))
                if m:
                    return m.group(1)
    except OSError:
        pass
    return None


def run_task(spec):
    """spec: run (index), id (fingerprint), rig, experiment, mode_flags, sets, folder (the run's
    folder in the campaign), time_limit_s, sweep (this sweep's id). Returns a dict: run, id, status (completed, aborted:
    the run finished and its summary says so; failed), reason, attempt, attempts (every attempt's
    record), worker, run_dir, wall_s, summary (the run's summary.json or None)."""
    folder = spec["folder"]
    os.makedirs(folder, exist_ok=True)
    worker = _worker_address()
    history = _read_attempts(folder)
    for a in history:
        if "ended_unix" not in a:
            # Started, never ended: in this sweep its worker went away with it; in an earlier one
            # the sweep was stopped (Ctrl-C) with the run in flight.
            lost = a.get("sweep") == spec["sweep"]
            a["status"] = "lost" if lost else "interrupted"
            a["reason"] = f"lost with its worker {a.get('worker')}" if lost else "the sweep was stopped"
            a["ended_unix"] = None
            _write_json(os.path.join(folder, f"attempt-{a['attempt']}.json"), a)
    # Only this sweep's attempts count against the limit: --resume gives a run its attempts again.
    earlier = [a for a in history if a.get("sweep") == spec["sweep"]]
    result = {"run": spec["run"], "id": spec["id"], "worker": worker, "run_dir": None, "wall_s": None,
              "summary": None}
    if len(earlier) >= MAX_ATTEMPTS:
        result.update(status="failed", attempt=len(earlier), attempts=earlier,
                      reason="; ".join(a.get("reason", "") for a in earlier) + f" (no attempt left of {MAX_ATTEMPTS})")
        return result
    n = len(history) + 1
    record = {"attempt": n, "sweep": spec["sweep"], "worker": worker, "host": socket.gethostname(), "pid": os.getpid(),
              "started_unix": time.time()}
    record_path = os.path.join(folder, f"attempt-{n}.json")
    _write_json(record_path, record)
    log_path = os.path.join(folder, f"attempt-{n}.log")
    command = [spec["rig"], "run", spec["experiment"], *spec["mode_flags"], "--no-progress", "--out", folder]
    if spec["sets"]:
        command += ["--set", *spec["sets"]]
    t0 = time.monotonic()
    timed_out = False
    with open(log_path, "w", encoding="utf-8") as log:
        child = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                 start_new_session=True, preexec_fn=_die_with_parent)
        try:
            code = child.wait(timeout=spec["time_limit_s"])
        except subprocess.TimeoutExpired:
            timed_out = True
            os.killpg(child.pid, signal.SIGTERM)
            try:
                code = child.wait(timeout=KILL_GRACE_S)
            except subprocess.TimeoutExpired:
                os.killpg(child.pid, signal.SIGKILL)
                code = child.wait()
    wall = time.monotonic() - t0
    run_dir = _run_directory(log_path)
    summary = None
    if run_dir:
        try:
            with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
                summary = json.load(f)
        except (OSError, ValueError):
            summary = None
    finished = summary is not None and summary.get("status") in ("completed", "aborted")
    if timed_out:
        status, reason = "failed", f"time limit of {spec['time_limit_s']} s passed"
    elif code == 0 and finished:
        status, reason = summary["status"], ""
    elif code == 0:
        status, reason = "failed", "rig run ended without a finished summary.json"
    else:
        status, reason = "failed", _describe_exit(code, log_path)
    record.update(ended_unix=time.time(), wall_s=wall, status=status, reason=reason, exit_status=code,
                  run_dir=run_dir)
    _write_json(record_path, record)
    result.update(status=status, reason=reason, attempt=n, attempts=earlier + [record], run_dir=run_dir,
                  wall_s=wall, summary=summary if finished else None)
    return result
