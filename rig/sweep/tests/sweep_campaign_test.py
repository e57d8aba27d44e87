#!/usr/bin/python3
"""The campaign file (rig/sweep/campaign.py) and `rig sweep`'s refusals, without a cluster.

Expansion is checked against values written out by hand; every refusal must come before any task
starts: the command fails naming the key, and no campaign directory is made.

usage: sweep_campaign_test.py RIG SWEEP_DIR EXPERIMENTS_DIR
"""
import json
import os
import subprocess
import sys
import tempfile
import textwrap

sys.dont_write_bytecode = True
rig, sweep_dir, experiments = sys.argv[1], sys.argv[2], os.path.abspath(sys.argv[3])
sys.path.insert(0, sweep_dir)
import campaign  # noqa: E402

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print(f"FAIL: {what}")


tmp = tempfile.mkdtemp(prefix="sweep-campaign-")
LIFT = os.path.join(experiments, "paper-lift.yaml")


def write(name, text):
    path = os.path.join(tmp, name)
    with open(path, "w", encoding="utf-8") as f:
        f.write(textwrap.dedent(text).replace("LIFT", LIFT))
    return path


# --- expansion, by hand -----------------------------------------------------------------------
c = campaign.read_campaign(write("grid.yaml", """\
    campaign: grid
    experiment: LIFT
    set: {controller.phases.hold_s: 0.2}
    axes:
      controller.mu: [0.3, 0.5]
      plant.mu: {from: 0.2, to: 0.5, step: 0.1}
      controller.control_period_s: {from: 0.001, to: 0.002, count: 3}
    repeats: {key: controller.staleness_budget_cycles, seeds: [10, 20]}
    """))
runs = campaign.expand(c)
check(campaign.run_count(c) == 2 * 4 * 3 * 2 == len(runs), f"grid: 48 runs, got {len(runs)}")
check([v for k, v in c["axes"]][1] == [0.2, 0.3, 0.4, 0.5], f"range 0.2..0.5 step 0.1 both ends: {c['axes'][1]}")
check([v for k, v in c["axes"]][2] == [0.001, 0.0015, 0.002], f"range by count: {c['axes'][2]}")
check(runs[0] == [("controller.mu", 0.3), ("plant.mu", 0.2), ("controller.control_period_s", 0.001),
                  ("controller.staleness_budget_cycles", 10)], f"first run: {runs[0]}")
check(runs[1][-1] == ("controller.staleness_budget_cycles", 20), "the seeds vary fastest")
check(runs[2][2] == ("controller.control_period_s", 0.0015), "then the last axis")
check(runs[-1][:2] == [("controller.mu", 0.5), ("plant.mu", 0.5)], f"last run: {runs[-1]}")
check(campaign.parameter_keys(c) == ["controller.mu", "plant.mu", "controller.control_period_s",
                                     "controller.staleness_budget_cycles"], "the parameter columns")
check(campaign.set_value(0.1 + 0.2) == "0.30000000000000004", "a number goes to --set exactly (repr)")
check(campaign.set_value([0, -90]) == "[0, -90]", "a list goes to --set as flow YAML")
check(campaign.set_value(True) == "true", "a boolean as YAML's")
check(campaign.read_campaign(write("ints.yaml", """\
    campaign: ints
    experiment: LIFT
    axes: {controller.tactile_period_cycles: {from: 5, to: 20, step: 5}}
    """))["axes"][0][1] == [5, 10, 15, 20], "an integer range stays integers")

s1 = campaign.read_campaign(write("samples.yaml", """\
    campaign: samples
    experiment: LIFT
    samples:
      count: 50
      seed: 7
      axes:
        plant.object.mass_kg: {uniform: [0.36, 0.84]}
        controller.compliance_m_per_n_s: {log_uniform: [0.0001, 0.01]}
        controller.algorithm: {choice: [newton-recursive, dual-newton]}
    """))
