#!/usr/bin/python3
"""Independent Python reference for grasping-force optimization (GFO).

Implements the max-det problem of Liu, Xu & Li (2004), Sections II-V:

    minimize   Phi(x) = sum_i [ c_i * Re Tr M_i(x_i) - log det M_i(x_i) ]
    subject to G x = w,   M_i(x_i) > 0 (positive definite) for every contact i,

with M_i the HHM matrix P_i (eqs. 7, 8) or the BHM matrix Q_i (eqs. 4, 5).

Conventions (fixed; shared with the C++ ``gfo`` command):

* Object frame: positions p_i in m, normals n_i (pointing INTO the object,
  normalized here), wrench w = (force [N]; torque about the object-frame
  origin [N*m]).
* Contact frame R_i = [t1 t2 n] (columns). t1 = normalize(tangent - (tangent.n) n)
  if "tangent" is given, else from the world axis e_k with the smallest |n_k|
  (first on ties, order x, y, z); t2 = n x t1.
* Contact-frame components x_i: x1, x2 tangential along t1, t2 [N], x3 normal
  [N], and for the soft-finger model x4 = moment about n [N*m].
  Force on the object f_i = R_i [x1 x2 x3]^T; moment about the origin
  p_i x f_i + x4 n_i.

Solution pipeline (``solve``):

1. Range check: w must lie in range(G) (SVD, relative tolerance).
2. Phase I with ``cvxopt.solvers.sdp``: maximize t s.t. M_i(x) - t I >= 0,
   G x = w, t <= 1. Feasible iff t* > 0. A feasible verdict is certified by an
   explicit x whose cone matrices pass a Cholesky factorization with margin;
   an infeasible verdict is certified by the dual (Farkas) certificate
   Z >= 0, Tr Z = 1, M^*(Z) = G^T y, w^T y <= 0 whose residuals are checked.
3. ``cvxopt.solvers.cp`` from the phase-I point (objective, gradient, Hessian
   in x handed to it; F returns None outside the domain).
4. Equality-constrained Newton polish in numpy until the Newton decrement
   lambda = sqrt(dx^T H dx) < 1e-13 (or stagnates at round-off), then the
   KKT residual is asserted below 1e-10.

Normal-force limits: a contact may carry "max_normal_force" (N, > 0), the
inequality x3 <= limit. Phase I then also asks limit - x3 >= t, cp gets the
limits as linear inequalities, and the polish is Newton on the face where the
limits that cp found active (multiplier above slack) hold with equality; the
result lists each active limit's multiplier, asserted positive (KKT: grad +
G^T nu + sum lambda e_3 = 0, lambda > 0). An infeasible verdict with limits
is not certified (phase I's Farkas check knows no limit rows): it raises.

Only numpy / scipy / cvxopt are used. Run with /usr/bin/python3.
"""

import argparse
import contextlib
import io
import json
import math
import sys

import numpy as np
import cvxopt
from cvxopt import matrix, solvers

REPRESENTATIONS = ("hhm", "bhm")
MODEL_DIM = {"pcwf": 3, "soft": 4}

# Solver tolerances used by the reference (cvxopt stage; the Newton polish
# then drives the result to round-off).
CVXOPT_OPTIONS = {"show_progress": False, "abstol": 1e-9, "reltol": 1e-9,
                  "feastol": 1e-9, "maxiters": 100}
RANK_RTOL = 1e-9          # singular values below RANK_RTOL * s_max are zero
RANGE_RTOL = 1e-9         # |w - proj_range(G) w| <= RANGE_RTOL * (1 + |w|)
PHASE1_TOL = 1e-7         # phase-I t* must exceed PHASE1_TOL * (1 + |w|)
DECREMENT_TOL = 1e-13     # Newton decrement target (lambda, not lambda^2)
DECREMENT_ACCEPT = 1e-11  # largest lambda accepted if round-off stagnates
KKT_TOL = 1e-10           # asserted bound on the KKT residual (inf-norm)


# ---------------------------------------------------------------------------
# Geometry
# ---------------------------------------------------------------------------

