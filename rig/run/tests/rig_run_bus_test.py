#!/usr/bin/python3
"""`rig run EXPERIMENT.yaml` with no interface named: the runner gets a bus from
rig/bus/with_can_bus.sh (vcan where the kernel has it, User-Mode Linux otherwise), runs itself
inside, and follows the run from outside.

usage: rig_run_bus_test.py RIG EXPERIMENTS_DIR

Checks what a user at a terminal sees and does: a progress line on a terminal (a pseudo-terminal
here) and none into a pipe; Ctrl-C (SIGINT to the runner) relayed to the run inside, which stops
cleanly with its record whole. Expected values: POSIX terminal and signal semantics, and the run
directory's contract (docs/run-directory.md).
"""
import json
import os
import pty
import select
import signal
import subprocess
import sys
import tempfile
import time

RIG, EXPERIMENTS = sys.argv[1:3]
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message, flush=True)
    return condition


def experiment(tmp, name, replacements):
    """paper-lift.yaml renamed, with (old, new) text replacements."""
    text = open(os.path.join(EXPERIMENTS, "paper-lift.yaml"), encoding="utf-8").read()
    for old, new in [("experiment: paper-lift", f"experiment: {name}")] + replacements:
        check(old in text, f"paper-lift.yaml has no {old!r}")
        text = text.replace(old, new)
    path = os.path.join(tmp, name + ".yaml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


def summary_of(out):
    runs = os.listdir(out)
    check(len(runs) == 1, f"{out}: {runs}")
    run_dir = os.path.join(out, runs[0])
    with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
        return run_dir, json.load(f)


def on_a_terminal(tmp):
    """A short lift (0.5 s of motion) under a pseudo-terminal: progress lines, then completed."""
    path = experiment(tmp, "terminal-lift", [("motion_duration_s: 10.0", "motion_duration_s: 0.5"),
                                             ("amount: 0.100", "amount: 0.005")])
    out = os.path.join(tmp, "terminal")
    pid, fd = pty.fork()
    if pid == 0:
        os.execv(RIG, [RIG, "run", path, "--out", out])
    seen = b""
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline:
        ready, _, _ = select.select([fd], [], [], 1.0)
        if ready:
            try:
                chunk = os.read(fd, 4096)
            except OSError:  # the child closed the terminal
                break
            if not chunk:
                break
            seen += chunk
    _, status = os.waitpid(pid, 0)
    text = seen.decode("utf-8", "replace")
    check(os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0, f"on a terminal: status {status}\n{text[-2000:]}")
    progress = [line for line in text.split("\r") if line.startswith("\x1b[Kterminal-lift: ")]
    check(len(progress) >= 2, f"on a terminal: {len(progress)} progress lines\n{text[-2000:]}")
    check(any(" manipulating " in p for p in progress) and any("cycle " in p and "force error " in p for p in progress),
          f"on a terminal: the progress lines do not show the phase, cycles and force error: {progress[-3:]}")
    _, s = summary_of(out)
    check(s["status"] == "completed" and s["mode"] == "bus", f"on a terminal: {s.get('status')} {s.get('reason')}")


def interrupted(tmp):
    """A long hold, into a pipe: no progress line; SIGINT to the runner stops the run inside."""
    path = experiment(tmp, "long-hold", [("hold_s: 0.5", "hold_s: 60")])
    out = os.path.join(tmp, "interrupted")
    runner = subprocess.Popen([RIG, "run", path, "--out", out], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 600
    rows = 0
    while time.monotonic() < deadline and rows <= 300 and runner.poll() is None:
        time.sleep(0.1)  # the run goes at its own pace; look at the record again
        runs = [r for r in os.listdir(out) if not r.startswith(".")] if os.path.isdir(out) else []  # .staging-*: being made
        signals = os.path.join(out, runs[0], "signals.csv") if runs else ""
        if signals and os.path.exists(signals):
            with open(signals, encoding="utf-8") as f:
                rows = sum(1 for _ in f)
    check(rows > 300, f"interrupted: the run did not get going ({rows} rows)")
    runner.send_signal(signal.SIGINT)
    stdout, stderr = runner.communicate(timeout=300)
    check(runner.returncode == 3, f"interrupted: exit {runner.returncode}, expected 3\n{stdout}\n{stderr}")
    check("\x1b[K" not in stdout and "\r" not in stdout, "interrupted: a progress line went into a pipe")
    run_dir, s = summary_of(out)
    check(s["status"] == "aborted" and s.get("reason") == "stopped on request (Ctrl-C)", f"interrupted: {s.get('reason')}")
    check(s["processes"].get("rig control") == "exited with status 3", f"interrupted: {s.get('processes')}")
    with open(os.path.join(run_dir, "signals.csv"), encoding="utf-8") as f:
        lines = f.read().split("\n")
    check(lines[-1] == "" and len(lines) - 2 == s["cycles"], f"interrupted: {len(lines) - 2} rows, summary {s['cycles']}")


with tempfile.TemporaryDirectory(prefix="rig-run-bus-") as tmp:
    on_a_terminal(tmp)
    interrupted(tmp)
print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
