#!/usr/bin/python3
"""Self-test of gfo_reference.py (plain asserts; exit code 0 on success).

Run: /usr/bin/python3 test_reference.py   (takes ~2 s)
Units: forces N, positions m, torques N*m; objectives dimensionless.
"""

import json
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import gfo_reference as ref  # noqa: E402
import make_fixtures as fx  # noqa: E402

ATOL = 1e-9


def close(a, b, tol=ATOL):
    """True if |a - b| <= tol elementwise (absolute tolerance)."""
    return bool(np.all(np.abs(np.asarray(a) - np.asarray(b)) <= tol))


def test_frames():
    """R = [t1 t2 n] orthonormal, right-handed; default t1 by the tie rule."""
    R = ref.contact_frame([-1.0, 0.0, 0.0])        # tie y/z -> e_y
    assert close(R[:, 0], [0, 1, 0]) and close(R[:, 1], [0, 0, -1])
    R = ref.contact_frame([0.5, -0.8, 0.0])        # smallest |n_k| is z
    assert close(R[:, 0], [0, 0, 1])
    R = ref.contact_frame([0.0, 0.0, 2.0])         # tie x/y -> e_x
    assert close(R[:, 0], [1, 0, 0]) and close(R[:, 1], [0, 1, 0])
    R = ref.contact_frame([1.0, 1.0, 0.3], tangent=[1.0, 2.0, 3.0])
    n = np.array([1.0, 1.0, 0.3]) / np.linalg.norm([1.0, 1.0, 0.3])
    t = np.array([1.0, 2.0, 3.0])
    t1 = t - t.dot(n) * n
    assert close(R[:, 0], t1 / np.linalg.norm(t1)) and close(R[:, 2], n)
    assert close(R.T @ R, np.eye(3), 1e-14) and abs(np.linalg.det(R) - 1) < 1e-14


def test_grasp_map():
    """G x equals the directly summed wrench (forces; p x f + x4 n)."""
    rng = np.random.default_rng(1)
    problem = fx.random_problem(rng, 4, "mixed")
    model = ref.build(problem)
    x = rng.normal(size=model["N"])
    w = np.zeros(6)
    for c, sl in zip(model["contacts"], model["slices"]):
        xi = x[sl]
        f = xi[0] * c["R"][:, 0] + xi[1] * c["R"][:, 1] + xi[2] * c["n"]
        w[:3] += f
        w[3:] += np.cross(c["p"], f) + (xi[3] * c["n"] if c["l"] == 4 else 0)
    assert close(model["G"] @ x, w, 1e-13)


def explicit_cone_matrix(rep, model_name, xi, mu, mu_t):
    """Cone matrix written out element by element from eqs. (4), (5), (7), (8)."""
    if rep == "hhm" and model_name == "pcwf":
        x1, x2, x3 = xi
        return np.array([[mu * x3 + x1, x2], [x2, mu * x3 - x1]])
    if rep == "hhm":
        x1, x2, x3, x4 = xi
        return np.array([[x3 + x1 / mu, x2 / mu - 1j * x4 / mu_t],
                         [x2 / mu + 1j * x4 / mu_t, x3 - x1 / mu]])
    if model_name == "pcwf":
        x1, x2, x3 = xi
        return np.array([[mu * x3, 0, x1], [0, mu * x3, x2],
                         [x1, x2, mu * x3]])
    x1, x2, x3, x4 = xi
    return np.array([[x3, 0, 0, x1 / mu], [0, x3, 0, x2 / mu],
                     [0, 0, x3, x4 / mu_t],
                     [x1 / mu, x2 / mu, x4 / mu_t, x3]])