def _unit(v, what):
    """Return v / |v| (3-vector, any unit); raise ValueError if |v| ~ 0."""
    v = np.asarray(v, dtype=float).reshape(3)
    nrm = float(np.linalg.norm(v))
    if not np.isfinite(nrm) or nrm < 1e-12:
        raise ValueError("%s has zero or non-finite length: %r" % (what, v))
    return v / nrm


def contact_frame(normal, tangent=None):
    """Contact frame R = [t1 t2 n] (3x3, columns, object frame).

    normal: inward normal (object frame, any length; normalized here).
    tangent: optional 3-vector; its component orthogonal to n gives t1.
    Default t1: world axis e_k with smallest |n_k| (first on ties),
    projected onto the tangent plane and normalized. t2 = n x t1.
    """
    n = _unit(normal, "normal")
    if tangent is None:
        k = int(np.argmin(np.abs(n)))  # argmin returns the first on ties
        e = np.zeros(3)
        e[k] = 1.0
    else:
        e = np.asarray(tangent, dtype=float).reshape(3)
    t1 = _unit(e - np.dot(e, n) * n, "tangent projected onto the contact plane")
    t2 = np.cross(n, t1)
    return np.column_stack([t1, t2, n])


def parse_contact(spec):
    """Validate one contact dict of the JSON input; return a normalized dict.

    Keys of the result: p (m, object frame), n (unit inward normal), R
    (contact frame, 3x3), model ("pcwf"|"soft"), l (3|4), mu (-), mu_t (m,
    soft only, else None), cost_weight c_i (-).
    """
    model = spec["model"]
    if model not in MODEL_DIM:
        raise ValueError("unknown contact model %r" % (model,))
    mu = float(spec["mu"])
    if not mu > 0:
        raise ValueError("mu must be > 0, got %r" % (mu,))
    mu_t = None
    if model == "soft":
        mu_t = float(spec["mu_t"])
        if not mu_t > 0:
            raise ValueError("mu_t must be > 0, got %r" % (mu_t,))
    cw = float(spec.get("cost_weight", 1.0))
    limit = spec.get("max_normal_force")
    if limit is not None:
        limit = float(limit)
        if not (math.isfinite(limit) and limit > 0):
            raise ValueError("max_normal_force must be > 0, got %r" % (limit,))
    p = np.asarray(spec["position"], dtype=float).reshape(3)
    n = _unit(spec["normal"], "normal")
    R = contact_frame(n, spec.get("tangent"))
    return {"p": p, "n": n, "R": R, "model": model, "l": MODEL_DIM[model],
            "mu": mu, "mu_t": mu_t, "cost_weight": cw,
            "max_normal_force": limit}


def contact_wrench_basis(c):
    """6 x l block of the grasp map for one parsed contact.

    Column j is the object-frame wrench (force [N]; torque about origin
    [N*m]) produced by a unit value of contact-frame component x_j.
    """
    R, p = c["R"], c["p"]
    B = np.zeros((6, c["l"]))
    for j in range(3):
        f = R[:, j]
        B[:3, j] = f
        B[3:, j] = np.cross(p, f)
    if c["l"] == 4:
        B[3:, 3] = c["n"]
    return B


def grasp_map(contacts):
    """Grasp map G (6 x sum l_i) for a list of parsed contacts (G x = w)."""
    return np.hstack([contact_wrench_basis(c) for c in contacts])


# ---------------------------------------------------------------------------
# Friction-cone matrices (eqs. 4, 5, 7, 8)
# ---------------------------------------------------------------------------

