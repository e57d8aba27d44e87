#!/usr/bin/python3
"""`rig run` on a real SocketCAN bus (run under rig/bus/with_can_bus.sh, which names the interfaces).

usage: vcan_rig_run_test.py RIG EXPERIMENTS_DIR

The bus runner starts `rig emulate`, `rig control` and candump as processes on the interface and
supervises them. Expected values come from outside rig: the paper's limits (Sec. VIII-C: force
tracking error < 1.0 N, object position error < 1.0 mm after the first 0.5 s), recomputed here
from signals.csv; the bus log read back with can-utils (canplayer replays it, candump records the
replay: the same frames); the reactions docs/controller.md documents (a lost device: fault with
cause device_lost; 5 % frame loss ridden through, its readings held); and POSIX process semantics
(a SIGKILLed emulator, a SIGINT to the runner).
"""
import csv
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

RIG, EXPERIMENTS = sys.argv[1:3]
IFACE = os.environ.get("HANDRIG_VCAN_IFACE", "")
OTHER = os.environ.get("HANDRIG_VCAN_IFACE2", "")
failures = []
CANDUMP_LINE = re.compile(r"^\((\d+\.\d{6})\) (\S+) ([0-9A-F]{3}|[0-9A-F]{8})#(R\d?|#[0-9A-F][0-9A-F]*|[0-9A-F]*)$")


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message, flush=True)
    return condition


def load_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def rows_of(run_dir, name="signals.csv"):
    with open(os.path.join(run_dir, name), encoding="utf-8") as f:
        text = f.read()
    check(text.endswith("\n"), f"{run_dir}: {name} ends in a cut line")
    lines = list(csv.reader(text.splitlines()))
    header = lines[0]
    for i, row in enumerate(lines[1:], start=2):
        check(len(row) == len(header), f"{run_dir}: signals.csv line {i} has {len(row)} fields")
    return [{h: v for h, v in zip(header, row)} for row in lines[1:]]


def events_of(run_dir, name="events.jsonl"):
    with open(os.path.join(run_dir, name), encoding="utf-8") as f:
        return [json.loads(line) for line in f]


def worst_errors(rows, truth):
    """Max force error [N] per finger-cycle with a reading, after 0.5 s; against the emulator's
    plant.csv rows joined by sync, over every cycle: the max object error [mm] and the estimate's
    max error [mm]."""
    force, obj, estimate = 0.0, 0.0, 0.0
    for r in rows:
        if float(r["time_s"]) >= 0.5:
            for f in (1, 2, 3):
                e = math.sqrt(sum((float(r[f"finger{f}_force_desired_{a}_n"]) - float(r[f"finger{f}_force_{a}_n"])) ** 2
                                  for a in "xyz"))
                if math.isfinite(e):
                    force = max(force, e)
        t = truth[int(r["sync"])]
        obj = max(obj, 1000 * math.sqrt(sum((float(r[f"object_desired_{a}_m"]) - float(t[f"object_{a}_m"])) ** 2
                                            for a in "xyz")))
        estimate = max(estimate, 1000 * math.sqrt(sum((float(r[f"object_estimate_{a}_m"]) - float(t[f"object_{a}_m"])) ** 2
                                                      for a in "xyz")))
    return force, obj, estimate


def on_one_bus(experiment, out):
    """A copy of the experiment on one bus (the file's default is a bus per finger): the checks
    of bus.log below want every device's frames on IFACE. bus_per_finger() runs the default."""
    text = open(experiment, encoding="utf-8").read()
    if "\nbus:" in text:
        return experiment
    path = out.rstrip("/") + "-one-bus.yaml"
    with open(path, "w", encoding="utf-8") as f:
        f.write(text + "bus: {layout: one_bus}\n")
    return path