s2 = campaign.read_campaign(os.path.join(tmp, "samples.yaml"))
check(s1["samples"] == s2["samples"], "the same seed draws the same samples")
masses = [dict(s)["plant.object.mass_kg"] for s in s1["samples"]]
check(all(0.36 <= m < 0.84 for m in masses) and len(set(masses)) == 50, "uniform samples in [0.36, 0.84), distinct")
comp = [dict(s)["controller.compliance_m_per_n_s"] for s in s1["samples"]]
check(all(1e-4 <= x < 1e-2 for x in comp) and min(comp) < 1e-3 < max(comp), "log-uniform spans the decades")
check({dict(s)["controller.algorithm"] for s in s1["samples"]} == {"newton-recursive", "dual-newton"},
      "choice draws both")

# --- refusals in the file, naming the key and its line -------------------------------------------
BAD = {
    "unknown key": ("campaign: x\nexperiment: LIFT\naxis: {controller.mu: [0.3]}\n", "axis (line 3): unknown key"),
    "duplicate key": ("campaign: x\nexperiment: LIFT\naxes:\n  controller.mu: [0.3]\n  controller.mu: [0.4]\n",
                      "controller.mu (line 5): given twice (first on line 4)"),
    "empty axis": ("campaign: x\nexperiment: LIFT\naxes: {controller.mu: []}\n",
                   "axes.controller.mu (line 3): an empty list"),
    "zero step": ("campaign: x\nexperiment: LIFT\naxes:\n  plant.mu: {from: 0.2, to: 1.0, step: 0}\n",
                  "axes.plant.mu.step (line 4): a zero step"),
    "step away": ("campaign: x\nexperiment: LIFT\naxes:\n  plant.mu: {from: 0.2, to: 1.0, step: -0.1}\n",
                  "moves away from to"),
    "key twice across sections": ("campaign: x\nexperiment: LIFT\nset: {plant.mu: 0.3}\naxes: {plant.mu: [0.4]}\n",
                                  "plant.mu is also set by set.plant.mu"),
    "nothing varies": ("campaign: x\nexperiment: LIFT\n", "what varies"),
    "missing experiment": ("campaign: x\nexperiment: nowhere.yaml\naxes: {plant.mu: [0.4]}\n", "no such file"),
    "bad mode": ("campaign: x\nexperiment: LIFT\nmode: cluster\naxes: {plant.mu: [0.4]}\n", "mode (line 3)"),
    "sample seed": ("campaign: x\nexperiment: LIFT\nsamples: {count: 3, seed: 1.5, axes: {plant.mu: {uniform: [0.2, 1]}}}\n",
                    "samples.seed"),
}
for name, (text, expected) in BAD.items():
    path = write(f"bad-{name.replace(' ', '-')}.yaml", text)
    try:
        campaign.read_campaign(path)
        check(False, f"{name}: accepted")
    except campaign.CampaignError as e:
        check(expected in str(e) and path in str(e), f"{name}: message {str(e)!r} should name {expected!r}")

# --- rig sweep refuses before any task starts ----------------------------------------------------
def sweep(path, *extra):
    out = os.path.join(tmp, "out-" + os.path.basename(path))
    done = subprocess.run([rig, "sweep", path, "--out", out, "--no-progress", *extra], capture_output=True,
                          text=True, timeout=120)
    return done, out


for name, (text, expected) in [("unknown key", BAD["unknown key"]), ("empty axis", BAD["empty axis"]),
                               ("zero step", BAD["zero step"])]:
    done, out = sweep(os.path.join(tmp, f"bad-{name.replace(' ', '-')}.yaml"))
    check(done.returncode == 1 and expected in done.stderr and not os.path.exists(out),
          f"rig sweep, {name}: rc {done.returncode}, {done.stderr.strip()!r}, out made: {os.path.exists(out)}")

million = write("million.yaml", """\
    campaign: million
    experiment: LIFT
    axes:
      controller.mu: {from: 0.001, to: 1.0, step: 0.001}
      plant.mu: {from: 0.001, to: 1.0, step: 0.001}
    """)
done, out = sweep(million)
check(done.returncode == 1 and "1000000 runs" in done.stderr and "--yes" in done.stderr and not os.path.exists(out),
      f"a million runs without --yes: {done.stderr.strip()!r}")