def test_cone_matrices_and_derivatives():
    """Cone maps match eqs. 4-8; det identities; FD check of grad/Hessian."""
    rng = np.random.default_rng(2)
    mu, mu_t = 0.6, 0.02
    for name in ("pcwf", "soft"):
        c = {"model": name, "mu": mu, "mu_t": mu_t if name == "soft" else None,
             "l": ref.MODEL_DIM[name]}
        xi = np.array(fx.random_interior_x(rng, name, mu, mu_t))
        Ms = {}
        for rep in ref.REPRESENTATIONS:
            M = ref.cone_matrix(ref.cone_basis(c, rep), xi)
            assert close(M, explicit_cone_matrix(rep, name, xi, mu, mu_t),
                         1e-15)
            Ms[rep] = M
        ldP = math.log(np.linalg.det(Ms["hhm"]).real)
        ldQ = math.log(np.linalg.det(Ms["bhm"]))
        # pcwf: det Q = mu x3 det P; soft: det Q = x3^2 det P
        extra = math.log(mu * xi[2]) if name == "pcwf" else 2 * math.log(xi[2])
        assert abs(ldQ - (extra + ldP)) < 1e-12
    problem = fx.random_problem(np.random.default_rng(3), 5, "mixed")
    for rep in ref.REPRESENTATIONS:
        model = ref.build(problem, rep)
        # a generic point strictly inside every cone (G x = w not needed)
        x = np.concatenate([fx.random_interior_x(rng, c["model"], c["mu"],
                                                 c["mu_t"])
                            for c in model["contacts"]])
        f, g, H = ref.evaluate(model, x)
        h = 1e-6
        for j in range(model["N"]):
            e = np.zeros(model["N"])
            e[j] = h
            fp, gp, _ = ref.evaluate(model, x + e)
            fm, gm, _ = ref.evaluate(model, x - e)
            assert abs((fp - fm) / (2 * h) - g[j]) < 1e-6 * (1 + abs(g[j]))
            assert close((gp - gm) / (2 * h), H[:, j], 1e-5 * (1 + abs(H).max()))


def test_paper():
    """Check (i): Section VIII-A sphere, closed-form optimum by symmetry.

    Each contact carries z-force -5.88/3 = -1.96 N (a = 1.96) and no
    horizontal tangential force; with u = mu x3:
      HHM: Phi/3 = 2u - log(u^2 - a^2), stationary at u^2 - u - a^2 = 0.
      BHM: Phi/3 = 3u - log u - log(u^2 - a^2),
           stationary at 3u^3 - 3u^2 - 3a^2 u + a^2 = 0 (root u > a).
    Frames: contacts 1, 3 (v = +-2pi/3) have t1 = +z, so x1 = -1.96, x2 = 0.
    Contact 2 (normal -x) has t1 = +y by the tie rule (|n_y| = |n_z| = 0)
    and t2 = n x t1 = -z, so x1 = 0, x2 = +1.96. With explicit tangent +z
    ("paper_tangent_z") every contact has x1 = -1.96, x2 = 0.
    """
    a, mu = 1.96, 0.5
    u_h = (1 + math.sqrt(1 + 4 * a * a)) / 2
    roots = np.roots([3, -3, -3 * a * a, a * a])
    u_b = max(r.real for r in roots if abs(r.imag) < 1e-12)
    assert u_b > a
    want = {"hhm": (u_h / mu, 3 * (2 * u_h - math.log(u_h ** 2 - a * a))),
            "bhm": (u_b / mu, 3 * (3 * u_b - math.log(u_b)
                                   - math.log(u_b ** 2 - a * a)))}
    for tangent_z in (False, True):
        problem = fx.paper_problem(tangent_z)
        xs = {}
        for rep in ref.REPRESENTATIONS:
            res = ref.solve(problem, rep)
            assert res["status"] == "optimal"
            x3, phi = want[rep]
            assert abs(res["objective"] - phi) < 1e-12, (res["objective"], phi)
            for i, c in enumerate(res["contacts"]):
                assert abs(c["normal_force"] - x3) < 1e-12
                assert abs(c["force"][2] + 5.88 / 3) < 1e-12
                if tangent_z or i != 1:
                    assert close(c["x"][:2], [-1.96, 0.0], 1e-12), c["x"]
                else:
                    assert close(c["x"][:2], [0.0, 1.96], 1e-12), c["x"]
            xs[rep] = np.array(res["x"])
        # (iii) the two representations have different optima
        assert np.max(np.abs(xs["hhm"] - xs["bhm"])) > 0.1


def test_opposing_pair():
    """Hand-derivable 1-D case: two opposing pcwf contacts, mu = 0.5, w = 0.

    G x = 0 leaves only the squeeze: x1 = x2 = 0, equal x3; u = mu x3.
      HHM: P = u I_2, per contact Tr P - log det P = 2u - 2 log u,
           minimized at u = 1: x3 = 2 N, Phi = 2 * 2 = 4.
      BHM: Q = u I_3, per contact Tr Q - log det Q = 3u - 3 log u,
           d/du = 3 - 3/u = 0 at u = 1: x3 = 2 N again, Phi = 2 * 3 = 6.
    """
    problem = fx.opposing_pair_problem()
    for rep, phi in (("hhm", 4.0), ("bhm", 6.0)):
        res = ref.solve(problem, rep)
        assert res["status"] == "optimal"
        assert abs(res["objective"] - phi) < 1e-12, res["objective"]
        for c in res["contacts"]:
            assert close(c["x"], [0.0, 0.0, 2.0], 1e-12), c["x"]


