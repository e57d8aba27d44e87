#!/usr/bin/python3
"""The solve releases the GIL: other Python threads run while it runs.

A worker thread times its call from Python (a before, b after) and gets the C++ solve's own
duration d back (Result.solve_time_us). Wherever the C++ solve [s, s + d] sat inside [a, b], it
contained [b - d, a + d] (non-empty when the call's overhead is less than the solve). If the solve
held the GIL, no other thread could run Python in that interval: a main-thread timestamp
(time.monotonic, read while holding the GIL) inside it, or two threads' intervals overlapping,
cannot happen with the GIL held. No wall-clock speed is asserted.

Usage: gil_test.py   (the module on PYTHONPATH)
"""
import threading
import time
import unittest

import grasps
import handrig_gfo as gfo

# 200 contacts with Han's phase I in the dense reduced coordinates: about 0.3 s per solve here.
CONTACTS, WRENCH = grasps.large_grasp(200, seed=1)


def timed_solve(solver, out):
    a = time.monotonic()
    result = solver.solve(WRENCH, initial="han")
    b = time.monotonic()
    out.append((a, b, result.solve_time_us * 1e-6, result))


def inside_the_solve(a, b, d):
    """The part of [a, b] that lay inside the C++ solve wherever it sat."""
    return b - d, a + d


class GilTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.alone = gfo.Solver(CONTACTS).solve(WRENCH, initial="han")
        assert cls.alone.status == "optimal", cls.alone

    def assert_same_optimum(self, result):
        self.assertEqual(result.status, "optimal")
        self.assertEqual(result.iterations, self.alone.iterations)
        self.assertAlmostEqual(result.objective, self.alone.objective, delta=1e-12 * abs(self.alone.objective))

    def test_LongSolveInAThread_MainThreadRunsPythonMeanwhile(self):
        solver = gfo.Solver(CONTACTS)
        out, ticks = [], []
        worker = threading.Thread(target=timed_solve, args=(solver, out))
        worker.start()
        last = 0.0
        while worker.is_alive():
            now = time.monotonic()
            if now - last >= 1e-3:  # a timestamp a millisecond, not millions
                ticks.append(now)
                last = now
        worker.join()
        a, b, d, result = out[0]
        self.assert_same_optimum(result)
        low, high = inside_the_solve(a, b, d)
        self.assertLess(low, high, f"call {b - a:.4f} s, solve {d:.4f} s: the overhead hides the solve")
        during = [t for t in ticks if low <= t <= high]
        self.assertGreater(len(during), 0, f"no Python ran in the main thread during [{low}, {high}]")

    def test_TwoSolversInTwoThreads_TheirSolvesOverlap(self):
        solvers = [gfo.Solver(CONTACTS), gfo.Solver(CONTACTS)]
        barrier = threading.Barrier(2)
        outs = [[], []]

        def run(i):
            barrier.wait()
            timed_solve(solvers[i], outs[i])

        threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        intervals = []
        for out in outs:
            a, b, d, result = out[0]
            self.assert_same_optimum(result)
            intervals.append(inside_the_solve(a, b, d))
            self.assertLess(*intervals[-1])
        self.assertLess(max(i[0] for i in intervals), min(i[1] for i in intervals),
                        f"the two C++ solves did not run at the same time: {intervals}")

    def test_OneSolverFromTwoThreads_SolvesInTurn_BothCorrect(self):
        solver = gfo.Solver(CONTACTS)
        outs = [[], []]
        threads = [threading.Thread(target=timed_solve, args=(solver, outs[i])) for i in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        for out in outs:
            self.assert_same_optimum(out[0][3])


if __name__ == "__main__":
    unittest.main(verbosity=2)