def cone_basis(c, representation):
    """Coefficient matrices A_j (array l x m x m) with M_i(x_i) = sum_j x_j A_j.

    HHM: m = 2; real for pcwf, complex Hermitian for soft.
    BHM: m = 3 (pcwf) or 4 (soft), real symmetric.
    """
    mu, mu_t, l = c["mu"], c["mu_t"], c["l"]
    if representation == "hhm":
        if c["model"] == "pcwf":
            A = np.zeros((3, 2, 2))
            A[0] = [[1, 0], [0, -1]]
            A[1] = [[0, 1], [1, 0]]
            A[2] = [[mu, 0], [0, mu]]
        else:
            A = np.zeros((4, 2, 2), dtype=complex)
            A[0] = np.array([[1, 0], [0, -1]]) / mu
            A[1] = np.array([[0, 1], [1, 0]]) / mu
            A[2] = np.eye(2)
            A[3] = np.array([[0, -1j], [1j, 0]]) / mu_t
        return A
    if representation == "bhm":
        if c["model"] == "pcwf":
            A = np.zeros((3, 3, 3))
            A[0][0, 2] = A[0][2, 0] = 1.0
            A[1][1, 2] = A[1][2, 1] = 1.0
            A[2] = mu * np.eye(3)
        else:
            A = np.zeros((4, 4, 4))
            A[0][0, 3] = A[0][3, 0] = 1.0 / mu
            A[1][1, 3] = A[1][3, 1] = 1.0 / mu
            A[2] = np.eye(4)
            A[3][2, 3] = A[3][3, 2] = 1.0 / mu_t
        return A
    raise ValueError("representation must be 'hhm' or 'bhm', got %r"
                     % (representation,))


def cone_matrix(A, xi):
    """M_i = sum_j xi_j A_j for coefficient stack A (l x m x m)."""
    return np.tensordot(xi, A, axes=1)


def realify(M):
    """Real symmetric embedding [[Re, -Im], [Im, Re]] of a Hermitian matrix.

    Same eigenvalues as M (each doubled); identity for real input.
    """
    if not np.iscomplexobj(M):
        return M
    return np.block([[M.real, -M.imag], [M.imag, M.real]])


# ---------------------------------------------------------------------------
# Model
# ---------------------------------------------------------------------------

def build(problem, representation="hhm"):
    """Build the optimization model from a problem dict (JSON input format).

    Returns a dict with
      contacts: parsed contacts; G: 6 x N grasp map; w: 6-vector wrench;
      slices: slice of x per contact; N: number of variables;
      bases: per contact A_j stack for ``representation``;
      c: linear objective coefficients c_j = c_i Re Tr A_j (so that
         c^T x = sum_i c_i Re Tr M_i);
      A, b: equality constraints with orthonormal rows, equivalent to
         G x = w (A = V_r^T from the SVD of G, b = S_r^-1 U_r^T w);
      rank: rank of G; range_residual: |w - U_r U_r^T w|.
    """
    contacts = [parse_contact(s) for s in problem["contacts"]]
    if not contacts:
        raise ValueError("problem has no contacts")
    w = np.asarray(problem["wrench"], dtype=float).reshape(6)
    G = grasp_map(contacts)
    slices, off = [], 0
    for c in contacts:
        slices.append(slice(off, off + c["l"]))
        off += c["l"]
    bases = [cone_basis(c, representation) for c in contacts]
    cvec = np.concatenate([
        c["cost_weight"] * np.trace(A, axis1=1, axis2=2).real
        for c, A in zip(contacts, bases)])
    # Normal-force limits x3 <= limit: (index of x3 in x, limit) per limited contact.
    limits = [(sl.start + 2, c["max_normal_force"]) for c, sl in zip(contacts, slices)
              if c["max_normal_force"] is not None]
    U, s, Vt = np.linalg.svd(G, full_matrices=False)
    r = int(np.sum(s > RANK_RTOL * s[0])) if s[0] > 0 else 0
    Ur = U[:, :r]
    wr = Ur.T @ w
    range_res = float(np.linalg.norm(w - Ur @ wr))
    return {"contacts": contacts, "G": G, "w": w, "slices": slices, "N": off,
            "bases": bases, "c": cvec, "A": Vt[:r].copy(), "b": wr / s[:r],
            "rank": r, "range_residual": range_res, "limits": limits,
            "representation": representation}


