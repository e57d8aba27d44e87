#!/usr/bin/python3
"""The module says what `gfo solve` says on the same inputs: status, reason, iterations, initial
point, certificate, objective, gap and forces, for the command's test problems and the optimizer's
regression inputs (controllers/gfo/tests/data/repro) with every algorithm, representation and the
other flags; and where the command refuses an input (exit 1, one line naming the field), the
module raises ValueError naming the same field.

Usage: cli_parity_test.py GFO_BINARY PROBLEMS_DIR REPRO_DIR   (the module on PYTHONPATH)
"""
import glob
import json
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import grasps
import handrig_gfo as gfo

GFO = PROBLEMS = REPRO = None
EXIT_CODE = {"optimal": 0, "invalid_input": 1, "infeasible": 2, "max_iterations": 3, "numerical_failure": 4}
FLAG = {"algorithm": "--algorithm", "representation": "--representation", "tolerance": "--tolerance",
        "initial": "--initial", "dikin_norm": "--dikin-norm", "max_iterations": "--max-iterations"}


def run_cli(path, **options):
    args = [GFO, "solve", path]
    for key, value in options.items():
        args += ["--history"] if key == "history" else [FLAG[key], str(value)]
    run = subprocess.run(args, capture_output=True, text=True, timeout=120)
    return run.returncode, (json.loads(run.stdout) if run.stdout.strip() else None), run.stderr


def close(a, b):
    return abs(a - b) <= 1e-12 * max(1.0, abs(a), abs(b))