# A key the experiment does not have, found by rig run --check on the run that has it.
bad_key = write("bad-experiment-key.yaml", """\
    campaign: badkey
    experiment: LIFT
    axes:
      controller.mu: [0.4, 0.5]
      controller.phases.hold: [0.5]
    """)
done, out = sweep(bad_key)
check(done.returncode == 1 and "2 of 2 runs cannot run" in done.stderr and "controller.phases.hold: unknown key"
      in done.stderr and not os.path.exists(out), f"an unknown experiment key: {done.stderr.strip()!r}")
bad_value = write("bad-experiment-value.yaml", """\
    campaign: badvalue
    experiment: LIFT
    axes:
      controller.mu: [0.4, -0.5]
    """)
done, out = sweep(bad_value)
check(done.returncode == 1 and "1 of 2 runs cannot run" in done.stderr and "run 1 (controller.mu=-0.5)" in
      done.stderr and "must be > 0" in done.stderr, f"a bad value in one run: {done.stderr.strip()!r}")
same = write("same.yaml", """\
    campaign: same
    experiment: LIFT
    axes:
      controller.mu: [0.5, 0.50]
    """)
done, out = sweep(same)
check(done.returncode == 1 and "resolve to the same configuration" in done.stderr, f"two equal runs: {done.stderr!r}")
done = subprocess.run([rig, "sweep", same, "--scheduler", "tcp://127.0.0.1:1", "--workers", "2"],
                      capture_output=True, text=True, timeout=60)
check(done.returncode != 0 and "--workers" in done.stderr, f"--workers with --scheduler: {done.stderr!r}")
# An existing, non-empty --out without --resume, and --resume where there is no campaign.
os.makedirs(os.path.join(tmp, "full"), exist_ok=True)
open(os.path.join(tmp, "full", "x"), "w").close()
done = subprocess.run([rig, "sweep", bad_value, "--out", os.path.join(tmp, "full")], capture_output=True, text=True)
check(done.returncode == 1 and "not empty" in done.stderr, f"a full --out: {done.stderr!r}")
done = subprocess.run([rig, "sweep", bad_value, "--out", os.path.join(tmp, "full"), "--resume"],
                      capture_output=True, text=True)
check(done.returncode == 1 and "holds no campaign" in done.stderr, f"--resume without a campaign: {done.stderr!r}")

# --- rig run --check --variants, which the sweep relies on ---------------------------------------
variants = os.path.join(tmp, "variants.json")
with open(variants, "w") as f:
    json.dump([["controller.mu=0.3"], ["controller.mu=-1"], ["controller.mux=1"], ["grasp.object_center_m=[0, 0, 2.0]"]],
              f)
done = subprocess.run([rig, "run", LIFT, "--check", "--in-process", "--variants", variants], capture_output=True,
                      text=True)
lines = [json.loads(line) for line in done.stdout.splitlines()]
check(done.returncode == 1 and [l["ok"] for l in lines] == [True, False, False, False], f"--variants: {done.stdout!r}")
# In process the run itself is built: a grasp out of the fingers' reach is found by the check.
check("cannot reach its site" in lines[3].get("error", ""), f"an unreachable grasp: {lines[3]}")
check("mu: 0.3" in lines[0].get("resolved", "") and "mode: in-process" in lines[0].get("resolved", ""),
      "the resolved configuration has the override and the mode")
check("controller.mux: unknown key" in lines[2].get("error", ""), f"the unknown key named: {lines[2]}")
done = subprocess.run([rig, "run", LIFT, "--check", "--out", tmp], capture_output=True, text=True)
check(done.returncode == 1 and "--out does not apply with --check" in done.stderr, f"--check --out: {done.stderr!r}")
done = subprocess.run([rig, "run", LIFT, "--variants", variants], capture_output=True, text=True)
check(done.returncode != 0 and "--check" in done.stderr, f"--variants without --check: {done.stderr!r}")

if failures:
    print(f"{len(failures)} failure(s)")
    sys.exit(1)
print("sweep_campaign_test: all passed")