def evaluate(model, x, need_hessian=True):
    """Objective Phi(x), gradient and Hessian (dimensionless / per N units).

    Returns (phi, grad, hess) or None if some M_i(x) is not positive definite
    (x outside the domain). grad_j = c_j - Re Tr(M^-1 A_j);
    hess_jk = Re Tr(M^-1 A_j M^-1 A_k) (block diagonal per contact).
    """
    N = model["N"]
    phi = float(model["c"] @ x)
    grad = model["c"].copy()
    hess = np.zeros((N, N)) if need_hessian else None
    for sl, A in zip(model["slices"], model["bases"]):
        M = cone_matrix(A, x[sl])
        try:
            L = np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            return None
        d = np.diag(L).real
        if not np.all(d > 0) or not np.all(np.isfinite(d)):
            return None
        phi -= 2.0 * float(np.sum(np.log(d)))
        MA = np.linalg.solve(M, A)  # stack of M^-1 A_j
        grad[sl] -= np.trace(MA, axis1=1, axis2=2).real
        if need_hessian:
            hess[sl, sl] = np.einsum("jab,kba->jk", MA, MA).real
    if not np.isfinite(phi):
        return None
    return phi, grad, hess


def min_cone_eig(model, x):
    """Smallest eigenvalue over all cone matrices M_i(x) (N or N-ish units)."""
    return min(float(np.linalg.eigvalsh(cone_matrix(A, x[sl]))[0])
               for sl, A in zip(model["slices"], model["bases"]))


# ---------------------------------------------------------------------------
# Phase I
# ---------------------------------------------------------------------------

def _sdp_data(model):
    """cvxopt.solvers.sdp data for: max t s.t. M_i(x) - t I >= 0, t <= 1, Ax=b.

    Variables z = (x, t). Hermitian blocks use the real embedding.
    """
    N = model["N"]
    c = matrix(np.r_[np.zeros(N), -1.0])
    # t <= 1, and x3 + t <= limit for every normal-force limit (slack at least t).
    rows = [np.r_[np.zeros(N), 1.0]]
    bounds = [1.0]
    for j, limit in model["limits"]:
        row = np.zeros(N + 1)
        row[j] = row[N] = 1.0
        rows.append(row)
        bounds.append(limit)
    Gl = matrix(np.array(rows))
    hl = matrix(bounds)
    Gs, hs = [], []
    for sl, A in zip(model["slices"], model["bases"]):
        blocks = [realify(Aj) for Aj in A]
        m = blocks[0].shape[0]
        Gi = np.zeros((m * m, N + 1))
        for j, Bj in zip(range(sl.start, sl.stop), blocks):
            Gi[:, j] = -Bj.reshape(-1, order="F")
        Gi[:, N] = np.eye(m).reshape(-1, order="F")
        Gs.append(matrix(Gi))
        hs.append(matrix(np.zeros((m, m))))
    Aeq = matrix(np.hstack([model["A"], np.zeros((model["rank"], 1))]))
    beq = matrix(model["b"])
    return c, Gl, hl, Gs, hs, Aeq, beq


def _farkas_residual(model, sol):
    """Check the dual certificate of phase I: returns dict of residuals.

    With sdp dual (z_l, Z_i, y): Tr Z + z_l = 1, M^*(Z) = A^T y, Z >= 0 and
    t* = z_l + b^T y. If t* <= 0 this proves no strictly admissible x exists:
    b^T y = y^T A x = <Z, M(x)> > 0 for any such x would contradict b^T y <= 0.
    """
    N = model["N"]
    y = np.array(sol["y"]).ravel()
    zl = float(sol["zl"][0])
    Zs = [np.array(Z) for Z in sol["zs"]]
    adj = np.zeros(N)
    trZ, mineig = 0.0, np.inf
    for sl, A, Z in zip(model["slices"], model["bases"], Zs):
        for j, Aj in zip(range(sl.start, sl.stop), A):
            adj[j] = float(np.sum(realify(Aj) * Z))
        trZ += float(np.trace(Z))
        mineig = min(mineig, float(np.linalg.eigvalsh(0.5 * (Z + Z.T))[0]))
    return {"stationarity": float(np.max(np.abs(adj - model["A"].T @ y))),
            "trace_Z": trZ, "z_l": zl, "min_eig_Z": mineig,
            "bTy": float(model["b"] @ y)}


