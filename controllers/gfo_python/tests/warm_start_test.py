#!/usr/bin/python3
"""Warm starts from a previous result (gfo::solve_warm through Solver.solve_warm).

Expected values come from the reference fixtures and the grasp's symmetry: sliding all three of
the paper's contacts along the equator by the same angle turns the grasp about z, which leaves its
wrench (0, 0, -5.88, 0, 0, 0) unchanged, so the optimum has the reference's objective and the
reference's forces turned by that angle.

Usage: warm_start_test.py DATA_DIR   (the module on PYTHONPATH)
"""
import sys
import unittest

import numpy as np

import grasps
import handrig_gfo as gfo

DATA_DIR = None
SLIDE = 1e-3 / 0.110  # 1 mm along the equator of the 110 mm sphere [rad]


class WarmStartTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.paper = grasps.reference_case(DATA_DIR, "paper")

    def assert_paper_optimum(self, result, rep, turn=0.0):
        expected = self.paper["expected"][rep]
        self.assertEqual(result.status, "optimal", result.reason)
        self.assertAlmostEqual(result.objective, expected["objective"], delta=1e-9 * abs(expected["objective"]))
        forces = np.array([c["force"] for c in expected["contacts"]]) @ grasps.rotation_z(turn).T
        np.testing.assert_allclose(result.forces, forces, rtol=0, atol=1e-7)

    def test_AfterOneMillimetreSlide_WarmStartsFromTheLastForces_AndReachesTheTurnedOptimum(self):
        for rep in grasps.REPRESENTATIONS:
            for algorithm in grasps.ALGORITHMS:
                with self.subTest(representation=rep, algorithm=algorithm):
                    # From the paper's other initial point: a cold solve from the default centre ray
                    # needs no iteration on this symmetric grasp, which a warm start could not save.
                    solver = gfo.Solver(grasps.paper_contacts(), rep)
                    first = solver.solve(grasps.PAPER_WRENCH, algorithm=algorithm, initial="gradient")
                    self.assert_paper_optimum(first, rep)
                    self.assertFalse(first.warm_started)
                    moved = grasps.paper_contacts(SLIDE)
                    warm = solver.solve_warm(grasps.PAPER_WRENCH, moved, algorithm=algorithm, initial="gradient")
                    self.assert_paper_optimum(warm, rep, SLIDE)
                    cold = gfo.Solver(moved, rep).solve(grasps.PAPER_WRENCH, algorithm=algorithm, initial="gradient")
                    self.assert_paper_optimum(cold, rep, SLIDE)
                    if algorithm != "dual-newton":  # the dual restarts from its multipliers instead
                        self.assertTrue(warm.warm_started)
                        self.assertEqual(warm.initial_point, "warm")
                        self.assertEqual(warm.initial_point_iterations, 0)
                    self.assertLessEqual(warm.iterations, cold.iterations)

    def test_NewTangents_ForcesCarriedOverThroughTheObjectFrame(self):
        # paper_tangent_z is the paper's grasp with every t1 along z: each contact frame turns by
        # 90 degrees, and the last forces must be re-expressed in the new frames, not reused.
        turned = grasps.reference_case(DATA_DIR, "paper_tangent_z")
        for rep in grasps.REPRESENTATIONS:
            with self.subTest(representation=rep):
                solver = gfo.Solver(self.paper["problem"]["contacts"], rep)
                self.assert_paper_optimum(solver.solve(grasps.PAPER_WRENCH), rep)
                warm = solver.solve_warm(turned["problem"]["wrench"], turned["problem"]["contacts"])
                expected = turned["expected"][rep]
                self.assertEqual(warm.status, "optimal")
                self.assertTrue(warm.warm_started)
                self.assertAlmostEqual(warm.objective, expected["objective"], delta=1e-9 * abs(expected["objective"]))
                np.testing.assert_allclose(warm.x, np.concatenate([c["x"] for c in expected["contacts"]]), atol=1e-7)

    def test_PreviousForcesGiven_StartsThere_OrColdWhereNotAdmissible(self):
        for rep in grasps.REPRESENTATIONS:
            with self.subTest(representation=rep):
                solver = gfo.Solver(grasps.paper_contacts(), rep)
                optimum = solver.solve(grasps.PAPER_WRENCH, initial="gradient")
                fresh = gfo.Solver(grasps.paper_contacts(), rep)
                warm = fresh.solve_warm(grasps.PAPER_WRENCH, previous=optimum.x, initial="gradient")
                self.assert_paper_optimum(warm, rep)
                self.assertTrue(warm.warm_started)
                self.assertEqual(warm.iterations, 0)
                # Pulling forces (negative normal components) lie outside every cone.
                pulling = -np.ones(solver.force_dim)
                cold = solver.solve_warm(grasps.PAPER_WRENCH, previous=pulling, initial="gradient")
                self.assert_paper_optimum(cold, rep)
                self.assertFalse(cold.warm_started)
                self.assertEqual(cold.initial_point, "gradient")
                # Not finite: no error, the library solves cold.
                cold = solver.solve_warm(grasps.PAPER_WRENCH, previous=np.full(solver.force_dim, np.nan))
                self.assert_paper_optimum(cold, rep)
                self.assertFalse(cold.warm_started)

    def test_NoPreviousSolve_SolvesCold(self):
        result = gfo.Solver(grasps.paper_contacts()).solve_warm(grasps.PAPER_WRENCH)
        self.assert_paper_optimum(result, "hhm")
        self.assertFalse(result.warm_started)
        self.assertEqual(result.initial_point, "dual")

    def test_RefusedUpdate_KeepsTheLastGraspForTheNextWarmStart(self):
        solver = gfo.Solver(grasps.paper_contacts())
        solver.solve(grasps.PAPER_WRENCH)
        bad = grasps.paper_contacts(SLIDE)
        bad[2]["normal"] = [0.0, 0.0, 0.0]
        with self.assertRaisesRegex(ValueError, r"^contacts\[2\]\.normal: "):
            solver.solve_warm(grasps.PAPER_WRENCH, bad)
        result = solver.solve_warm(grasps.PAPER_WRENCH)  # the paper's contacts, as last accepted
        self.assert_paper_optimum(result, "hhm")
        self.assertTrue(result.warm_started)
        self.assertEqual(result.iterations, 0)

    def test_ForceLimits_WarmFromLastRefused_WarmFromPreviousHonoursThem(self):
        # A 5 N limit on contact 0 binds (the free optimum presses 5.05 N).
        limited = grasps.paper_contacts()
        limited[0]["max_normal_force"] = 5.0
        solver = gfo.Solver(limited)
        first = solver.solve(grasps.PAPER_WRENCH, algorithm="interior-point")
        self.assertEqual(first.status, "optimal")
        self.assertLess(first.normal_forces[0], 5.0)
        # gfo::solve_warm(formulation, settings, workspace) takes no limits: refused, not dropped.
        with self.assertRaisesRegex(ValueError, r"^contacts\[0\]\.max_normal_force: .*warm start"):
            solver.solve_warm(grasps.PAPER_WRENCH, algorithm="interior-point")
        # The last cycle's forces under a tighter 4.9 N limit lie strictly inside this one's. (Not
        # this solve's own optimum: 2e-10 N from its limit, the barrier's Newton system there is
        # singular to working precision in a build without FMA, the sanitizer build's.)
        tighter = grasps.paper_contacts()
        tighter[0]["max_normal_force"] = 4.9
        before = gfo.solve(tighter, grasps.PAPER_WRENCH, algorithm="interior-point")
        self.assertEqual(before.status, "optimal")
        warm = solver.solve_warm(grasps.PAPER_WRENCH, previous=before.x, algorithm="interior-point")
        self.assertEqual(warm.status, "optimal", warm.reason)
        self.assertTrue(warm.warm_started)
        self.assertLess(warm.normal_forces[0], 5.0)
        self.assertAlmostEqual(warm.objective, first.objective, delta=1e-9 * abs(first.objective))


if __name__ == "__main__":
    DATA_DIR = sys.argv[1]
    unittest.main(argv=sys.argv[:1] + sys.argv[2:], verbosity=2)