def test_normal_force_limits():
    """Limits x3 <= limit, on the opposing pair of test_opposing_pair (HHM).

    The squeeze keeps both normal forces equal (N) and Phi = 2 (2 mu N - 2 log(mu N))
    falls on (0, 2): a limit 1.5 on contact 0 is active, N = 1.5,
    Phi = 4 (0.75 - log 0.75), and its multiplier is -dPhi/dN = 4/N - 4 mu = 2/3.
    A limit 2.5 is inactive and leaves the optimum alone; a limit <= 0 is refused.
    """
    problem = fx.opposing_pair_problem()
    problem["contacts"][0]["max_normal_force"] = 1.5
    res = ref.solve(problem, "hhm")
    assert res["status"] == "optimal"
    assert abs(res["objective"] - 4 * (0.75 - math.log(0.75))) < 1e-12, res["objective"]
    for c in res["contacts"]:
        assert close(c["x"], [0.0, 0.0, 1.5], 1e-12), c["x"]
    (limit,) = res["active_limits"]
    assert limit["contact"] == 0 and abs(limit["multiplier"] - 2.0 / 3.0) < 1e-12, limit
    problem["contacts"][0]["max_normal_force"] = 2.5
    res = ref.solve(problem, "hhm")
    assert res["active_limits"] == [] and abs(res["objective"] - 4.0) < 1e-12
    for bad in (0.0, -1.0, float("nan")):
        problem["contacts"][0]["max_normal_force"] = bad
        try:
            ref.solve(problem, "hhm")
        except ValueError as error:
            assert "max_normal_force" in str(error)
        else:
            raise AssertionError("max_normal_force %r accepted" % (bad,))


def check_optimum(problem, res, rep):
    """(ii)/(iii) KKT at an optimum, independently of solve()'s own assert."""
    model = ref.build(problem, rep)
    x = np.array(res["x"])
    f, g, H = ref.evaluate(model, x)
    assert abs(f - res["objective"]) < 1e-12
    nu = np.linalg.lstsq(model["G"].T, -g, rcond=None)[0]
    assert np.max(np.abs(g + model["G"].T @ nu)) < 1e-10
    assert np.max(np.abs(model["G"] @ x - model["w"])) < 1e-10
    assert ref.min_cone_eig(model, x) > 0
    # explicit strict friction-cone check against eqs. (2)/(3)
    for c, spec in zip(res["contacts"], problem["contacts"]):
        x1, x2, x3 = c["x"][:3]
        mu = spec["mu"]
        lhs = (x1 * x1 + x2 * x2) / (mu * mu)
        if spec["model"] == "soft":
            lhs += (c["x"][3] / spec["mu_t"]) ** 2
        assert x3 > 0 and lhs < x3 * x3


def test_fixtures():
    """Stored fixtures: re-solved results match; KKT holds; statuses right."""
    path = fx.CASES_FILE
    with open(path) as fh:
        cases = json.load(fh)
    names = [c["name"] for c in cases]
    assert "paper" in names and len(cases) >= 24
    n_inf = 0
    for case in cases:
        xs = {}
        for rep in ref.REPRESENTATIONS:
            exp = case["expected"][rep]
            res = ref.solve(case["problem"], rep)
            assert res["status"] == exp["status"], case["name"]
            if exp["status"] != "optimal":
                n_inf += 1
                continue
            assert abs(res["objective"] - exp["objective"]) < 1e-10
            for c, e in zip(res["contacts"], exp["contacts"]):
                assert close(c["x"], e["x"], 1e-9), case["name"]
            check_optimum(case["problem"], res, rep)
            xs[rep] = np.array(res["x"])
        if len(xs) == 2 and case["name"] != "opposing_pcwf_pair_zero_wrench":
            assert np.max(np.abs(xs["hhm"] - xs["bhm"])) > 1e-4, case["name"]
    assert n_inf >= 8  # 4 infeasible cases x 2 representations


def main():
    """Run every test_* function; exit 0 if all pass."""
    tests = [(k, v) for k, v in sorted(globals().items())
             if k.startswith("test_") and callable(v)]
    for name, fn in tests:
        fn()
        print("ok  %s" % name)
    print("all %d tests passed" % len(tests))
    return 0


if __name__ == "__main__":
    sys.exit(main())