def phase1(model, options=None):
    """Find a strictly admissible x (G x = w, all M_i(x) > 0) or prove none.

    Returns dict: feasible (bool), t (phase-I optimum, N), x (numpy or None),
    sdp_status, certificate (residuals, infeasible case only), reason.
    Raises RuntimeError if no sound verdict can be reached.
    """
    w = model["w"]
    scale = 1.0 + float(np.linalg.norm(w))
    if model["range_residual"] > RANGE_RTOL * scale:
        return {"feasible": False, "t": None, "x": None, "sdp_status": None,
                "reason": "wrench_not_in_range",
                "range_residual": model["range_residual"]}
    opts = dict(CVXOPT_OPTIONS)
    if options:
        opts.update(options)
    c, Gl, hl, Gs, hs, Aeq, beq = _sdp_data(model)
    sol = solvers.sdp(c, Gl, hl, Gs, hs, Aeq, beq, options=opts)
    N = model["N"]
    if sol["x"] is not None:
        z = np.array(sol["x"]).ravel()
        x = z[:N]
        t = float(z[N])
        # Certify feasibility directly: project onto G x = w (orthonormal A),
        # then require positive definiteness with margin.
        x = x + model["A"].T @ (model["b"] - model["A"] @ x)
        if t > PHASE1_TOL * scale and evaluate(model, x, False) is not None \
                and min_cone_eig(model, x) > 0.5 * t \
                and all(limit - x[j] > 0.5 * t for j, limit in model["limits"]):
            return {"feasible": True, "t": t, "x": x,
                    "sdp_status": sol["status"], "reason": None}
    if sol["status"] != "optimal":
        raise RuntimeError("phase I: sdp status %r, no sound verdict"
                           % (sol["status"],))
    if model["limits"]:
        raise RuntimeError("phase I with normal-force limits: no verified point, and "
                           "an infeasibility certificate with limits is not implemented")
    t = float(np.array(sol["x"]).ravel()[N])
    cert = _farkas_residual(model, sol)
    tol = 1e-6
    ok = (cert["min_eig_Z"] > -tol and abs(cert["trace_Z"] - 1) < 1e-3
          and cert["stationarity"] < tol * (1 + abs(cert["trace_Z"]))
          and cert["bTy"] <= PHASE1_TOL * scale)
    if t > PHASE1_TOL * scale or not ok:
        raise RuntimeError("phase I: t* = %r but no verified point and no "
                           "valid infeasibility certificate %r" % (t, cert))
    return {"feasible": False, "t": t, "x": None, "sdp_status": sol["status"],
            "reason": "phase1_nonpositive", "certificate": cert}


# ---------------------------------------------------------------------------
# Phase II: cvxopt.solvers.cp + Newton polish
# ---------------------------------------------------------------------------

def cp_function(model, x0, counter=None):
    """The F callable for cvxopt.solvers.cp (m = 0 nonlinear constraints).

    counter: optional dict; counter['calls'] is incremented per call.
    """
    def F(x=None, z=None):
        if counter is not None:
            counter["calls"] = counter.get("calls", 0) + 1
        if x is None:
            return 0, matrix(x0)
        ev = evaluate(model, np.array(x).ravel(), z is not None)
        if ev is None:
            return None
        f, g, H = ev
        Df = matrix(g.reshape(1, -1))
        if z is None:
            return matrix(f), Df
        return matrix(f), Df, matrix(float(z[0]) * H)
    return F


