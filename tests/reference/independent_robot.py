"""Closed-loop robot experiments from a simulator that is not idim's: pinocchio's dynamics.

idim's robot simulator and its estimators share code (the rigid-body passes, the friction
law, the controller, the integrator, the excitation), so data they make together cannot
show a blind spot they share. This script makes the same kind of experiment with nothing
of idim's: the joint-space inertia matrix and bias forces from pinocchio (`crba`,
`nonLinearEffects`), the rotor inertia added to the diagonal, friction `Fv·q̇ +
Fc·tanh(q̇/0.01)` (the smooth sign idim's robot simulator takes), its own Fourier
excitation (five harmonics of 0.1 Hz per joint, random phases and weights) with a
smooth start, a two-step-velocity PD law per joint held over each period, RK4 at 5 steps
per period, an encoder of 5e-8 rad and an AR(1) torque disturbance per joint (0.2 N·m,
pole 0.95) held over each period. It writes idim's robot data as compressed MAT (`t`, then
`q_J`, `qg_J`, `vir_J` per joint; a CSV of the same would be twice the size), the command,
versions and truth in its `provenance` string.

Run from the repository root, with ../shared beside it:

    python3 tests/reference/independent_robot.py planar data/robots/independent
    python3 tests/reference/independent_robot.py ur5 data/robots/independent
    python3 tests/reference/independent_robot.py planar_ff data/robots/independent

Each writes a training experiment (20 s, seed 11) and a validation experiment (8 s, seed
12, another excitation); `planar_ff` one 8 s experiment (seed 13) of the planar arm with soft
gains under a controller that adds the URDF links' gravity (its efforts recorded as `tau_J`). `... ur5 DIR 20 21 22 23 24` writes one 20 s experiment per seed
(the study of docs/robot-evidence.md). Made with pinocchio 4.1.0 (PyPI `pin`), numpy 2.4.6, scipy
1.17.1, Python 3.11.7; the versions go into the provenance.
"""
import math
import os
import sys

import numpy as np
import pinocchio as pin
import scipy
import scipy.io

RATE = 1000.0
SUBSTEPS = 5
SMOOTH_SIGN = 0.01  # rad/s
ENCODER = 5e-8  # rad
DISTURBANCE_STD = 0.2  # N·m
DISTURBANCE_POLE = 0.95

# Per robot: URDF, duration, home posture, excitation amplitude (rad) per joint, and per
# joint (kp, kv, gtau, umax, Ia, Fv, Fc): the gains and terms of the descriptions the tests
# identify them with (data/robots/planar_2r.toml; for UR5, the one tests/robot_independent.rs
# writes, the arm's gains of tests/robot_identify.rs).
ROBOTS = {
    "planar": dict(
        urdf="data/robots/planar_2r.urdf",
        seconds=20.0,
        home=[0.0, 0.0],
        amplitude=[0.9, 1.2],
        joints=[(40.0, 8.0, 12.0, 10.0, 0.05, 0.8, 1.2), (50.0, 4.0, 6.0, 10.0, 0.02, 0.4, 0.6)],
    ),
    "ur5": dict(
        urdf="../shared/robots/ur5_robot.urdf",
        seconds=20.0,
        home=[0.0, -1.2, 1.2, -1.5, -1.5, 0.0],
        amplitude=[0.9, 0.6, 0.8, 1.0, 1.0, 1.2],
        joints=[(50.0, 10.0, 20.0, 10.0, 0.05, 0.5, 1.0)] * 3
        + [(50.0, 1.0, 10.0, 10.0, 0.05, 0.5, 1.0)] * 3,
    ),
}
# The planar arm with soft velocity gains (kv = 1) under a controller that adds the URDF
# links' gravity at the measured position (pinocchio's computeGeneralizedGravity): the
# recorded effort is gtau*u + g(q), written as tau_J (tests/robot_controllers.rs).
ROBOTS["planar_ff"] = dict(
    ROBOTS["planar"],
    seconds=8.0,
    joints=[(40.0, 1.0, 12.0, 10.0, 0.05, 0.8, 1.2), (50.0, 1.0, 6.0, 10.0, 0.02, 0.4, 0.6)],
    gravity_feed_forward=True,
    roles=[("train", 8.0, 13)],
)


def excitation(rng, seconds, home, amplitude):
    """A finite Fourier series per joint (base 0.1 Hz, 5 harmonics, random phases and
    weights), scaled to its amplitude, faded in over the first second from rest."""
    n = len(home)
    t = np.arange(int(round(seconds * RATE))) / RATE
    w0 = 2.0 * math.pi * 0.1
    q = np.zeros((len(t), n))
    for j in range(n):
        series = np.zeros(len(t))
        for k in range(1, 6):
            a, phase = rng.uniform(0.3, 1.0), rng.uniform(0, 2 * math.pi)
            series += a / k * np.sin(k * w0 * t + phase)
        series -= series[0]
        series *= amplitude[j] / np.max(np.abs(series))
        fade = np.clip(t, 0.0, 1.0)
        fade = fade * fade * (3.0 - 2.0 * fade)
        q[:, j] = home[j] + fade * series
    return t, q