class CliParityTest(unittest.TestCase):
    def assert_same(self, cli, ours, code):
        self.assertEqual(code, EXIT_CODE[cli["status"]], "gfo solve's exit status and its JSON disagree")
        self.assertEqual(ours.status, cli["status"])
        self.assertEqual(ours.reason, cli.get("reason"))
        self.assertEqual(ours.algorithm, cli["algorithm"])
        self.assertEqual(ours.representation, cli["representation"])
        self.assertEqual(ours.iterations, cli["iterations"])
        self.assertEqual(ours.inner_iterations, cli.get("inner_iterations", 0))
        self.assertEqual(ours.initial_point, cli["initial_point"]["method"])
        self.assertEqual(ours.initial_point_iterations, cli["initial_point"]["iterations"])
        if "certificate" in cli:
            self.assertIsNotNone(ours.certificate)
            self.assertTrue(all(close(a, b) for a, b in zip(ours.certificate, cli["certificate"])))
        else:
            self.assertIsNone(ours.certificate)
        if "duality_gap" in cli:
            self.assertTrue(close(ours.duality_gap, cli["duality_gap"]), (ours.duality_gap, cli["duality_gap"]))
        else:
            self.assertIsNone(ours.duality_gap)
        if cli.get("objective") is None:
            # No forces (none found, or no initial point to start from): neither prints any.
            self.assertNotIn("contacts", cli)
            self.assertIsNone(ours.objective)
            self.assertIsNone(ours.x)
            return
        for key in ("objective", "residual", "d2"):
            self.assertTrue(close(getattr(ours, key), cli[key]), (key, getattr(ours, key), cli[key]))
        self.assertEqual(len(ours.components), len(cli["contacts"]))
        for i, c in enumerate(cli["contacts"]):
            self.assertTrue(all(close(a, b) for a, b in zip(ours.forces[i], c["force"])), (i, ours.forces[i], c["force"]))
            self.assertEqual(len(ours.components[i]), len(c["components"]))
            self.assertTrue(all(close(a, b) for a, b in zip(ours.components[i], c["components"])))
            self.assertTrue(close(ours.normal_forces[i], c["normal_force"]))
            self.assertTrue(close(ours.torsions[i], c["torsion"]))
        if "history" in cli:
            self.assertEqual(len(ours.history["phi"]), len(cli["history"]))
            for key in ("phi", "step", "delta_p2", "d2"):
                self.assertTrue(all(close(a, h[key]) for a, h in zip(ours.history[key], cli["history"])), key)

    def compare(self, path, **options):
        with open(path) as f:
            problem = json.load(f)
        code, cli, _ = run_cli(path, **options)
        self.assertIsNotNone(cli, "gfo solve printed no JSON")
        ours = gfo.solve(problem["contacts"], problem["wrench"], **options)
        self.assert_same(cli, ours, code)
        return cli["status"]

    def problem_files(self):
        files = sorted(glob.glob(os.path.join(PROBLEMS, "*.json")) + glob.glob(os.path.join(PROBLEMS, "*", "*.json")))
        repro = sorted(glob.glob(os.path.join(REPRO, "*.json")))
        self.assertGreaterEqual(len(files), 5)
        self.assertGreaterEqual(len(repro), 5)
        return files + repro

    def test_ProblemsAndRepros_EveryAlgorithmAndRepresentation_SameVerdictAsGfoSolve(self):
        statuses = set()
        for path in self.problem_files():
            for rep in grasps.REPRESENTATIONS:
                for algorithm in grasps.ALGORITHMS:
                    with self.subTest(problem=os.path.basename(path), representation=rep, algorithm=algorithm):
                        statuses.add(self.compare(path, algorithm=algorithm, representation=rep))
        # The inputs reach every verdict but invalid_input (which is a ValueError here, below).
        self.assertEqual(statuses, {"optimal", "infeasible", "max_iterations", "numerical_failure"})

    def test_PaperProblem_EveryFlag_SameAsGfoSolve(self):
        paper = os.path.join(PROBLEMS, "paper.json")
        mixed = os.path.join(PROBLEMS, "four-soft.json")
        for path in (paper, mixed):
            for options in ({"tolerance": "paper"}, {"tolerance": "paper", "algorithm": "interior-point"},
                            {"initial": "han"}, {"initial": "han-blocks"}, {"initial": "gradient"},
                            {"initial": "centre-ray"}, {"initial": "dual"},
                            {"initial": "gradient", "algorithm": "dikin-euclidean", "dikin_norm": "spectral"},
                            {"initial": "gradient", "algorithm": "dikin-riemannian", "dikin_norm": "spectral"},
                            {"initial": "gradient", "algorithm": "dikin-euclidean", "max_iterations": 1},
                            {"initial": "gradient", "history": True},
                            {"initial": "gradient", "algorithm": "interior-point", "history": True},
                            {"algorithm": "dual-newton", "representation": "bhm", "history": True}):
                with self.subTest(problem=os.path.basename(path), **options):
                    self.compare(path, **options)

    def test_ForceLimits_InteriorPoint_SameAsGfoSolve(self):
        with tempfile.TemporaryDirectory() as scratch:
            with open(os.path.join(PROBLEMS, "paper.json")) as f:
                paper = json.load(f)
            # The unconstrained optimum has normal forces of 5.05 N: 6 N does not bind, 5 N does, and
            # 1 N on every finger cannot hold 5.88 N with mu = 0.5.
            statuses = []
            for limits in ([6.0, None, None], [5.0, None, None], [1.0, 1.0, 1.0]):
                problem = {"contacts": [dict(c, **({"max_normal_force": m} if m else {}))
                                        for c, m in zip(paper["contacts"], limits)], "wrench": paper["wrench"]}
                path = os.path.join(scratch, "limits.json")
                with open(path, "w") as f:
                    json.dump(problem, f)
                with self.subTest(limits=limits):
                    statuses.append(self.compare(path, algorithm="interior-point"))
            self.assertEqual(statuses, ["optimal", "optimal", "infeasible"])

    def test_RefusedInputs_ValueErrorNamesTheFieldGfoSolveNames(self):
        contact = {"position": [0.1, 0, 0], "normal": [-1, 0, 0], "model": "pcwf", "mu": 0.5}
        other = {"position": [-0.1, 0, 0], "normal": [1, 0, 0], "model": "pcwf", "mu": 0.5}
        zero = [0, 0, 0, 0, 0, 0]
        cases = [
            ("zero normal", {"contacts": [contact, dict(other, normal=[0, 0, 0])], "wrench": zero}, {}),
            ("mu zero", {"contacts": [dict(contact, mu=0)], "wrench": zero}, {}),
            ("mu negative", {"contacts": [contact, dict(other, mu=-0.5)], "wrench": zero}, {}),
            ("soft without mu_t", {"contacts": [dict(contact, model="soft")], "wrench": zero}, {}),
            ("soft mu_t zero", {"contacts": [dict(contact, model="soft", mu_t=0)], "wrench": zero}, {}),
            ("cost_weight zero", {"contacts": [dict(contact, cost_weight=0)], "wrench": zero}, {}),
            ("tangent parallel", {"contacts": [dict(contact, tangent=[2, 0, 0])], "wrench": zero}, {}),
            ("bad model", {"contacts": [dict(contact, model="hard")], "wrench": zero}, {}),
            ("unknown key", {"contacts": [dict(contact, max_normal_forse=3)], "wrench": zero}, {}),
            ("missing position", {"contacts": [{k: v for k, v in contact.items() if k != "position"}], "wrench": zero}, {}),
            ("short wrench", {"contacts": [contact], "wrench": [0, 0, 0]}, {}),
            ("wrench too large", {"contacts": [contact], "wrench": [0, 0, 2e9, 0, 0, 0]}, {}),
            ("too many contacts", {"contacts": [contact] * 501, "wrench": zero}, {}),
            ("limit zero", {"contacts": [dict(contact, max_normal_force=0)], "wrench": zero}, {"algorithm": "interior-point"}),
            ("limit without interior-point", {"contacts": [contact, dict(other, max_normal_force=3)], "wrench": zero}, {}),
        ]
        with tempfile.TemporaryDirectory() as scratch:
            path = os.path.join(scratch, "bad.json")
            for name, problem, options in cases:
                with self.subTest(name):
                    with open(path, "w") as f:
                        json.dump(problem, f)
                    code, out, err = run_cli(path, **options)
                    self.assertEqual(code, 1, err)
                    self.assertIsNone(out)
                    # "gfo: PATH: FIELD: what" (or "gfo: FIELD: what" for a flag conflict)
                    line = err.strip().removeprefix("gfo: ").removeprefix(path + ": ")
                    cli_field = line.split(": ")[0]
                    with self.assertRaises(ValueError) as raised:
                        gfo.solve(problem["contacts"], problem["wrench"], **options)
                    # The same field, or one inside it: for what gfo::check_contact refuses the
                    # command names the contact, the module the contact's key.
                    field = str(raised.exception).split(": ")[0]
                    self.assertTrue(field == cli_field or field.startswith(cli_field + "."),
                                    f"module: {raised.exception}; gfo solve: {err.strip()}")


if __name__ == "__main__":
    GFO, PROBLEMS, REPRO = sys.argv[1:4]
    unittest.main(argv=sys.argv[:1] + sys.argv[4:], verbosity=2)
