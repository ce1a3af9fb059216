#!/usr/bin/env python3
"""Frictionless inverse dynamics from Pinocchio, as fixtures for tests/spatial_pinocchio.rs.

For each tree URDF below and a few states (q, v, a) drawn with a fixed seed, this writes
tests/fixtures/pinocchio/reference.json with

* the joint efforts ``pinocchio.rnea(model, data, q, v, a)`` (torques N·m, forces N), and
* the joint forces ``data.f[i]`` after rnea, converted to the contract's convention: the force and
  moment exerted by the PARENT on the CHILD through joint i, at the joint frame's origin, in WORLD
  axes (``data.oMi[i].rotation`` applied to the local linear and angular parts; the reference point
  stays the joint origin). Pinocchio's f includes the actuator's effort (τ = Sᵀf); tribo's
  reaction does not, so the test adds τ·axis back.

Positions are written as joint coordinates (angle or displacement) whatever Pinocchio's own
representation (a continuous joint is (cos θ, sin θ) in Pinocchio). Gravity is a skewed vector, so
that nothing depends on it pointing along −z.

The tests read the JSON; CI needs no Python. To regenerate:

    pip install pin        # Pinocchio's PyPI package
    python3 scripts/pinocchio_reference.py
"""

import json
import os

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))
OUT = os.path.join(ROOT, "tests", "fixtures", "pinocchio", "reference.json")

ROBOTS = [
    "robots/arm6.urdf",
    "tests/fixtures/pinocchio/prismatic_arm.urdf",
    "tests/fixtures/pinocchio/skew_chain.urdf",
]
GRAVITY = [0.7, -1.3, -9.80665]
CASES = 5
SEED = 20260311


def joint_kind(jm):
    """'revolute', 'continuous' (nq = 2) or 'prismatic', from Pinocchio's joint model."""
    name = jm.shortname()
    if "Prismatic" in name or name.startswith("JointModelP"):
        return "prismatic"
    if jm.nq == 2:
        return "continuous"
    return "revolute"


def main():
    rng = np.random.default_rng(SEED)
    robots = []
    for rel in ROBOTS:
        model = pin.buildModelFromUrdf(os.path.join(ROOT, rel))
        model.gravity.linear = np.array(GRAVITY)
        data = model.createData()
        names = list(model.names)[1:]
        kinds = [joint_kind(model.joints[i]) for i in range(1, model.njoints)]
        cases = []
        for k in range(CASES):
            # The first case at rest (gravity alone), then random states.
            theta = rng.uniform(-1.5, 1.5, len(names))
            if k == 0:
                vel = np.zeros(len(names))
                acc = np.zeros(len(names))
            else:
                vel = rng.uniform(-2.0, 2.0, len(names))
                acc = rng.uniform(-5.0, 5.0, len(names))
            for i, kind in enumerate(kinds):
                if kind == "prismatic":
                    theta[i] *= 0.1
            q = np.zeros(model.nq)
            v = np.zeros(model.nv)
            a = np.zeros(model.nv)
            for i, kind in enumerate(kinds):
                jm = model.joints[i + 1]
                if kind == "continuous":
                    q[jm.idx_q] = np.cos(theta[i])
                    q[jm.idx_q + 1] = np.sin(theta[i])
                else:
                    q[jm.idx_q] = theta[i]
                v[jm.idx_v] = vel[i]
                a[jm.idx_v] = acc[i]
            tau = pin.rnea(model, data, q, v, a).copy()
            # The joint placements at q (forwardKinematics leaves data.f as rnea left it).
            pin.forwardKinematics(model, data, q)
            force, moment = {}, {}
            for i, name in enumerate(names):
                rot = data.oMi[i + 1].rotation
                f = data.f[i + 1]
                force[name] = (rot @ f.linear).tolist()
                moment[name] = (rot @ f.angular).tolist()
            cases.append(
                {
                    "q": dict(zip(names, theta.tolist())),
                    "v": dict(zip(names, vel.tolist())),
                    "a": dict(zip(names, acc.tolist())),
                    "tau": {n: float(tau[model.joints[i + 1].idx_v]) for i, n in enumerate(names)},
                    "force": force,
                    "moment": moment,
                }
            )
        robots.append({"urdf": rel, "joints": names, "kinds": kinds, "cases": cases})
    out = {
        "generator": "scripts/pinocchio_reference.py",
        "pinocchio": pin.__version__,
        "gravity": GRAVITY,
        "convention": "force/moment: parent on child at the joint origin, world axes, actuator effort included (Pinocchio data.f)",
        "robots": robots,
    }
    with open(OUT, "w") as fh:
        json.dump(out, fh, indent=1)
        fh.write("\n")


if __name__ == "__main__":
    main()