def run_cp(model, x0, options=None):
    """Run cvxopt.solvers.cp from x0; return (x, cp_result_dict)."""
    opts = dict(CVXOPT_OPTIONS)
    if options:
        opts.update(options)
    extra = {}
    if model["limits"]:
        Gin = np.zeros((len(model["limits"]), model["N"]))
        for r, (j, _) in enumerate(model["limits"]):
            Gin[r, j] = 1.0
        extra = {"G": matrix(Gin), "h": matrix([lim for _, lim in model["limits"]])}
    sol = solvers.cp(cp_function(model, x0), A=matrix(model["A"]),
                     b=matrix(model["b"]), options=opts, **extra)
    return np.array(sol["x"]).ravel(), sol


def active_face(model, x_cp, sol):
    """The model with the limits cp found active (multiplier above slack) made
    equalities x3 = limit: A, b gain those rows. Returns (face model, active
    limits)."""
    active = []
    if model["limits"]:
        z = np.array(sol["zl"]).ravel()
        for (j, limit), zr in zip(model["limits"], z):
            if zr > limit - x_cp[j]:
                active.append((j, limit))
    if not active:
        return model, active
    E = np.zeros((len(active), model["N"]))
    for r, (j, _) in enumerate(active):
        E[r, j] = 1.0
    face = dict(model)
    face["A"] = np.vstack([model["A"], E])
    face["b"] = np.r_[model["b"], [lim for _, lim in active]]
    face["rank"] = model["rank"] + len(active)
    return face, active


def limit_multipliers(model, x, active):
    """KKT with active limits: grad + G^T nu + sum lambda_r e_{j_r} = 0.

    Returns (lambda per active limit, stationarity inf-norm) from the least-squares
    multipliers."""
    g = evaluate(model, x, False)[1]
    E = np.zeros((len(active), model["N"]))
    for r, (j, _) in enumerate(active):
        E[r, j] = 1.0
    M = np.vstack([model["A"], E]).T
    mult = np.linalg.lstsq(M, -g, rcond=None)[0]
    stat = float(np.max(np.abs(g + M @ mult)))
    return mult[model["rank"]:], stat


def count_iterations(fn):
    """Run fn() with cvxopt progress printing on; return (result, iterations).

    Iterations = number of progress rows minus one (row 0 is the start).
    """
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        res = fn({"show_progress": True})
    rows = [ln for ln in buf.getvalue().splitlines()
            if ln.strip() and ln.split()[0].rstrip(":").isdigit()]
    return res, max(len(rows) - 1, 0)


def kkt_residual(model, x):
    """KKT residuals at x: (stationarity inf-norm, primal |Gx - w| inf-norm).

    Stationarity: |grad + G^T nu|_inf with the least-squares multiplier,
    i.e. the component of the gradient outside range(G^T) (A has orthonormal
    rows spanning range(G^T)).
    """
    g = evaluate(model, x, False)[1]
    A = model["A"]
    stat = float(np.max(np.abs(g - A.T @ (A @ g))))
    prim = float(np.max(np.abs(model["G"] @ x - model["w"])))
    return stat, prim


def newton_polish(model, x, max_iter=60):
    """Equality-constrained Newton iterations from x (KKT solve, backtracking).

    Stops when lambda = sqrt(dx^T H dx) < DECREMENT_TOL or stagnates at
    round-off. Returns (x, lambda, iterations).
    """
    A, b = model["A"], model["b"]
    N, r = model["N"], model["rank"]
    lam_hist = []
    for it in range(max_iter):
        f, g, H = evaluate(model, x)
        K = np.zeros((N + r, N + r))
        K[:N, :N] = H
        K[:N, N:] = A.T
        K[N:, :N] = A
        rhs = np.r_[-g, b - A @ x]
        dx = np.linalg.solve(K, rhs)[:N]
        lam = math.sqrt(max(float(dx @ H @ dx), 0.0))
        lam_hist.append(lam)
        if lam < DECREMENT_TOL:
            return x, lam, it
        if len(lam_hist) > 4 and lam >= 0.5 * min(lam_hist[:-1]) \
                and lam < DECREMENT_ACCEPT:
            return x, lam, it  # stagnating at round-off level
        s = 1.0
        while evaluate(model, x + s * dx, False) is None:
            s *= 0.5
            if s < 1e-12:
                raise RuntimeError("Newton polish: cannot stay in domain")
        if lam > 1e-4 and np.linalg.norm(b - A @ x) < 1e-12:
            slope = float(g @ dx)
            while evaluate(model, x + s * dx, False)[0] > f + 0.25 * s * slope:
                s *= 0.5
                if s < 1e-12:
                    break
        x = x + s * dx
    f, g, H = evaluate(model, x)
    raise RuntimeError("Newton polish did not converge (lambda = %r)"
                       % (lam_hist[-1],))