def start_run(experiment, out, *extra, interfaces=None):
    if interfaces is None:
        experiment = on_one_bus(experiment, out)
    names = [a for name in (interfaces or [IFACE]) for a in ("--iface", name)]
    return subprocess.Popen([RIG, "run", experiment, *names, "--out", out, *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(process, name, expect):
    stdout, stderr = process.communicate(timeout=900)
    check(process.returncode == expect, f"{name}: exit {process.returncode}, expected {expect}\n{stdout}\n{stderr}")
    print(stdout.strip(), flush=True)
    return stdout


def only_run_dir(out):
    made = os.listdir(out)
    check(len(made) == 1, f"{out}: {made}")
    return os.path.join(out, made[0])


def rig_processes():
    """pids of rig emulate / rig control / candump processes still alive."""
    alive = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
        except OSError:
            continue
        if argv and (argv[0].endswith(b"candump") or argv[1:2] in ([b"emulate"], [b"control"])):
            alive.append(int(pid))
    return alive


def wait_for_rows(run_dir, rows, guard_s=300):
    path = os.path.join(run_dir, "signals.csv")
    deadline = time.monotonic() + guard_s
    while time.monotonic() < deadline:
        if os.path.exists(path) and os.path.getsize(path) > 0:
            with open(path, encoding="utf-8") as f:
                if sum(1 for _ in f) > rows:
                    return True
        time.sleep(0.05)
    return False


def new_run_dir(out, guard_s=60):
    """The run directory once it has its name; a hidden .staging-* entry is one being made."""
    deadline = time.monotonic() + guard_s
    while time.monotonic() < deadline:
        runs = [r for r in os.listdir(out) if not r.startswith(".")] if os.path.isdir(out) else []
        if runs:
            return os.path.join(out, runs[0])
        time.sleep(0.02)
    return None


def receivers(iface):
    """CAN_RAW sockets bound to iface (each appears in a receive list of /proc/net/can)."""
    count = 0
    for name in ("rcvlist_all", "rcvlist_fil", "rcvlist_inv", "rcvlist_sff", "rcvlist_eff", "rcvlist_err"):
        with open(f"/proc/net/can/{name}", encoding="utf-8") as f:
            count += sum(1 for line in f if line.split()[:1] == [iface])
    return count


def check_bus_log(run_dir, summary):
    frames = []
    with open(os.path.join(run_dir, "bus.log"), encoding="utf-8") as f:
        for n, line in enumerate(f, start=1):
            m = CANDUMP_LINE.match(line.rstrip("\n"))
            if not check(m is not None, f"bus.log line {n} is not candump -L format: {line!r}"):
                break
            frames.append(m.group(3) + "#" + m.group(4))
    bus = summary["bus"][IFACE]
    check(len(frames) == bus["logged_frames"] == bus["frames"] > 0,
          f"bus.log has {len(frames)} frames; summary logged {bus['logged_frames']}, the kernel counted {bus['frames']}")
    check(bus["errors"] == 0 and bus["drops"] == 0, f"bus errors/drops: {bus}")
    # candump listened before either process started, so the log holds each one's first frames:
    # the controller's NMT reset node to all (CANopen: id 0, command 0x81, node 0) and the boot-up
    # (0x700 + node, one byte 0) of every emulated device, before the first SYNC (id 0x080). Which
    # process speaks first is up to the scheduler.
    first_sync = next((i for i, f in enumerate(frames) if f.startswith("080#")), len(frames))
    check("000#8100" in frames[:first_sync], "the controller's NMT reset is not in bus.log before the first SYNC")
    for node in (0x10, 0x11, 0x12, 0x20, 0x21, 0x22, 0x30, 0x31, 0x32):
        check(f"{0x700 + node:03X}#00" in frames[:first_sync], f"node 0x{node:02X}'s boot-up is not in bus.log")
    return frames


def check_replay(run_dir, frames):
    """canplayer replays the first frames of bus.log onto the second interface; candump there
    records them: the same frames, in order."""
    count = min(len(frames), 2000)
    part = os.path.join(run_dir, "..", "part.log")
    with open(os.path.join(run_dir, "bus.log"), encoding="utf-8") as f, open(part, "w", encoding="utf-8") as out:
        for _ in range(count):
            out.write(f.readline())
    baseline = receivers(OTHER)
    dump = subprocess.Popen(["candump", "-L", "-r", "4194304", "-n", str(count), OTHER], stdout=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 30
    while receivers(OTHER) <= baseline and time.monotonic() < deadline:
        time.sleep(0.005)  # /proc has no poll: look again until candump has bound its socket
    subprocess.run(["canplayer", "-I", part, f"{OTHER}={IFACE}"], check=True, timeout=300)
    try:
        replayed, _ = dump.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        dump.kill()
        replayed, _ = dump.communicate()
    again = [line.split()[2] for line in replayed.splitlines()]
    check(again == frames[:count], f"canplayer's replay differs from bus.log ({len(again)} of {count} frames)")


def paper_lift(tmp):
    out = os.path.join(tmp, "lift")
    t0 = time.monotonic()
    finish(start_run(os.path.join(EXPERIMENTS, "paper-lift.yaml"), out), "paper-lift", 0)
    seconds = time.monotonic() - t0
    run_dir = only_run_dir(out)
    s = load_json(os.path.join(run_dir, "summary.json"))
    if not check(s["status"] == "completed" and s["mode"] == "bus" and s["time"] == "lockstep",
                 f"paper-lift: {s.get('status')}: {s.get('reason')}"):
        # What a lost frame leaves behind: the kernel's and the controller's counters per
        # interface, and the emulator's own counters (send errors) at the end of its output.
        print("paper-lift bus counters:", json.dumps(s.get("bus")), flush=True)
        for name in ("emulator.out", "controller.out"):
            path = os.path.join(run_dir, name)
            if os.path.exists(path):
                with open(path, encoding="utf-8", errors="replace") as f:
                    print(f"--- {name} (last lines)\n" + "".join(f.readlines()[-25:]), flush=True)
    check(all(v.startswith("exited with status 0") for v in s["processes"].values()), f"processes: {s['processes']}")
    for name in ("config.yaml", "emulator.yaml", "signals.csv", "plant.csv", "events.jsonl", "emulator-events.jsonl",
                 "bus.log"):
        check(os.path.exists(os.path.join(run_dir, name)), f"paper-lift: no {name}")
    rows = rows_of(run_dir)
    # Bring-up (4 cycles) + 0.5 s settle + 10 s motion + 0.5 s hold; the release ends the run.
    check(len(rows) == s["cycles"] == 11004, f"paper-lift: {len(rows)} rows, summary {s['cycles']}")
    # The emulator's truth: a row for every SYNC (the controller's first cycles precede its first
    # recorded one), each recorded cycle joined by its sync.
    truth = {int(r["sync"]): r for r in rows_of(run_dir, "plant.csv")}
    check(all(int(r["sync"]) in truth for r in rows), "paper-lift: cycles without a plant.csv row")
    check(s["truth"]["complete"] and s["truth"]["cycles"] == len(rows), f"paper-lift: truth {s['truth']}")
    # The join is right: the joints the controller read at a sync are the plant's at that sync,
    # within the joint feedback's encoding on the bus (docs/protocol.md: 1 urad a count).
    worst_joint = max(abs(float(r[f"finger{f}_q{j}_rad"]) - float(truth[int(r["sync"])][f"finger{f}_q{j}_rad"]))
                      for r in rows for f in (1, 2, 3) for j in range(1, 7))
    check(worst_joint < 2e-6, f"paper-lift: joints in signals.csv and plant.csv differ by up to {worst_joint} rad")
    force, obj, estimate = worst_errors(rows, truth)
    check(force < 1.0, f"paper-lift: force tracking error max {force:.3f} N, the paper's limit is 1.0 N")
    check(obj < 1.0, f"paper-lift: object error (against the plant's truth) max {obj:.3f} mm, the limit is 1.0 mm")
    check(abs(s["force_tracking_error_n"]["max"] - force) < 1e-6, "summary's force error differs from signals.csv")
    check(abs(s["object_position_error_mm"]["max"] - obj) < 1e-6, "summary's object error differs from plant.csv")
    check(abs(s["object_estimate_error_mm"]["max"] - estimate) < 1e-6, "summary's estimate error differs from plant.csv")
    # Lockstep is deterministic: besides the paper's limits, regression bounds at 1.5 x what the
    # lift measured on the truth on 2026-12-20 (docs/experiments.md).
    for key, now in (("object_position_error_mm", 0.216), ("contact_force_error_n", 0.020),
                     ("object_estimate_error_mm", 0.192)):
        check(s[key]["max"] <= 1.5 * now, f"paper-lift: {key} max {s[key]['max']}, regression bound {1.5 * now}")
    phases = [e["text"] for e in events_of(run_dir) if e["kind"] == "state_change" and e["source"] == "controller"]
    check(phases[:3] == ["bring_up -> grasping", "grasping -> manipulating", "manipulating -> holding"],
          f"paper-lift phases: {phases}")
    frames = check_bus_log(run_dir, s)
    check_replay(run_dir, frames)
    print(f"paper-lift on {IFACE} ({os.environ.get('HANDRIG_VCAN_VIA')}): {len(rows)} cycles in {seconds:.1f} s, "
          f"force error max {force:.3f} N, object error (true) max {obj:.3f} mm, estimate error max {estimate:.3f} mm, "
          f"{len(frames)} frames", flush=True)


def early_fault(tmp, name, at_s=1.0):
    """The shipped fault experiment with its fault moved to `at_s` (1 s: in the motion, after the
    bring-up and the 0.5 s settle), written into tmp: the reaction is the same, and the bus time
    before the fault (5 s of ft_lost, 2 s of frame_loss) is not spent again. The shipped file stays."""
    text = open(os.path.join(EXPERIMENTS, name + ".yaml"), encoding="utf-8").read()
    found = re.findall(r"at_s: [0-9.]+", text)
    check(len(found) == 1, f"{name}.yaml: expected one fault's at_s, found {found}")
    path = os.path.join(tmp, name + ".yaml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text.replace(found[0], f"at_s: {at_s}") if found else text)
    return path


# What only the bus run's summary has: the supervisor's own fields (docs/run-directory.md). The
# rest, the end rule's fields included, is one schema on the bus and in process.
BUS_ONLY = {"time", "wall_time_s", "processes", "emulator_events", "bus_note", "wire"}
NODE_COUNTERS = {"cycles", "incomplete_cycles", "receive_errors", "held_setpoints", "held_joint_readings",
                 "held_force_readings", "held_tactile_scans"}


def same_schema_in_process(tmp, name, experiment, bus):
    """The same experiment in process: the same keys, and the same end by the same rule."""
    out = os.path.join(tmp, name + "-in-process")
    subprocess.run([RIG, "run", experiment, "--in-process", "--out", out], check=True, capture_output=True,
                   text=True, timeout=600)
    ip = load_json(os.path.join(only_run_dir(out), "summary.json"))
    check(set(bus) - set(ip) == BUS_ONLY and set(ip) <= set(bus),
          f"{name}: keys only on the bus {sorted(set(bus) - set(ip))}, only in process {sorted(set(ip) - set(bus))}")
    check(set(ip["end"]) == set(bus["end"]), f"{name}: end keys {sorted(ip['end'])} in process, {sorted(bus['end'])} on the bus")
    check(set(bus["controller"]) - set(ip["controller"]) == NODE_COUNTERS and set(ip["controller"]) <= set(bus["controller"]),
          f"{name}: controller keys {sorted(ip['controller'])} in process, {sorted(bus['controller'])} on the bus")
    for key in ("status", "reason"):
        check(ip.get(key) == bus.get(key), f"{name}: {key} {ip.get(key)!r} in process, {bus.get(key)!r} on the bus")
    # The bus's end is joined with the emulator's truth, as the in-process run has it.
    check(all(isinstance(v, float) for v in bus["end"]["object_position_m"])
          and isinstance(bus["end"].get("object_z_at_fault_m"), float), f"{name}: the bus's end without truth {bus['end']}")


def fault_experiment(tmp, name, cause, latest_s):
    """The shipped fault experiment, its fault moved to 1 s: aborted by the controller's fault with
    `cause` before `latest_s` (controller time) and the documented reaction after it."""
    out = os.path.join(tmp, name)
    experiment = early_fault(tmp, name)
    finish(start_run(experiment, out), name, 1)
    run_dir = only_run_dir(out)
    s = load_json(os.path.join(run_dir, "summary.json"))
    if name == "fault-ft-lost":  # frame_loss needs the bus
        same_schema_in_process(tmp, name, experiment, s)
    check(s["status"] == "aborted" and "the controller went to fault: " + cause in s.get("reason", ""),
          f"{name}: {s.get('status')}: {s.get('reason')}")
    check(s["controller"]["phase"] == "fault" and s["controller"]["fault_finger"] == 0, f"{name}: {s['controller']}")
    check(len(s["faults_injected"]) == 1, f"{name}: faults {s['faults_injected']}")
    injected = [e for e in events_of(run_dir, "emulator-events.jsonl") if e.get("event") == "fault_start"]
    check(len(injected) >= 1 and s["emulator_events"].get("fault_start") == len(injected),
          f"{name}: the emulator logged {len(injected)} fault starts, the summary {s.get('emulator_events')}")
    ev = events_of(run_dir)
    fault = [e for e in ev if e["kind"] == "fault" and e["source"] == "controller"]
    check(len(fault) == 1 and cause in fault[0]["text"], f"{name}: controller faults {fault}")
    # The documented reaction: the motion stops where it is; the run goes on 1 s to show it.
    rows = rows_of(run_dir)
    t_fault = fault[0]["t_s"] if fault else 0.0
    check(t_fault >= 1.0, f"{name}: the controller's fault at {t_fault} s precedes the injected one at 1.0 s")
    check(t_fault < latest_s, f"{name}: the controller's fault at {t_fault} s, expected before {latest_s} s")
    after = [r for r in rows if float(r["time_s"]) >= t_fault]
    check(len(after) >= 990, f"{name}: {len(after)} cycles after the fault, expected about 1 s")
    if after:
        z = [float(r["object_desired_z_m"]) for r in after]
        check(max(z) - min(z) < 1e-9, f"{name}: the desired object moved after the fault ({min(z)}..{max(z)})")
    print(f"{name}: fault at {t_fault:.3f} s: {fault[0]['text'] if fault else '?'}", flush=True)


def frame_loss_short(tmp):
    """fault-frame-loss on the paper's lift shortened to 10 mm in 1 s (as short_lift), its fault (5 %
    of finger 1's frames, index 0) moved to t = 1 s and bounded to 0.5 s: the second half of the
    motion. In lockstep each frame lost that the controller waited for costs its whole 500 ms wait
    (docs/controller.md "On the bus"): 1 s of this loss cost 126 of them (63 s; 2026-12-22, on
    this bus and on the in-process bus alike), the shipped file's 9.5 s would cost 1058; 0.5 s
    keeps the whole test within the time it took before the loss was ridden through."""
    text = open(os.path.join(EXPERIMENTS, "fault-frame-loss.yaml"), encoding="utf-8").read()
    for old, new in (("experiment: fault-frame-loss", "experiment: fault-frame-loss-short"),
                     ("motion_duration_s: 10.0", "motion_duration_s: 1.0"), ("amount: 0.100", "amount: 0.010")):
        check(old in text, f"fault-frame-loss.yaml has no {old!r}")
        text = text.replace(old, new)
    found = re.findall(r"at_s: [0-9.]+", text)
    check(len(found) == 1, f"fault-frame-loss.yaml: expected one fault's at_s, found {found}")
    path = os.path.join(tmp, "fault-frame-loss-short.yaml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text.replace(found[0], "at_s: 1.0, duration_s: 0.5") if found else text)
    return path


def frame_loss_rides_through(tmp):
    """5 % of one finger's frames lost: the run completes within the paper's limits against the
    emulator's truth, no device is lost, and the controller held readings of every kind."""
    out = os.path.join(tmp, "fault-frame-loss")
    finish(start_run(frame_loss_short(tmp), out), "fault-frame-loss", 0)
    run_dir = only_run_dir(out)
    s = load_json(os.path.join(run_dir, "summary.json"))
    check(s["status"] == "completed", f"fault-frame-loss: {s.get('status')}: {s.get('reason')}")
    check(len(s["faults_injected"]) == 1, f"fault-frame-loss: faults {s['faults_injected']}")
    injected = [e for e in events_of(run_dir, "emulator-events.jsonl") if e.get("event") == "fault_start"]
    check(len(injected) == 3, f"fault-frame-loss: the emulator logged {len(injected)} fault starts, expected one "
          "per device of the finger")
    ev = events_of(run_dir)
    check(not [e for e in ev if e["kind"] == "fault"], f"fault-frame-loss: faults {[e for e in ev if e['kind'] == 'fault']}")
    lost = [e for e in ev if e["kind"] == "state_change" and e["text"].endswith("-> lost")]
    check(not lost, f"fault-frame-loss: devices lost {lost}")
    c = s["controller"]
    check(all(c.get(k, 0) > 0 for k in ("held_joint_readings", "held_force_readings", "held_tactile_scans",
                                         "held_desired_force_cycles")),
          f"fault-frame-loss: held readings {c}")
    # Bring-up + 0.5 s settle + 1 s motion + 0.5 s hold, then the release ends the run.
    rows = rows_of(run_dir)
    grasping = [e["t_s"] for e in ev if e["text"] == "bring_up -> grasping"]
    bring_up = round(grasping[0] / 1e-3) if grasping else -1
    check(len(rows) == s["cycles"] == bring_up + 2000, f"fault-frame-loss: {len(rows)} rows, {s['cycles']} cycles")
    truth = {int(r["sync"]): r for r in rows_of(run_dir, "plant.csv")}
    force, obj, _ = worst_errors(rows, truth)
    check(force < 1.0 and obj < 1.0, f"fault-frame-loss: force {force:.3f} N, object (true) {obj:.3f} mm")
    print(f"fault-frame-loss (0.5 s of 5 % loss): completed, force error max {force:.3f} N, object error (true) max "
          f"{obj:.3f} mm; held: joint {c['held_joint_readings']}, F/T {c['held_force_readings']}, tactile scans "
          f"{c['held_tactile_scans']}; {c['incomplete_cycles']} incomplete cycles", flush=True)


def short_lift(tmp, name, extra=""):
    """paper-lift shortened to 10 mm in 1 s (2000 cycles after the bring-up)."""
    text = open(os.path.join(EXPERIMENTS, "paper-lift.yaml"), encoding="utf-8").read()
    for old, new in (("experiment: paper-lift", f"experiment: {name}"), ("motion_duration_s: 10.0", "motion_duration_s: 1.0"),
                     ("amount: 0.100", "amount: 0.010")):
        check(old in text, f"paper-lift.yaml has no {old!r}")
        text = text.replace(old, new)
    path = os.path.join(tmp, name + ".yaml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text + extra)
    return path


def bus_per_finger(tmp):
    """Each finger's three devices on a bus of their own: three interfaces, one controller."""
    third = os.environ.get("HANDRIG_VCAN_IFACE3", "")
    if not check(third != "", "no third interface (HANDRIG_VCAN_IFACE3)"):
        return
    out = os.path.join(tmp, "per-finger")
    names = [IFACE, OTHER, third]
    finish(start_run(short_lift(tmp, "per-finger", "bus: {layout: bus_per_finger}\n"), out, interfaces=names),
           "bus_per_finger", 0)
    run_dir = only_run_dir(out)
    s = load_json(os.path.join(run_dir, "summary.json"))
    # Bring-up (its cycles depend on when the three buses' devices answer) + 0.5 s settle + 1 s
    # motion + 0.5 s hold, then the release ends the run.
    grasping = [e["t_s"] for e in events_of(run_dir) if e["text"] == "bring_up -> grasping"]
    bring_up = round(grasping[0] / 1e-3) if grasping else -1
    check(s["status"] == "completed" and s["cycles"] == bring_up + 2000,
          f"bus_per_finger: {s.get('status')}, {s.get('cycles')} cycles, bring-up {bring_up}")
    lines = {}
    with open(os.path.join(run_dir, "bus.log"), encoding="utf-8") as f:
        for line in f:
            lines[line.split()[1]] = lines.get(line.split()[1], 0) + 1
    for name in names:
        bus = s["bus"].get(name, {})
        check(bus.get("frames", 0) > 2000 and bus.get("frames") == bus.get("logged_frames") == lines.get(name),
              f"bus_per_finger: {name}: {bus}, {lines.get(name)} lines in bus.log")
    truth = {int(r["sync"]): r for r in rows_of(run_dir, "plant.csv")}
    force, obj, _ = worst_errors(rows_of(run_dir), truth)
    check(force < 1.0 and obj < 1.0, f"bus_per_finger: force {force:.3f} N, object (true) {obj:.3f} mm")
    print(f"bus_per_finger on {names}: {s['cycles']} cycles, frames {[s['bus'][n]['frames'] for n in names]}, "
          f"force error max {force:.3f} N", flush=True)


def emulator_yaml_of(out, guard_s=60):
    """A --no-emulator run's directory and the emulator.yaml the runner writes into it (None
    for what did not come within the guard)."""
    run_dir = new_run_dir(out)
    config = os.path.join(run_dir, "emulator.yaml") if run_dir else None
    deadline = time.monotonic() + guard_s
    while config and not os.path.exists(config) and time.monotonic() < deadline:
        time.sleep(0.02)
    return run_dir, config if config and os.path.exists(config) else None


def emulator_started_by_hand(tmp):
    """--no-emulator: the runner starts the controller and the log only; the devices here are a
    `rig emulate` this test starts itself from the run's emulator.yaml, as a lab would a hand."""
    out = os.path.join(tmp, "by-hand")
    runner = start_run(short_lift(tmp, "by-hand"), out, "--no-emulator")
    run_dir, config = emulator_yaml_of(out)
    check(config is not None, "--no-emulator: no emulator.yaml in the run directory")
    emulator = subprocess.Popen([RIG, "emulate", config, "--iface", IFACE, "--lockstep", "--control", ""],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    finish(runner, "--no-emulator", 0)
    emulator.send_signal(signal.SIGTERM)
    emulator.communicate(timeout=60)
    check(emulator.returncode == 0, f"the hand-started emulator: exit {emulator.returncode}")
    s = load_json(os.path.join(run_dir, "summary.json"))
    check(s["status"] == "completed" and s["processes"]["rig emulate"].startswith("not started"),
          f"--no-emulator: {s.get('status')}, {s.get('processes')}")


def wrong_device_refused(tmp):
    """The master's boot-up by SDO (docs/protocol.md "The master's boot-up"): the devices are a
    `rig emulate` whose F/T sensor of finger 1 says, in its identity object 0x1018, that it is a
    tactile array (product code 3, CiA 301 read by SDO). The controller refuses it before its
    first SYNC, naming the node, what it expected and what it found, and the run is aborted."""
    import yaml
    out = os.path.join(tmp, "wrong-device")
    runner = start_run(short_lift(tmp, "wrong-device"), out, "--no-emulator")
    run_dir, config = emulator_yaml_of(out)
    if not check(config is not None, "wrong device: no emulator.yaml"):
        runner.kill()
        return
    with open(config, encoding="utf-8") as f:
        description = yaml.safe_load(f)
    description.setdefault("nodes", {})["identities"] = [{"device": "ft1", "product_code": 3}]
    edited = os.path.join(tmp, "wrong-device-emulator.yaml")
    with open(edited, "w", encoding="utf-8") as f:
        yaml.safe_dump(description, f)
    emulator = subprocess.Popen([RIG, "emulate", edited, "--iface", IFACE, "--lockstep", "--control", ""],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    stdout, stderr = runner.communicate(timeout=900)
    check(runner.returncode not in (0, None), f"wrong device: rig run exit {runner.returncode}\n{stdout}\n{stderr}")
    emulator.send_signal(signal.SIGTERM)
    emulator.communicate(timeout=60)
    s = load_json(os.path.join(run_dir, "summary.json"))
    reason = s.get("reason", "")
    check(s["status"] == "aborted", f"wrong device: status {s.get('status')}")
    for part in ("node 0x21 (finger 1 force/torque sensor) is not the device the configuration names",
                 "expected device type 0x00000194, vendor 0x48524947, product code 0x00000002",
                 "found device type 0x00000194, vendor 0x48524947, product code 0x00000003"):
        check(part in reason, f"wrong device: the reason does not say '{part}': {reason}")
    # Refused before the first SYNC: the bus log holds no SYNC (0x080).
    with open(os.path.join(run_dir, "bus.log"), encoding="utf-8") as f:
        syncs = [line for line in f if " 080#" in line]
    check(not syncs, f"wrong device: {len(syncs)} SYNCs on the bus before the refusal")


def short_experiment(tmp):
    text = open(os.path.join(EXPERIMENTS, "paper-lift.yaml"), encoding="utf-8").read()
    path = os.path.join(tmp, "long-hold.yaml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text.replace("experiment: paper-lift", "experiment: long-hold").replace("hold_s: 0.5", "hold_s: 60"))
    return path


def emulator_dies(tmp):
    out = os.path.join(tmp, "dies")
    runner = start_run(short_experiment(tmp), out)
    run_dir = new_run_dir(out)
    check(run_dir is not None and wait_for_rows(run_dir, 300), "the run did not start")
    emulators = [p for p in rig_processes() if b"emulate" in open(f"/proc/{p}/cmdline", "rb").read()]
    check(len(emulators) == 1, f"rig emulate processes: {emulators}")
    for p in emulators:
        os.kill(p, signal.SIGKILL)
    finish(runner, "emulator killed", 1)
    s = load_json(os.path.join(run_dir, "summary.json"))
    check(s["status"] == "aborted" and "rig emulate killed by signal 9" in s.get("reason", ""),
          f"emulator killed: {s.get('status')}: {s.get('reason')}")
    check(s["processes"].get("rig control", "").startswith("exited"), f"the controller: {s['processes']}")
    check(s.get("cycles", 0) > 0 and "force_tracking_error_n" in s, "emulator killed: the metrics are missing")
    rows_of(run_dir)
    check(rig_processes() == [], f"processes left behind: {rig_processes()}")


def interrupted(tmp):
    out = os.path.join(tmp, "interrupted")
    runner = start_run(short_experiment(tmp), out)
    run_dir = new_run_dir(out)
    check(run_dir is not None and wait_for_rows(run_dir, 300), "the run did not start")
    runner.send_signal(signal.SIGINT)
    finish(runner, "Ctrl-C", 3)
    s = load_json(os.path.join(run_dir, "summary.json"))
    check(s["status"] == "aborted" and s.get("reason") == "stopped by signal INT", f"Ctrl-C: {s.get('reason')}")
    check(s["processes"].get("rig control") == "exited with status 3"
          and s["processes"].get("rig emulate") == "exited with status 0", f"Ctrl-C: {s['processes']}")
    check(len(rows_of(run_dir)) == s["cycles"] > 300, "Ctrl-C: signals.csv and the summary disagree")
    check(rig_processes() == [], f"processes left behind: {rig_processes()}")


if not check(IFACE != "" and OTHER != "", "run me under rig/bus/with_can_bus.sh (HANDRIG_VCAN_IFACE, _IFACE2)"):
    sys.exit(1)
with tempfile.TemporaryDirectory(prefix="vcan-rig-run-") as tmp:
    paper_lift(tmp)
    # The silent sensor is lost past the staleness budget (20 cycles, some 20 ms after the silence
    # begins), well before its heartbeat consumer (350 ms) would lose it.
    fault_experiment(tmp, "fault-ft-lost", "device_lost", latest_s=1.05)
    frame_loss_rides_through(tmp)
    emulator_dies(tmp)
    interrupted(tmp)
    bus_per_finger(tmp)
    emulator_started_by_hand(tmp)
    wrong_device_refused(tmp)
print(f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
