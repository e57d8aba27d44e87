#!/usr/bin/python3
"""Bad input raises ValueError naming the field (wrong shapes and types, NaN, zero normals, mu <= 0,
values past the library's limits, unknown names), through the one-shot solve and a Solver alike,
and the interpreter lives on to solve the next problem. A normal of any non-zero length is not an
error: the library uses its direction (as `gfo solve` does).

Usage: input_errors_test.py   (the module on PYTHONPATH)
"""
import math
import unittest

import numpy as np

import grasps
import handrig_gfo as gfo


def with_contact(index, **changes):
    contacts = grasps.paper_contacts()
    contacts[index] = dict(contacts[index], **changes)
    for key, value in changes.items():
        if value is ...:
            del contacts[index][key]
    return contacts


class InputErrorsTest(unittest.TestCase):
    def assert_refused(self, field, call):
        with self.assertRaises(ValueError) as raised:
            call()
        message = str(raised.exception)
        self.assertTrue(message.startswith(field + ": "), f"{message!r} does not name {field}")
        self.assertGreater(len(message), len(field) + 2)
        return message

    def test_BadContactValues_NameTheContactAndKey_OneShotAndSolver(self):
        nan = float("nan")
        cases = [
            ("contacts[1].position", with_contact(1, position=[0.1, 0.0])),           # shape (2,)
            ("contacts[1].position", with_contact(1, position=[[0.1, 0.0, 0.0]])),    # shape (1, 3)
            ("contacts[1].position", with_contact(1, position="0.1 0 0")),
            ("contacts[1].position", with_contact(1, position=[nan, 0.0, 0.0])),
            ("contacts[1].position", with_contact(1, position=[2e3, 0.0, 0.0])),      # kMaxPositionM
            ("contacts[1].position", with_contact(1, position=...)),                  # missing
            ("contacts[0].normal", with_contact(0, normal=[0.0, 0.0, 0.0])),
            ("contacts[0].normal", with_contact(0, normal=np.array([nan, 1.0, 0.0]))),
            ("contacts[0].normal", with_contact(0, normal=[math.inf, 0.0, 0.0])),
            ("contacts[0].normal", with_contact(0, normal=np.zeros(4))),
            ("contacts[2].mu", with_contact(2, mu=0.0)),
            ("contacts[2].mu", with_contact(2, mu=-0.5)),
            ("contacts[2].mu", with_contact(2, mu=nan)),
            ("contacts[2].mu", with_contact(2, mu=2e3)),                              # kMaxFrictionCoefficient
            ("contacts[2].mu", with_contact(2, mu="0.5")),
            ("contacts[2].mu", with_contact(2, mu=...)),
            ("contacts[2].mu_t", with_contact(2, model="soft")),                      # soft without mu_t
            ("contacts[2].mu_t", with_contact(2, model="soft", mu_t=-0.01)),
            ("contacts[2].mu_t", with_contact(2, model="soft", mu_t=2e3)),
            ("contacts[0].model", with_contact(0, model="point")),
            ("contacts[0].model", with_contact(0, model=3)),
            ("contacts[0].tangent", with_contact(0, tangent=[1.0, 0.0])),
            ("contacts[0].tangent", with_contact(0, tangent=[nan, 0.0, 1.0])),
            ("contacts[0].tangent", with_contact(0, tangent=-2 * grasps.paper_contacts()[0]["normal"])),
            ("contacts[0].cost_weight", with_contact(0, cost_weight=0.0)),
            ("contacts[0].cost_weight", with_contact(0, cost_weight=1e7)),           # kMaxCostWeight
            ("contacts[0].max_normal_force", with_contact(0, max_normal_force=-1.0)),
            ("contacts[0].max_normal_force", with_contact(0, max_normal_force=nan)),
            ("contacts[0].max_normal_force", with_contact(0, max_normal_force=0.0)),
            ("contacts[0].max_normal_force", with_contact(0, max_normal_force=-0.0)),
            ("contacts[0].max_normal_force", with_contact(0, max_normal_force=math.inf)),
            ("contacts[0].max_normal_force", with_contact(0, max_normal_force="4.5")),
            ("contacts[0].mu_torsion", with_contact(0, mu_torsion=0.01)),             # unknown key
        ]
        for field, contacts in cases:
            with self.subTest(field=field, contact=contacts[int(field[9])]):
                self.assert_refused(field, lambda: gfo.solve(contacts, grasps.PAPER_WRENCH, algorithm="interior-point"))
                self.assert_refused(field, lambda: gfo.Solver(contacts))
                # and as new contacts for a Solver made from good ones of the same models
                good = [dict(g, model="soft", mu_t=0.01) if c.get("model") == "soft" else g
                        for g, c in zip(grasps.paper_contacts(), contacts)]
                solver = gfo.Solver(good)
                self.assert_refused(field, lambda: solver.solve(grasps.PAPER_WRENCH, contacts, algorithm="interior-point"))

    def test_NormalForceLimitNotPositive_SaysItMustBePositive(self):
        for bad in (0.0, -0.0, -4.5, float("nan"), math.inf, 0):
            with self.subTest(max_normal_force=bad):
                message = self.assert_refused("contacts[2].max_normal_force", lambda: gfo.solve(
                    with_contact(2, max_normal_force=bad), grasps.PAPER_WRENCH, algorithm="interior-point"))
                self.assertIn("> 0", message)
        # A positive limit, however small, is a limit: here one no admissible force meets.
        result = gfo.solve(with_contact(2, max_normal_force=1e-3), grasps.PAPER_WRENCH, algorithm="interior-point")
        self.assertEqual(result.status, "infeasible")

    def test_BadContactList_NamesContacts(self):
        contact = grasps.paper_contacts()[0]
        self.assert_refused("contacts", lambda: gfo.solve([], grasps.PAPER_WRENCH))
        self.assert_refused("contacts", lambda: gfo.solve(contact, grasps.PAPER_WRENCH))  # a dict, not a list
        self.assert_refused("contacts", lambda: gfo.solve(None, grasps.PAPER_WRENCH))
        message = self.assert_refused("contacts", lambda: gfo.solve([contact] * (gfo.MAX_CONTACTS + 1), grasps.PAPER_WRENCH))
        self.assertIn("kMaxContacts", message)
        self.assert_refused("contacts[1]", lambda: gfo.solve([contact, [0.1, 0, 0]], grasps.PAPER_WRENCH))
        solver = gfo.Solver(grasps.paper_contacts())
        self.assert_refused("contacts", lambda: solver.solve(grasps.PAPER_WRENCH, grasps.paper_contacts()[:2]))
        soft = with_contact(1, model="soft", mu_t=0.01)
        self.assert_refused("contacts[1].model", lambda: solver.solve(grasps.PAPER_WRENCH, soft))

    def test_BadWrench_NamesWrench(self):
        for wrench in ([0, 0, -5.88], np.zeros((6, 1)), "000000", None, [0, 0, float("nan"), 0, 0, 0],
                       [0, 0, float("-inf"), 0, 0, 0], [0, 0, -2e9, 0, 0, 0]):
            with self.subTest(wrench=wrench):
                self.assert_refused("wrench", lambda: gfo.solve(grasps.paper_contacts(), wrench))
                self.assert_refused("wrench", lambda: gfo.Solver(grasps.paper_contacts()).solve(wrench))

    def test_BadSettings_NameTheSetting(self):
        contacts, wrench = grasps.paper_contacts(), grasps.PAPER_WRENCH
        for field, options in (("algorithm", {"algorithm": "newton"}), ("algorithm", {"algorithm": 4}),
                               ("representation", {"representation": "HHM"}), ("tolerance", {"tolerance": "loose"}),
                               ("initial", {"initial": "centre_ray"}), ("dikin_norm", {"dikin_norm": "euclidean"}),
                               ("max_iterations", {"max_iterations": 0}), ("max_iterations", {"max_iterations": 2.5}),
                               ("max_iterations", {"max_iterations": 2**40}), ("history", {"history": "yes"})):
            with self.subTest(**options):
                self.assert_refused(field, lambda: gfo.solve(contacts, wrench, **options))
        self.assert_refused("history_capacity", lambda: gfo.Solver(contacts, history_capacity=-1))
        solver = gfo.Solver(contacts)
        self.assert_refused("history", lambda: solver.solve(wrench, history=True))  # no capacity
        self.assert_refused("previous", lambda: solver.solve_warm(wrench, previous=np.zeros(8)))
        self.assert_refused("previous", lambda: solver.solve_warm(wrench, previous="forces"))
        limited = with_contact(1, max_normal_force=4.0)
        self.assert_refused("contacts[1].max_normal_force", lambda: gfo.solve(limited, wrench))  # not interior-point

    def test_NonUnitNormal_UsedByItsDirection_AsGfoSolveDoes(self):
        unit = gfo.solve(grasps.paper_contacts(), grasps.PAPER_WRENCH)
        for scale in (2.0, 1e-3, 1e300):
            with self.subTest(scale=scale):
                scaled = [dict(c, normal=scale * c["normal"]) for c in grasps.paper_contacts()]
                result = gfo.solve(scaled, grasps.PAPER_WRENCH)
                self.assertEqual(result.status, "optimal")
                self.assertAlmostEqual(result.objective, unit.objective, delta=1e-12 * abs(unit.objective))
                np.testing.assert_allclose(result.forces, unit.forces, rtol=0, atol=1e-12)

    def test_AfterEveryRefusal_TheInterpreterSolvesTheNextProblem(self):
        for _ in range(3):
            for bad in (with_contact(0, normal=[0, 0, 0]), with_contact(1, mu=-1), with_contact(2, position=[1])):
                with self.assertRaises(ValueError):
                    gfo.solve(bad, grasps.PAPER_WRENCH)
        self.assertEqual(gfo.solve(grasps.paper_contacts(), grasps.PAPER_WRENCH).status, "optimal")


if __name__ == "__main__":
    unittest.main(verbosity=2)
