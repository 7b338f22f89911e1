"""Reference vectors for idim's rigid-body dynamics, from pinocchio.

Run (from the repository root, with ../shared beside it):

    python3 tests/reference/robot_dynamics.py > tests/reference/robot_dynamics.json

Made with pinocchio 4.1.0 (PyPI `pin`), numpy 2.4.6, scipy 1.17.1 (Python 3.11); the
versions are written into the JSON. For each robot, at seeded random states:

- the standard parameters of every moving joint's body (`Inertia.toDynamicParameters`:
  m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz in the joint's frame, the inertia about its
  origin), fixed joints' links merged into their parents as pinocchio's URDF reader does;
- the joint torque regressor (`computeJointTorqueRegressor`, gravity included), the inverse
  dynamics (`rnea`), the joint-space inertia matrix (`crba`) and the forward dynamics
  (`aba`) at a random torque;
- the rank of the regressor stacked at 60 random states, by scipy's QR with column pivoting
  and numpy's rank tolerance (max(rows, cols) * eps * |R11|).
"""
import json
import sys

import numpy as np
import pinocchio as pin
import scipy
import scipy.linalg

ROBOTS = [
    ("planar_2r", "data/robots/planar_2r.urdf"),
    ("rp_arm", "data/robots/rp_arm.urdf"),
    ("ur5", "../shared/robots/ur5_robot.urdf"),
    ("panda", "../shared/robots/panda_arm.urdf"),
]
GRAVITY = [0.0, 0.0, -9.81]


def random_state(model, rng):
    lower = np.maximum(model.lowerPositionLimit, -np.pi)
    upper = np.minimum(model.upperPositionLimit, np.pi)
    q = rng.uniform(lower, upper)
    v = rng.uniform(-2.0, 2.0, model.nv)
    a = rng.uniform(-5.0, 5.0, model.nv)
    return q, v, a


def standard_parameters(model):
    return [list(model.inertias[j].toDynamicParameters()) for j in range(1, model.njoints)]


def state_record(model, data, rng):
    q, v, a = random_state(model, rng)
    regressor = pin.computeJointTorqueRegressor(model, data, q, v, a).copy()
    tau = pin.rnea(model, data, q, v, a).copy()
    mass = pin.crba(model, data, q).copy()
    mass = np.triu(mass) + np.triu(mass, 1).T
    tau_applied = rng.uniform(-20.0, 20.0, model.nv)
    ddq = pin.aba(model, data, q, v, tau_applied).copy()
    return {
        "q": q.tolist(),
        "v": v.tolist(),
        "a": a.tolist(),
        "regressor": regressor.tolist(),
        "tau": tau.tolist(),
        "mass_matrix": mass.tolist(),
        "tau_applied": tau_applied.tolist(),
        "ddq": ddq.tolist(),
    }


def base_rank(model, data, rng, states=60):
    rows = []
    for _ in range(states):
        q, v, a = random_state(model, rng)
        rows.append(pin.computeJointTorqueRegressor(model, data, q, v, a).copy())
    stacked = np.vstack(rows)
    _, r, _ = scipy.linalg.qr(stacked, mode="economic", pivoting=True)
    diagonal = np.abs(np.diag(r))
    tolerance = max(stacked.shape) * np.finfo(float).eps * diagonal[0]
    return int(np.sum(diagonal > tolerance))


def robot_record(name, path, seed):
    model = pin.buildModelFromUrdf(path)
    model.gravity = pin.Motion(np.array(GRAVITY), np.zeros(3))
    data = model.createData()
    rng = np.random.default_rng(seed)
    assert model.nq == model.nv, f"{name}: a joint with nq != nv"
    return {
        "name": name,
        "urdf": path,
        "joints": [model.names[j] for j in range(1, model.njoints)],
        "standard_parameters": standard_parameters(model),
        "states": [state_record(model, data, rng) for _ in range(6)],
        "base_rank": base_rank(model, data, rng),
    }


def main():
    out = {
        "versions": {"pinocchio": pin.__version__, "numpy": np.__version__, "scipy": scipy.__version__},
        "gravity": GRAVITY,
        "robots": [robot_record(name, path, seed) for seed, (name, path) in enumerate(ROBOTS)],
    }
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