def acceleration(model, data, armature, fv, fc, q, v, tau):
    m = pin.crba(model, data, q)
    m = np.triu(m) + np.triu(m, 1).T
    m[np.diag_indices_from(m)] += armature
    bias = pin.nonLinearEffects(model, data, q, v)
    friction = fv * v + fc * np.tanh(v / SMOOTH_SIGN)
    return np.linalg.solve(m, tau - bias - friction)


def simulate(model, data, spec, seed):
    rng = np.random.default_rng(seed)
    t, reference = excitation(rng, spec["seconds"], spec["home"], spec["amplitude"])
    gains = np.array(spec["joints"])
    kp, kv, gtau, umax, ia, fv, fc = gains.T
    n = model.nv
    q = reference[0].copy()
    v = np.zeros(n)
    h = 1.0 / (RATE * SUBSTEPS)
    innovation = DISTURBANCE_STD * math.sqrt(1.0 - DISTURBANCE_POLE**2)
    disturbance = rng.normal(0.0, DISTURBANCE_STD, n)
    measured_past = [np.round(q / ENCODER) * ENCODER] * 2
    qm = np.zeros_like(reference)
    vir = np.zeros_like(reference)
    effort = np.zeros_like(reference)
    for k in range(len(t)):
        measured = np.round(q / ENCODER) * ENCODER
        velocity = (measured - measured_past[1]) / (2.0 / RATE)
        u = np.clip(kv * (kp * (reference[k] - measured) - velocity), -umax, umax)
        measured_past = [measured, measured_past[0]]
        qm[k], vir[k] = measured, u
        effort[k] = gtau * u
        if spec.get("gravity_feed_forward"):
            effort[k] += pin.computeGeneralizedGravity(model, data, measured)
        tau = effort[k] + disturbance
        for _ in range(SUBSTEPS):
            f = lambda qq, vv: acceleration(model, data, ia, fv, fc, qq, vv, tau)
            a1 = f(q, v)
            a2 = f(q + 0.5 * h * v, v + 0.5 * h * a1)
            a3 = f(q + 0.5 * h * (v + 0.5 * h * a1), v + 0.5 * h * a2)
            a4 = f(q + h * (v + 0.5 * h * a2), v + h * a3)
            q = q + h * v + h * h / 6.0 * (a1 + a2 + a3)
            v = v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        disturbance = DISTURBANCE_POLE * disturbance + rng.normal(0.0, innovation, n)
    # With a feed-forward the controller output no longer gives the effort: record the effort.
    recorded = effort if spec.get("gravity_feed_forward") else vir
    return t, qm, reference, recorded


def write_mat(path, names, t, qm, reference, recorded, header, signal):
    """idim's robot MAT file: a column per signal (the effort as `signal`: vir or tau), and
    the header as `provenance`."""
    columns = {"t": t[:, None]}
    for j, name in enumerate(names):
        columns[f"q_{name}"] = qm[:, j : j + 1]
        columns[f"qg_{name}"] = reference[:, j : j + 1]
        columns[f"{signal}_{name}"] = recorded[:, j : j + 1]
    columns["provenance"] = np.array(["\n".join(header)])
    scipy.io.savemat(path, columns, do_compression=True)


def main():
    robot, out = sys.argv[1], sys.argv[2]
    spec = dict(ROBOTS[robot])
    roles = spec.get("roles", [("train", spec["seconds"], 11), ("validation", 8.0, 12)])
    if len(sys.argv) > 3:  # a study: SECONDS SEED..., written as <robot>_<seed>.mat
        roles = [(seed, float(sys.argv[3]), int(seed)) for seed in sys.argv[4:]]
    model = pin.buildModelFromUrdf(spec["urdf"])
    data = model.createData()
    names = [model.names[i] for i in range(1, model.njoints)]
    os.makedirs(out, exist_ok=True)
    for role, seconds, seed in roles:
        spec["seconds"] = seconds
        t, qm, reference, recorded = simulate(model, data, spec, seed)
        header = [
            f"made by: python3 tests/reference/independent_robot.py {' '.join(sys.argv[1:])} ({role}: {seconds:g} s, seed {seed})",
            f"pinocchio {pin.__version__}, numpy {np.__version__}, scipy {scipy.__version__}, Python {sys.version.split()[0]}",
            f"robot {spec['urdf']}, joints {' '.join(names)}",
            "truth per joint (kp, kv, gtau, umax, Ia, Fv, Fc): "
            + "; ".join(", ".join(f"{x:g}" for x in g) for g in spec["joints"]),
            f"friction Fv*qd + Fc*tanh(qd/{SMOOTH_SIGN}); RK4 at {SUBSTEPS} steps per period;"
            f" encoder {ENCODER} rad; AR(1) torque disturbance {DISTURBANCE_STD} N*m, pole {DISTURBANCE_POLE}",
        ]
        signal = "vir"
        if spec.get("gravity_feed_forward"):
            signal = "tau"
            header.append("controller: gtau*u + g(q_measured), g = pinocchio computeGeneralizedGravity of the URDF")
        write_mat(os.path.join(out, f"{robot}_{role}.mat"), names, t, qm, reference, recorded, header, signal)


if __name__ == "__main__":
    main()
