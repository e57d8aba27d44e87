#!/usr/bin/python3
"""`rig run EXPERIMENT.yaml --in-process` and `rig report` on real manipulation runs.

usage: rig_run_in_process_test.py RIG EXPERIMENTS_DIR

Expected values from outside rig: the paper's reported limits (Sec. VIII-C: force tracking error
under 1.0 N, object position error under 1.0 mm), the geometry of the regrasp's goal (three
contacts 2 pi / 3 apart on the great circle u_o = 0), and the reaction docs/controller.md
documents for a lost device (fault with cause device_lost, motion stopped, the other fingers
hold, the object not dropped). The summary's numbers are recomputed here from signals.csv.
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

RIG, EXPERIMENTS = sys.argv[1:3]
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def rig(*args, expect=0):
    result = subprocess.run([RIG, *args], capture_output=True, text=True, timeout=600)
    check(result.returncode == expect,
          f"rig {' '.join(args)}: exit {result.returncode}, expected {expect}\n{result.stdout}\n{result.stderr}")
    return result


def run_in_process(name, out):
    before = set(os.listdir(out)) if os.path.isdir(out) else set()
    r = rig("run", os.path.join(EXPERIMENTS, name + ".yaml"), "--in-process", "--out", out)
    print(r.stdout.strip())
    made = sorted(set(os.listdir(out)) - before)
    check(len(made) == 1, f"{name}: made {made}")
    run_dir = os.path.join(out, made[0])
    check(run_dir in r.stdout, f"{name}: stdout does not name the run directory {run_dir}")
    return run_dir


def whole_rows(path, columns=106):
    """signals.csv (106 columns) or plant.csv (81) as dicts, checking every line is whole (same
    field count, ends in a newline)."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    check(text.endswith("\n"), f"{path}: the last line is cut")
    lines = list(csv.reader(text.splitlines()))
    header = [h.strip() for h in lines[0]]
    check(len(header) == columns, f"{path}: {len(header)} columns, the schema has {columns}")
    for i, row in enumerate(lines[1:], start=2):
        check(len(row) == len(header), f"{path}: line {i} has {len(row)} fields")
    return [{h: float(v) if h != "gfo_status" else v.strip() for h, v in zip(header, row)} for row in lines[1:]]


def events_of(run_dir):
    with open(os.path.join(run_dir, "events.jsonl"), encoding="utf-8") as f:
        return [json.loads(line) for line in f]


def summary_of(run_dir):
    with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
        return json.load(f)


def plant_by_sync(run_dir):
    """plant.csv's rows by their sync (the plant's step count)."""
    return {int(r["sync"]): r for r in whole_rows(os.path.join(run_dir, "plant.csv"), columns=81)}


def recomputed_errors(rows, truth):
    """Force tracking (desired vs F/T) per finger-cycle after 0.5 s; and against the plant's rows
    joined by sync: the object's position error, the estimate's error [mm], the contact-force
    error (desired vs true) after 0.5 s [N]."""
    force, position, estimate, contact = [], [], [], []
    for r in rows:
        t = truth[int(r["sync"])]
        if r["time_s"] >= 0.5:
            for f in (1, 2, 3):
                e = math.sqrt(sum((r[f"finger{f}_force_desired_{a}_n"] - r[f"finger{f}_force_{a}_n"]) ** 2 for a in "xyz"))
                if math.isfinite(e):
                    force.append(e)
                contact.append(math.sqrt(sum((r[f"finger{f}_force_desired_{a}_n"] - t[f"finger{f}_force_{a}_n"]) ** 2
                                             for a in "xyz")))
        position.append(1000 * math.sqrt(sum((r[f"object_desired_{a}_m"] - t[f"object_{a}_m"]) ** 2 for a in "xyz")))
        estimate.append(1000 * math.sqrt(sum((r[f"object_estimate_{a}_m"] - t[f"object_{a}_m"]) ** 2 for a in "xyz")))
    return force, position, estimate, contact


def close(a, b, tol):
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def check_cycles(name, rows, summary):
    check(len(rows) == summary["cycles"] == summary["record"]["rows_written"],
          f"{name}: {len(rows)} rows, summary cycles {summary['cycles']}, written {summary['record']['rows_written']}")
    check([int(r["cycle"]) for r in rows] == list(range(len(rows))), f"{name}: cycle numbers are not 0, 1, 2, ...")
    check(all(abs(r["time_s"] - 1e-3 * r["cycle"]) < 1e-9 for r in rows), f"{name}: time_s is not cycle x 1 ms")
    check(summary["record"]["rows_dropped"] == 0, f"{name}: rows dropped")
    check(isinstance(summary.get("bus"), str) and "in-process" in summary["bus"], f"{name}: bus {summary.get('bus')}")