def contact_results(model, x):
    """Per-contact report: x (contact frame), force (object frame, N),
    normal_force x3 (N), torsion x4 (N*m; 0.0 for pcwf)."""
    out = []
    for c, sl in zip(model["contacts"], model["slices"]):
        xi = x[sl]
        out.append({"model": c["model"],
                    "x": [float(v) for v in xi],
                    "force": [float(v) for v in c["R"] @ xi[:3]],
                    "normal_force": float(xi[2]),
                    "torsion": float(xi[3]) if c["l"] == 4 else 0.0})
    return out


def solve(problem, representation="hhm", options=None):
    """Solve one GFO problem; returns a JSON-serializable result dict.

    status "optimal": objective Phi (dimensionless), contacts (per-contact x,
    force, normal_force, torsion), x (stacked), kkt residuals, diagnostics.
    status "infeasible": reason ("wrench_not_in_range" or
    "phase1_nonpositive") and phase-I diagnostics.
    """
    model = build(problem, representation)
    p1 = phase1(model, options)
    base = {"representation": representation, "rank_G": model["rank"]}
    if not p1["feasible"]:
        res = dict(base, status="infeasible", reason=p1["reason"],
                   phase1_t=p1["t"], range_residual=model["range_residual"])
        if "certificate" in p1:
            res["certificate"] = p1["certificate"]
        return res
    x_cp, sol = run_cp(model, p1["x"], options)
    if evaluate(model, x_cp, False) is None:
        x_cp = p1["x"]  # defensive; cp iterates stay in the domain
    face, active = active_face(model, x_cp, sol)
    x, lam, nit = newton_polish(face, x_cp)
    limits = []
    if active:
        multipliers, stat = limit_multipliers(model, x, active)
        assert np.all(multipliers > 0), multipliers
        contact_of = {sl.start + 2: i for i, sl in enumerate(model["slices"])}
        limits = [{"contact": contact_of[j], "max_normal_force": lim,
                   "multiplier": float(m)} for (j, lim), m in zip(active, multipliers)]
    else:
        stat, _ = kkt_residual(model, x)
    prim = float(np.max(np.abs(model["G"] @ x - model["w"])))
    assert stat < KKT_TOL and prim < KKT_TOL, (stat, prim)
    assert all(limit - x[j] >= -KKT_TOL for j, limit in model["limits"])
    phi = evaluate(model, x, False)[0]
    extra = {"active_limits": limits} if model["limits"] else {}
    return dict(base, status="optimal", objective=phi, **extra,
                contacts=contact_results(model, x), x=[float(v) for v in x],
                kkt={"stationarity": stat, "primal": prim,
                     "newton_decrement": lam},
                cp_status=sol["status"],
                cp_objective=float(evaluate(model, x_cp, False)[0]),
                polish_iterations=nit, phase1_t=p1["t"],
                min_cone_eig=min_cone_eig(model, x))


def main(argv=None):
    """CLI: gfo_reference.py solve PROBLEM.json [--representation ...]."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("solve", help="solve a problem JSON, print JSON")
    s.add_argument("problem")
    s.add_argument("--representation", choices=("hhm", "bhm", "both"),
                   default="hhm")
    args = ap.parse_args(argv)
    with open(args.problem) as fh:
        problem = json.load(fh)
    reps = REPRESENTATIONS if args.representation == "both" \
        else (args.representation,)
    out = {r: solve(problem, r) for r in reps}
    if len(reps) == 1:
        out = out[reps[0]]
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
