"""Grasps the module's tests share, built from their description (not from the code under test),
and the reference fixtures of controllers/gfo/tests/data."""
import json
import math
import os

import numpy as np

ALGORITHMS = ("dikin-euclidean", "dikin-riemannian", "newton-estimated",
              "newton-recursive", "interior-point", "dual-newton")  # gfo solve --algorithm
REPRESENTATIONS = ("hhm", "bhm")
PAPER_WRENCH = [0.0, 0.0, -5.88, 0.0, 0.0, 0.0]  # f_o: a 600 g object's weight [N]


def sphere_contact(radius_m, u, v, mu=0.5):
    """A pcwf contact at c(u, v) = R (cos u cos v, cos u sin v, sin u), normal pointing inwards."""
    outward = np.array([math.cos(u) * math.cos(v), math.cos(u) * math.sin(v), math.sin(u)])
    return {"position": radius_m * outward, "normal": -outward, "model": "pcwf", "mu": mu}


def paper_contacts(v_offset=0.0):
    """Section VIII-A: R = 110 mm, mu = 0.5, alpha_o = (0, 2pi/3), (0, 0), (0, -2pi/3)."""
    return [sphere_contact(0.110, 0.0, v + v_offset) for v in (2 * math.pi / 3, 0.0, -2 * math.pi / 3)]


def rotation_z(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def reference_cases(data_dir):
    """gfo_reference_cases.json: problems with the numpy/cvxopt reference's answer per representation."""
    with open(os.path.join(data_dir, "gfo_reference_cases.json")) as f:
        return json.load(f)


def reference_case(data_dir, name):
    return next(c for c in reference_cases(data_dir) if c["name"] == name)


def large_grasp(k, seed):
    """k pcwf contacts spread over a 100 mm sphere (normals inwards, mu 0.6), holding 10 N and a
    small torque: many contacts all around, so force closure, and a solve that takes long with
    Han's phase I (dense reduced coordinates, O(k^3) per iteration)."""
    rng = np.random.default_rng(seed)
    contacts = []
    for _ in range(k):
        outward = rng.normal(size=3)
        outward /= np.linalg.norm(outward)
        contacts.append({"position": 0.1 * outward, "normal": -outward, "model": "pcwf", "mu": 0.6})
    return contacts, [0.0, 0.0, -10.0, 0.05, 0.0, 0.0]