tmp = tempfile.mkdtemp(prefix="rig-run-in-process-")
try:
    out = os.path.join(tmp, "runs")

    # On the bus, an interface that is not a CAN interface here is refused before anything is made.
    r = rig("run", os.path.join(EXPERIMENTS, "paper-lift.yaml"), "--iface", "nosuch0", "--iface", "nosuch1",
            "--iface", "nosuch2", "--out", out, expect=1)
    check("nosuch0 is not a CAN interface" in r.stderr, f"bad interface: {r.stderr}")
    r = rig("run", os.path.join(EXPERIMENTS, "paper-lift.yaml"), "--iface", "a", "--iface", "b", "--out", out, expect=1)
    check("needs 3 interface(s), 2 named" in r.stderr, f"interface count: {r.stderr}")
    check(not os.path.isdir(out) or not os.listdir(out), "a refused bus run made a run directory")
    # No interface named and no bus to be had (rig/bus/with_can_bus.sh told to use a User-Mode
    # Linux kernel that is not there): exit 2, and the run directory says why.
    no_bus = os.path.join(tmp, "no-bus")
    env = dict(os.environ, HANDRIG_VCAN_MODE="uml", HANDRIG_UML_KERNEL="/nonexistent/linux.uml")
    r = subprocess.run([RIG, "run", os.path.join(EXPERIMENTS, "paper-lift.yaml"), "--out", no_bus],
                       capture_output=True, text=True, timeout=120, env=env)
    check(r.returncode == 2, f"no bus: exit {r.returncode}, expected 2\n{r.stdout}\n{r.stderr}")
    made = os.listdir(no_bus) if os.path.isdir(no_bus) else []
    if check(len(made) == 1, f"no bus: run directories {made}"):
        s = summary_of(os.path.join(no_bus, made[0]))
        check(s["status"] == "aborted" and "no SocketCAN bus could be had" in s.get("reason", "")
              and "/nonexistent/linux.uml is missing" in s.get("reason", ""), f"no bus: {s.get('reason')}")
        check("no SocketCAN bus could be had" in r.stderr, f"no bus: stderr {r.stderr}")

    # Errors at set-up name the file and the key, and leave no run directory. `rig run` and
    # `rig control` read the experiment with one reader: a key neither knows is refused, the keys
    # only the controller on the bus uses are accepted in process too.
    text = open(os.path.join(EXPERIMENTS, "paper-lift.yaml"), encoding="utf-8").read()
    bad = [
        (text.replace("hold_s: 0.5", "hold_s: -1"), "controller.phases.hold_s"),
        (text.replace("mu: 0.5\ngrasp:", "mu: zero\ngrasp:"), "plant.mu"),
        (text.replace("controller:\n", "controler:\n"), "controler"),
        (text + "faults:\n  - {type: frame_loss, finger: 0, at_s: 5.0, fraction: 0.05}\n", "faults[0]: frame_loss needs the bus"),
        (text + "faults:\n  - {type: frame_loss, finger: 0, at_s: 5.0}\n", "faults[0].fraction"),
        # duration_s 0 is "to the end" (docs/experiments.md): read, then refused only for needing the bus.
        (text + "faults:\n  - {type: frame_loss, finger: 0, at_s: 5.0, fraction: 0.05, duration_s: 0}\n",
         "faults[0]: frame_loss needs the bus"),
        (text + "faults:\n  - {type: frame_loss, finger: 0, at_s: 5.0, fraction: 0.05, duration_s: -1}\n",
         "faults[0].duration_s"),
        (text + "faults:\n  - {type: frame_loss, finger: 0, at_s: 5.0, fraction: 1.5}\n", "faults[0].fraction"),
        (text + "faults:\n  - {type: melt, finger: 0, at_s: 5.0}\n", "faults[0].type"),
        (text + "bus: {layout: one_bus, interfaces: [a, b]}\n", "bus.interfaces"),
        (text + "faults:\n  - {type: ft_lost, finger: 3, at_s: 5.0}\n", "faults[0].finger"),
        (text.replace("controller:\n", "controller:\n  node_id: 1\n"), "controller.node_id"),
        (text.replace("controller:\n", "controller:\n  command_mode: torque\n"), "controller.command_mode"),
        (text.replace("controller:\n", "controller:\n  tactile_period_cycles: 2\n"), "controller.tactile_period_cycles"),
        # A run longer than a day is refused before anything is sized (it ended in bad_alloc).
        (text.replace("motion_duration_s: 10.0", "motion_duration_s: 1e9"), "controller.phases"),
        (text + "run: {max_duration_s: 1e9}\n", "run.max_duration_s"),
        # At 5 ms a scan every 10 cycles is 50 ms: the default 20 ms window would take the start
        # (no scan yet) for a lost grasp.
        (text.replace("control_period_s: 0.001", "control_period_s: 0.005"), "controller.grasp_lost.after_s"),
    ]
    for i, (content, key) in enumerate(bad):
        path = os.path.join(tmp, f"bad{i}.yaml")
        with open(path, "w", encoding="utf-8") as f:
            f.write(content)
        r = rig("run", path, "--in-process", "--out", out, expect=1)
        check(key in r.stderr and path in r.stderr, f"bad config {i}: the message should name {key} and {path}: {r.stderr}")
    check(not os.path.isdir(out) or not os.listdir(out), "a bad configuration made a run directory")
    tolerant = os.path.join(tmp, "tolerant.yaml")
    with open(tolerant, "w", encoding="utf-8") as f:
        f.write(text.replace("controller:\n", "controller:\n  command_mode: position\n  heartbeat_timeout_s: 0.2\n")
                .replace("motion_duration_s: 10.0", "motion_duration_s: 0.2"))
    r = rig("run", tolerant, "--in-process", "--out", os.path.join(tmp, "tolerant"))

    # --- command_mode: velocity in process --------------------------------------------------------
    # It was read and then ignored in process (the drives got positions). In CSV the velocity loops
    # yield under the squeeze and the grasp is lost within 0.3 s (docs/controller.md, item 5 of the
    # cycle), where the same lift in CSP completes (below): the key must make that difference.
    velocity = os.path.join(tmp, "velocity.yaml")
    with open(velocity, "w", encoding="utf-8") as f:
        f.write(text.replace("controller:\n", "controller:\n  command_mode: velocity\n")
                .replace("motion_duration_s: 10.0", "motion_duration_s: 1.0"))
    velocity_out = os.path.join(tmp, "velocity")
    rig("run", velocity, "--in-process", "--out", velocity_out)
    made = os.listdir(velocity_out) if os.path.isdir(velocity_out) else []
    if check(len(made) == 1, f"velocity: run directories {made}"):
        vs = summary_of(os.path.join(velocity_out, made[0]))
        check(vs["end"]["phase"] == "fault" and vs["end"].get("cause") == "grasp_lost"
              and vs["end"].get("fault_at_s", 1e9) < 0.3, f"velocity: {vs['status']}, {vs['end']}")
        config_text = open(os.path.join(velocity_out, made[0], "config.yaml"), encoding="utf-8").read()
        check("command_mode: velocity" in config_text, "velocity: config.yaml does not record command_mode")

    # --- a 1000 kg ball: more than the fingers can hold ----------------------------------------
    # The optimizer's work per cycle is bounded (30 + 30 iterations, cycle_solver_settings), its
    # verdicts are counted under their names (the run ended "optimizer_infeasible" with
    # infeasible_cycles at 0 after 4 s of 194-iteration solves), and the fault names what went wrong
    # first: the optimizer, which knows no actuator limit, certifies ~5900 N of squeeze per finger
    # (mu 0.5 against 9810 N), the fingers cannot press that, the F/T's normal force stays far below
    # the desired one, and the ball falls out: grasp_lost, from the force evidence.
    heavy = os.path.join(tmp, "heavy.yaml")
    with open(heavy, "w", encoding="utf-8") as f:
        f.write(text.replace("mass_kg: 0.6}", "mass_kg: 1000}").replace("motion_duration_s: 10.0", "motion_duration_s: 1.0"))
    heavy_out = os.path.join(tmp, "heavy")
    rig("run", heavy, "--in-process", "--out", heavy_out)
    made = os.listdir(heavy_out) if os.path.isdir(heavy_out) else []
    check(len(made) == 1, f"heavy: run directories {made}")
    if len(made) == 1:
        hs = summary_of(os.path.join(heavy_out, made[0]))
        cause = hs["end"].get("cause")
        check(hs["status"] == "aborted" and hs["end"]["phase"] == "fault", f"heavy: {hs['status']} in {hs['end']['phase']}")
        check(cause == "grasp_lost" and "force" in hs["end"].get("lost_evidence", ""),
              f"heavy: cause {cause}, evidence {hs['end'].get('lost_evidence')}")
        check(hs["end"].get("fault_at_s", 1e9) < 0.5, f"heavy: fault at {hs['end'].get('fault_at_s')} s")
        rows = whole_rows(os.path.join(heavy_out, made[0], "signals.csv"))
        asked = max(r[f"finger{f}_force_desired_z_n"] for r in rows[:50] for f in (1, 2, 3))
        check(asked > 1000, f"heavy: the optimizer asked for at most {asked} N of normal force")
        check(hs["gfo"]["infeasible_cycles"] == hs["controller"]["infeasible_cycles"],
              f"heavy: gfo infeasible_cycles {hs['gfo']['infeasible_cycles']} vs controller {hs['controller']}")
        check(hs["gfo"]["iterations"]["max"] <= 30, f"heavy: {hs['gfo']['iterations']['max']} iterations in one cycle")

    # --- a ball that slips out: the plant's mu 0.01, the controller assuming 0.5 ----------------
    # The run kept `manipulating` for 4.4 s and ended optimizer_infeasible 95 m below the
    # start. The grasp must be declared lost from what the fingers measure (docs/controller.md,
    # "Grasp lost"): grasp_lost_after_s (20 ms) after a finger's contact is gone, the contact's loss
    # read here from the recorded F/T: the normal force under 25 % of the desired one.
    slip = os.path.join(tmp, "slip.yaml")
    plant_part, rest = text.split("grasp:", 1)
    with open(slip, "w", encoding="utf-8") as f:
        f.write(plant_part.replace("mu: 0.5", "mu: 0.01") + "grasp:" + rest)
    slip_out = os.path.join(tmp, "slip")
    rig("run", slip, "--in-process", "--out", slip_out)
    made = os.listdir(slip_out) if os.path.isdir(slip_out) else []
    check(len(made) == 1, f"slip: run directories {made}")
    if len(made) == 1:
        slip_dir = os.path.join(slip_out, made[0])
        ss = summary_of(slip_dir)
        end = ss["end"]
        check(ss["status"] == "aborted" and end["phase"] == "fault" and end.get("cause") == "grasp_lost",
              f"slip: {ss['status']}, {end}")
        finger = end.get("fault_finger", -1) + 1
        check(finger in (1, 2, 3) and end.get("lost_evidence", "none") != "none", f"slip: {end}")
        if finger in (1, 2, 3):
            rows = whole_rows(os.path.join(slip_dir, "signals.csv"))
            gone = [r["time_s"] for r in rows
                    if r[f"finger{finger}_force_z_n"] < 0.25 * r[f"finger{finger}_force_desired_z_n"]
                    and r["time_s"] > 0.0]
            t_fault = end.get("fault_at_s", 1e9)
            print(f"slip: finger {finger}'s normal force gone at {gone[0] if gone else None} s, "
                  f"grasp_lost at {t_fault} s ({end.get('lost_evidence')})")
            check(gone and gone[0] <= t_fault <= gone[0] + 0.020 + 0.002,
                  f"slip: contact gone at {gone[:1]} s, fault at {t_fault} s")
            check(t_fault < 0.1, f"slip: grasp_lost at {t_fault} s, not within tens of ms")
            # The plant's record says the ball slid out: a slip speed of tenths of a metre per
            # second (0.45 m/s measured, 2026-12-22), where the held lift's is micrometres.
            check(ss["slip_speed_m_s"]["max"] is not None and ss["slip_speed_m_s"]["max"] > 0.1,
                  f"slip: the largest slip {ss['slip_speed_m_s']}")
            # Caught while the ball is still near the fingers, not metres below (it started at z = 0.40 m).
            check(end.get("object_z_at_fault_m", 0) > 0.40 - 0.03, f"slip: object z at the fault {end.get('object_z_at_fault_m')}")
            faults = [e for e in events_of(slip_dir) if e["kind"] == "fault"]
            # The event names the finger 0-based, as summary.json's fault_finger and the
            # experiment's faults[].finger do (signals.csv's columns count from 1).
            check(len(faults) == 1 and "grasp_lost" in faults[0]["text"]
                  and f"finger {finger - 1}," in faults[0]["text"], f"slip: fault events {faults}")

            # The rule's time is the experiment's key controller.grasp_lost.after_s: the same slip
            # with 50 ms instead of 20 ms is declared lost 30 ms later (the run is deterministic up
            # to the fault, and the evidence lasts, since the ball keeps falling).
            slow = os.path.join(tmp, "slip-slow.yaml")
            with open(slip, encoding="utf-8") as f:
                slip_text = f.read()
            with open(slow, "w", encoding="utf-8") as f:
                f.write(slip_text.replace("controller:\n", "controller:\n  grasp_lost: {after_s: 0.05}\n", 1))
            slow_out = os.path.join(tmp, "slip-slow")
            rig("run", slow, "--in-process", "--out", slow_out)
            slow_end = summary_of(os.path.join(slow_out, os.listdir(slow_out)[0]))["end"]
            t_slow = slow_end.get("fault_at_s", 1e9)
            print(f"slip with grasp_lost.after_s 0.05: grasp_lost at {t_slow} s (0.02: {t_fault} s)")
            check(slow_end.get("cause") == "grasp_lost" and abs(t_slow - t_fault - 0.030) <= 0.0015,
                  f"slip, after_s 0.05: {slow_end} against {t_fault} s with 0.02")

    # --- paper-lift ------------------------------------------------------------------------
    lift = run_in_process("paper-lift", out)
    s = summary_of(lift)
    # run.record: summary: the same run keeps no tables, and its summary's metrics are the full
    # record's to the last digit (they are the loop's own, not read back from the tables).
    light_out = os.path.join(out, "summary-only")
    r = rig("run", os.path.join(EXPERIMENTS, "paper-lift.yaml"), "--in-process", "--out", light_out, "--set",
            "run.record=summary")
    light = os.path.join(light_out, os.listdir(light_out)[0])
    check(sorted(os.listdir(light)) == ["config.yaml", "events.jsonl", "summary.json"],
          f"run.record: summary keeps {sorted(os.listdir(light))}")
    ls = summary_of(light)
    wall = {"started_utc", "finished_utc", "duration_s", "deadline_misses", "gfo", "record", "truth"}
    check(all(ls[k] == s[k] for k in s if k not in wall), "run.record: summary: the same metrics as the full record: "
          f"{[k for k in s if k not in wall and ls.get(k) != s[k]]}")
    check(ls["record"]["rows_written"] == 0 and ls["record"]["tables"].startswith("none")
          and ls["truth"]["cycles"] == s["truth"]["cycles"], f"run.record: summary: {ls['record']}, {ls['truth']}")
    r = rig("report", light, expect=1)
    check("kept no per-cycle tables (run.record: summary)" in r.stderr, f"rig report on it: {r.stderr!r}")
    rows = whole_rows(os.path.join(lift, "signals.csv"))
    check(s["status"] == "completed", f"paper-lift: status {s['status']}")
    check_cycles("paper-lift", rows, s)
    check(s["force_tracking_error_n"]["max"] < 1.0, f"paper-lift: force error max {s['force_tracking_error_n']['max']} N")
    check(s["object_position_error_mm"]["max"] < 1.0, f"paper-lift: object error max {s['object_position_error_mm']['max']} mm")
    # The plant's truth: one row per cycle, keyed by sync (in process, the cycle's index), the
    # summary graded against it.
    truth = plant_by_sync(lift)
    check(sorted(truth) == [int(r["sync"]) for r in rows] == list(range(len(rows))),
          f"paper-lift: plant.csv syncs {len(truth)} rows against {len(rows)} cycles")
    check(s["truth"]["cycles"] == len(rows) and s["truth"]["cycles_without"] == 0, f"paper-lift: truth {s['truth']}")
    # The join is right: the joints the controller read are the plant's at the same sync (in
    # process the readings are the plant's state itself), and the F/T reading is the true contact
    # force within the sensor's noise (a wrong frame or a wrong row would be off by newtons).
    worst_joint = max(abs(r[f"finger{f}_q{j}_rad"] - truth[int(r["sync"])][f"finger{f}_q{j}_rad"])
                      for r in rows for f in (1, 2, 3) for j in range(1, 7))
    check(worst_joint == 0.0, f"paper-lift: joints in signals.csv and plant.csv differ by {worst_joint} rad")
    check(s["ft_measurement_error_n"]["max"] < 0.3, f"paper-lift: F/T against the true force {s['ft_measurement_error_n']}")
    # The slip: the summary's largest is plant.csv's largest over the fingers in contact; the
    # grasp holds, so after its first settling (1.70 mm/s in the first ms, 2026-12-22) the
    # fingers slide at well under 1 % of the object's 10 mm/s (4.4 um/s measured).
    slips = [(t[f"finger{f}_slip_m_s"], t["time_s"]) for t in truth.values() for f in (1, 2, 3)
             if t[f"finger{f}_in_contact"] == 1.0]
    check(close(max(v for v, _ in slips), s["slip_speed_m_s"]["max"], 1e-9),
          f"paper-lift: slip max {s['slip_speed_m_s']} vs plant.csv {max(v for v, _ in slips)}")
    check(s["slip_speed_m_s"]["max"] < 1.5 * 1.70e-3, f"paper-lift: slip {s['slip_speed_m_s']}")
    check(max(v for v, t in slips if t > 0.5) < 1e-4, "paper-lift: slip after the first 0.5 s "
          f"{max(v for v, t in slips if t > 0.5)} m/s")
    force, position, estimate, contact = recomputed_errors(rows, truth)
    check(close(max(force), s["force_tracking_error_n"]["max"], 1e-9), "paper-lift: force max vs signals.csv")
    check(close(math.sqrt(sum(e * e for e in force) / len(force)), s["force_tracking_error_n"]["rms"], 1e-6),
          "paper-lift: force rms vs signals.csv")
    check(close(max(position), s["object_position_error_mm"]["max"], 1e-9), "paper-lift: object max vs plant.csv")
    check(close(max(estimate), s["object_estimate_error_mm"]["max"], 1e-9), "paper-lift: estimate max vs plant.csv")
    check(close(max(contact), s["contact_force_error_n"]["max"], 1e-9), "paper-lift: contact force max vs plant.csv")
    check(s["contact_force_error_n"]["max"] < 1.0, f"paper-lift: true contact-force error {s['contact_force_error_n']}")
    # Regression bounds: the run is deterministic, so besides the paper's limits it is held to
    # 1.5 x what it measured on 2026-12-20 (docs/experiments.md), on the truth: a controller that
    # got a few times worse while staying under 1 mm / 1 N fails here.
    for key, now in (("object_position_error_mm", 0.196), ("contact_force_error_n", 0.016),
                     ("object_estimate_error_mm", 0.165), ("force_tracking_error_n", 0.104)):
        check(s[key]["max"] <= 1.5 * now, f"paper-lift: {key} max {s[key]['max']}, regression bound {1.5 * now}")
    print(f"paper-lift in process: object error (true) max {max(position):.3f} mm, estimate error max "
          f"{max(estimate):.3f} mm, contact-force error (true) max {max(contact):.3f} N")
    # The lift itself: 100 mm up from 0.40 m, read from the plant's truth.
    check(abs(truth[len(rows) - 1]["object_z_m"] - 0.50) < 1e-3, f"paper-lift: final z {truth[len(rows) - 1]['object_z_m']}")
    phases = [e["text"] for e in events_of(lift) if e["kind"] == "state_change"]
    check("grasping -> manipulating" in phases and "manipulating -> holding" in phases, f"paper-lift: phases {phases}")
    check(s["gfo"]["algorithm"] == "newton-recursive" and s["gfo"]["infeasible_cycles"] == 0, f"paper-lift gfo {s['gfo']}")
    check(s["faults_injected"] == [], "paper-lift: faults injected")

    # rig report on the real lift: Figs. 15 and 19 (no contact plan to draw: no Figs. 16-18).
    rig("report", lift)
    for name in ("fig15-finger-z-forces.png", "fig19-object-trajectory.png"):
        path = os.path.join(lift, "report", name)
        check(os.path.isfile(path) and os.path.getsize(path) > 10000, f"paper-lift report: {name}")
        if os.path.isfile(path):
            with open(path, "rb") as f:
                check(f.read(8) == b"\x89PNG\r\n\x1a\n", f"{name}: not a PNG")
    md = open(os.path.join(lift, "report", "report.md"), encoding="utf-8").read()
    check("in-process" in md, "report.md does not say the run was in process")

    # --- paper-regrasp -----------------------------------------------------------------------
    regrasp = run_in_process("paper-regrasp", out)
    s = summary_of(regrasp)
    rows = whole_rows(os.path.join(regrasp, "signals.csv"))
    check(s["status"] == "completed", f"paper-regrasp: status {s['status']}")
    check_cycles("paper-regrasp", rows, s)
    # Regression bounds on the truth, 1.5 x 2026-12-20's figures (see paper-lift).
    for key, now in (("object_position_error_mm", 0.295), ("contact_force_error_n", 0.060),
                     ("object_estimate_error_mm", 0.836)):
        check(s[key]["max"] <= 1.5 * now, f"paper-regrasp: {key} max {s[key]['max']}, regression bound {1.5 * now}")
    last = rows[-1]
    v = sorted(math.remainder(last[f"finger{f}_object_v_rad"], 2 * math.pi) for f in (1, 2, 3))
    gaps = [v[1] - v[0], v[2] - v[1], v[0] + 2 * math.pi - v[2]]
    print("regrasp: final v_o", v, "gaps", gaps)
    for g in gaps:
        check(abs(g - 2 * math.pi / 3) < 0.01, f"paper-regrasp: contact longitudes {v}, gaps {gaps}")
    for f in (1, 2, 3):
        check(abs(last[f"finger{f}_object_u_rad"]) < 0.01, f"paper-regrasp: finger {f} u_o {last[f'finger{f}_object_u_rad']}")
    rig("report", regrasp)
    for name in ("fig16-finger1-contact-coordinates.png", "fig17-finger2-contact-coordinates.png",
                 "fig18-finger3-contact-coordinates.png"):
        check(os.path.isfile(os.path.join(regrasp, "report", name)), f"paper-regrasp report: {name}")

    # --- fault-ft-lost -----------------------------------------------------------------------
    fault = run_in_process("fault-ft-lost", out)
    s = summary_of(fault)
    rows = whole_rows(os.path.join(fault, "signals.csv"))
    check_cycles("fault-ft-lost", rows, s)
    check(s["status"] == "aborted", f"fault-ft-lost: status {s['status']}")
    events = events_of(fault)
    injected = [e for e in events if e["kind"] == "fault_injected"]
    check(len(injected) == 1 and injected[0]["source"] == "ft0" and abs(injected[0]["t_s"] - 5.0) < 1e-6,
          f"fault-ft-lost: injected {injected}")
    to_fault = [e for e in events if e["kind"] == "state_change" and e["text"].endswith("-> fault")]
    declared = [e for e in events if e["kind"] == "fault" and "device_lost, finger 0:" in e["text"]]
    check(len(to_fault) == 1 and len(declared) == 1, f"fault-ft-lost: events {events}")
    if to_fault:
        t_fault = to_fault[0]["t_s"]
        check(5.0 <= t_fault < 5.5, f"fault-ft-lost: fault declared at {t_fault} s")
        at_fault = [r for r in rows if r["time_s"] >= t_fault][0]
        truth = plant_by_sync(fault)
        z_fault = truth[int(at_fault["sync"])]["object_z_m"]
        z_end = truth[int(rows[-1]["sync"])]["object_z_m"]
        check(abs(z_end - z_fault) < 3e-3, f"fault-ft-lost: object z {z_end} at the end, {z_fault} at the fault")
        # The motion stopped: the reference no longer rises after the fault.
        check(abs(rows[-1]["object_desired_z_m"] - at_fault["object_desired_z_m"]) < 1e-4, "fault-ft-lost: motion not stopped")
        check(rows[-1]["time_s"] - t_fault >= 0.99, "fault-ft-lost: the run did not go on 1 s after the fault")
    # Finger 1 is sent nothing, the others keep being commanded (commanded joints nan = not sent).
    check(all(math.isnan(rows[-1][f"finger1_q{j}_desired_rad"]) for j in range(1, 7)), "fault-ft-lost: finger 1 commanded")
    for f in (2, 3):
        check(all(math.isfinite(rows[-1][f"finger{f}_q{j}_desired_rad"]) for j in range(1, 7)),
              f"fault-ft-lost: finger {f} not commanded after the fault")
    check(len(s["faults_injected"]) == 1 and s["faults_injected"][0]["type"] == "ft_lost", "fault-ft-lost: summary faults")
    check(s["end"]["phase"] == "fault" and s["end"]["cause"] == "device_lost" and s["end"]["fault_finger"] == 0,
          f"fault-ft-lost: end {s['end']}")

    # --- the in-process bus (--virtual-bus) ---------------------------------------------------
    # The controller and the emulated devices over the in-process CAN bus with the wire's timing.
    # The truth is the emulator's plant (plant.csv), joined by sync and graded against the
    # paper's limits; the timing against the SYNC period: a bus per finger at 1 kHz (the default
    # layout, 49.9 % by handrig-busload's worst case) gets every cycle's commands in before the
    # next SYNC, one bus (136.7 %, refused by handrig-busload) none of them, while the lockstep
    # (the controller waits for its frames, its node's queue is FIFO so a SYNC never overtakes its
    # own commands) keeps the plant's results unchanged.
    def run_virtual_bus(path, where):
        r = rig("run", path, "--virtual-bus", "--out", where)
        made = os.listdir(where) if os.path.isdir(where) else []
        check(len(made) == 1, f"--virtual-bus {path}: made {made}")
        return os.path.join(where, made[0]) if made else None

    per_finger = run_virtual_bus(os.path.join(EXPERIMENTS, "paper-lift.yaml"), os.path.join(tmp, "virtual"))
    one_bus_file = os.path.join(tmp, "one-bus.yaml")
    with open(one_bus_file, "w", encoding="utf-8") as f:
        f.write(text + "bus: {layout: one_bus}\n")
    one_bus = run_virtual_bus(one_bus_file, os.path.join(tmp, "virtual-one-bus"))
    results = {}
    for name, run_dir in (("bus_per_finger", per_finger), ("one_bus", one_bus)):
        if run_dir is None:
            continue
        vs = summary_of(run_dir)
        rows = whole_rows(os.path.join(run_dir, "signals.csv"))
        truth = plant_by_sync(run_dir)
        check(vs["status"] == "completed" and vs["mode"] == "virtual-bus", f"{name}: {vs['status']} {vs.get('mode')}")
        check(all(int(r["sync"]) in truth for r in rows), f"{name}: cycles without a plant.csv row")
        _, position, _, _ = recomputed_errors(rows, truth)
        check(max(position) < 1.0 and close(max(position), vs["object_position_error_mm"]["max"], 1e-6),
              f"{name}: object error (true) {max(position)} mm, summary {vs['object_position_error_mm']['max']}")
        with open(os.path.join(run_dir, "timing.csv"), encoding="utf-8") as f:
            timing = list(csv.DictReader(f))
        t = vs["timing"]
        check(len(timing) == t["cycles"] == len(rows), f"{name}: timing.csv {len(timing)} rows, {len(rows)} cycles")
        late = sum(int(r["command_late"]) for r in timing)
        check(late == t["deadline_misses"]["command_late"], f"{name}: timing.csv late {late}, summary {t['deadline_misses']}")
        results[name] = (max(position), late, t)
    if len(results) == 2:
        check(results["bus_per_finger"][1] == 0 and results["bus_per_finger"][2]["sync_to_last_command_us"]["max"] < 1000,
              f"bus_per_finger: {results['bus_per_finger'][1]} late, {results['bus_per_finger'][2]['sync_to_last_command_us']}")
        check(results["one_bus"][1] == results["one_bus"][2]["stepped_cycles"],
              f"one_bus: {results['one_bus'][1]} late of {results['one_bus'][2]['stepped_cycles']}")
        check(results["one_bus"][0] == results["bus_per_finger"][0],
              f"lockstep: the object error differs on one bus ({results['one_bus'][0]}) and per finger "
              f"({results['bus_per_finger'][0]})")
    # Real time on the in-process bus: the machine decides the figures, so only what the run must
    # be whatever they are: a whole record, the timing and what the system granted in the
    # summary, each cycle in timing.csv, the report drawing the timing.
    short = os.path.join(tmp, "short-rt.yaml")
    with open(short, "w", encoding="utf-8") as f:
        f.write(text.replace("motion_duration_s: 10.0", "motion_duration_s: 0.5").replace("amount: 0.100", "amount: 0.005"))
    rt_out = os.path.join(tmp, "realtime")
    rig("run", short, "--virtual-bus", "--realtime", "--out", rt_out)
    made = os.listdir(rt_out) if os.path.isdir(rt_out) else []
    if check(len(made) == 1, f"--virtual-bus --realtime: made {made}"):
        rt_dir = os.path.join(rt_out, made[0])
        rs = summary_of(rt_dir)
        check(rs["mode"] == "virtual-bus-realtime" and rs["status"] in ("completed", "aborted"), f"realtime: {rs.get('status')}")
        t = rs.get("timing", {})
        check(set(t.get("system", {}).get("scheduling", {})) == {"controller", "plant", "emulator_bus_thread"}
              and isinstance(t["system"].get("memory_locked"), bool), f"realtime: system {t.get('system')}")
        check(t.get("plant", {}).get("steps", 0) > 0 and "p99_9" in t.get("sync_to_last_command_us", {}),
              f"realtime: timing {t.keys()}")
        with open(os.path.join(rt_dir, "timing.csv"), encoding="utf-8") as f:
            check(len(list(csv.DictReader(f))) == t.get("cycles"), "realtime: timing.csv rows")
        check(rs["record"]["rows_written"] == rs["cycles"] and rs["truth"]["cycles_without"] == 0,
              f"realtime: record {rs['record']}, truth {rs['truth']}")
        r = rig("report", rt_dir)
        check(os.path.exists(os.path.join(rt_dir, "report", "timing-timeline.png"))
              and os.path.exists(os.path.join(rt_dir, "report", "timing-latency-histogram.png")),
              f"realtime: rig report drew no timing: {r.stdout}")
    # --set KEY=VALUE: checked like the file, its values in the run's resolved configuration (a
    # 0.8 kg ball where the file has 0.6 kg, mu 0.6 where it has 0.5) and listed there.
    set_out = os.path.join(tmp, "set")
    rig("run", short, "--virtual-bus", "--set", "plant.object.mass_kg=0.8", "--set", "controller.mu=0.6",
        "--out", set_out)
    made = os.listdir(set_out) if os.path.isdir(set_out) else []
    if check(len(made) == 1, f"--set: made {made}"):
        config_text = open(os.path.join(set_out, made[0], "config.yaml"), encoding="utf-8").read()
        check("# --set plant.object.mass_kg=0.8" in config_text and "# --set controller.mu=0.6" in config_text
              and "mass_kg: 0.8" in config_text and "mu: 0.6" in config_text, f"--set: config.yaml\n{config_text}")
        check(summary_of(os.path.join(set_out, made[0]))["status"] == "completed", "--set: the 0.8 kg lift")
    for sets, named in ((["controller.muu=1"], "controller.muu"), (["controller.mu=abc"], "controller.mu"),
                        (["controller.mu"], "expected KEY=VALUE"), (["controller.mu=1", "controller.mu=2"], "given twice"),
                        (["grasp.contacts_deg.5=[0, 0]"], "no index 5")):
        args = [a for x in sets for a in ("--set", x)]
        r = rig("run", short, "--virtual-bus", *args, "--out", os.path.join(tmp, "set-refused"), expect=1)
        check(named in r.stderr and "--set" in r.stderr, f"--set {sets}: the message should name {named}: {r.stderr}")
    check(not os.path.isdir(os.path.join(tmp, "set-refused")), "a refused --set made a run directory")
    # Flags that would do nothing are refused, naming the flag.
    for flags, named in ((["--in-process", "--realtime"], "--virtual-bus --realtime"), (["--virtual-bus", "--iface", "x"], "--iface"),
                         (["--virtual-bus", "--no-emulator"], "--no-emulator"),
                         (["--virtual-bus", "--fifo-priority", "10"], "--fifo-priority")):
        r = rig("run", os.path.join(EXPERIMENTS, "paper-lift.yaml"), *flags, "--out", os.path.join(tmp, "refused"), expect=1)
        check(named in r.stderr, f"{flags}: the message should name {named}: {r.stderr}")
    check(not os.path.isdir(os.path.join(tmp, "refused")), "a refused flag made a run directory")
finally:
    shutil.rmtree(tmp, ignore_errors=True)

if failures:
    print(f"{len(failures)} failures")
    sys.exit(1)
print("rig_run_in_process_test: all checks passed")
