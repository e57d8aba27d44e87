#!/usr/bin/python3
"""The module against the independent numpy/cvxopt reference: the paper's problem with each of the
six algorithms in both representations against the reference script run live, and every case of
its fixtures (paper, 21 random feasible grasps, 4 infeasible) with each algorithm.

Usage: reference_test.py DATA_DIR GFO_REFERENCE_PY   (the module on PYTHONPATH)
"""
import importlib.util
import sys
import unittest

import numpy as np

import grasps
import handrig_gfo as gfo

DATA_DIR = REFERENCE_PY = None


def load_reference_module(path):
    spec = importlib.util.spec_from_file_location("gfo_reference", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class ReferenceTest(unittest.TestCase):
    def assert_matches(self, result, expected):
        """expected: the reference's answer (its JSON form) for one representation."""
        if expected["status"] == "infeasible":
            self.assertEqual(result.status, "infeasible")
            self.assertIsNotNone(result.reason)
            self.assertIsNone(result.x)
            return
        self.assertEqual(result.status, "optimal", result.reason)
        self.assertIsNone(result.reason)
        self.assertAlmostEqual(result.objective, expected["objective"], delta=1e-9 * abs(expected["objective"]))
        self.assertLess(result.residual, 1e-9)
        self.assertLessEqual(result.duality_gap, 1e-9)
        self.assertEqual(len(result.components), len(expected["contacts"]))
        for i, c in enumerate(expected["contacts"]):
            np.testing.assert_allclose(result.components[i], c["x"], rtol=0, atol=1e-7, err_msg=f"contact {i} x")
            np.testing.assert_allclose(result.forces[i], c["force"], rtol=0, atol=1e-7, err_msg=f"contact {i} force")
            self.assertAlmostEqual(result.normal_forces[i], c["normal_force"], delta=1e-7)
            self.assertAlmostEqual(result.torsions[i], c["torsion"], delta=1e-7)
        np.testing.assert_allclose(result.x, np.concatenate([c["x"] for c in expected["contacts"]]), rtol=0, atol=1e-7)

    def test_PaperProblem_EachAlgorithmBothRepresentations_MatchesLiveReference(self):
        reference = load_reference_module(REFERENCE_PY)
        problem = {"contacts": [{k: [float(v) for v in c[k]] if k in ("position", "normal") else c[k] for k in c}
                                for c in grasps.paper_contacts()],
                   "wrench": grasps.PAPER_WRENCH}
        for rep in grasps.REPRESENTATIONS:
            expected = reference.solve(problem, rep)
            self.assertEqual(expected["status"], "optimal")
            for algorithm in grasps.ALGORITHMS:
                with self.subTest(representation=rep, algorithm=algorithm):
                    result = gfo.solve(problem["contacts"], np.array(problem["wrench"]),
                                       algorithm=algorithm, representation=rep)
                    self.assertEqual(result.algorithm, algorithm)
                    self.assertEqual(result.representation, rep)
                    self.assert_matches(result, expected)

    def test_EveryFixtureCase_EachAlgorithmBothRepresentations_MatchesReference(self):
        cases = grasps.reference_cases(DATA_DIR)
        self.assertGreaterEqual(len(cases), 25)
        kinds = set()
        for case in cases:
            for rep in grasps.REPRESENTATIONS:
                expected = case["expected"][rep]
                kinds.add(expected["status"])
                for algorithm in grasps.ALGORITHMS:
                    with self.subTest(case=case["name"], representation=rep, algorithm=algorithm):
                        result = gfo.solve(case["problem"]["contacts"], case["problem"]["wrench"],
                                           algorithm=algorithm, representation=rep)
                        self.assert_matches(result, expected)
        self.assertEqual(kinds, {"optimal", "infeasible"})

    def test_InitialPointMethods_EachReachesTheReferenceOptimum_AndSaysWhichRan(self):
        paper = grasps.reference_case(DATA_DIR, "paper")
        mixed = grasps.reference_case(DATA_DIR, "random_09_k5_mixed")
        # On the paper's grasp every method finds its point (auto: the dual's, HHM's closed form).
        for initial, ran in (("auto", "dual"), ("dual", "dual"), ("centre-ray", "centre-ray"),
                             ("han", "han"), ("han-blocks", "han-blocks"), ("gradient", "gradient")):
            with self.subTest(grasp="paper", initial=initial):
                result = gfo.solve(paper["problem"]["contacts"], paper["problem"]["wrench"], initial=initial)
                self.assert_matches(result, paper["expected"]["hhm"])
                self.assertEqual(result.initial_point, ran)
        # On this one the centre ray leaves a cone. In HHM auto's dual start gets there; BHM has no
        # closed-form dual, and there auto goes on from the failed ray to Han's phase I in the
        # block structure. The gradient method hands over to the paper's Han (docs/gfo.md);
        # initial_point names the method that found the point.
        for initial, representation, ran in (("auto", "hhm", "dual"), ("dual", "hhm", "dual"),
                                             ("auto", "bhm", "han-blocks"), ("han-blocks", "hhm", "han-blocks"),
                                             ("han", "hhm", "han"), ("gradient", "hhm", "han")):
            with self.subTest(grasp="random_09_k5_mixed", initial=initial, representation=representation):
                result = gfo.solve(mixed["problem"]["contacts"], mixed["problem"]["wrench"], initial=initial,
                                   representation=representation)
                self.assert_matches(result, mixed["expected"][representation])
                self.assertEqual(result.initial_point, ran)
                self.assertGreater(result.initial_point_iterations, 0)
        # The dual start is HHM's: asked for in BHM it is refused, the field named.
        with self.assertRaisesRegex(ValueError, "^initial: the dual initial point is defined for the HHM"):
            gfo.solve(mixed["problem"]["contacts"], mixed["problem"]["wrench"], initial="dual", representation="bhm")
        # The centre ray alone: no initial point, so no forces, and the reason says why.
        result = gfo.solve(mixed["problem"]["contacts"], mixed["problem"]["wrench"], initial="centre-ray")
        self.assertEqual(result.status, "max_iterations")
        self.assertIn("initial-point method", result.reason)
        self.assertEqual(result.initial_point, "centre-ray")
        self.assertIsNone(result.x)
        self.assertIsNone(result.objective)

if __name__ == "__main__":
    DATA_DIR, REFERENCE_PY = sys.argv[1:3]
    unittest.main(argv=sys.argv[:1] + sys.argv[3:], verbosity=2)
