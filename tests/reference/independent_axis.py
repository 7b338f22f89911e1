"""Closed-loop axis experiments from a simulator that is not idim's: scipy's adaptive integrator.

idim's axis simulator and its estimators share code (the plant, the controller, the RK4
integrator, the smooth sign, the noise presets and the trapezoid), so data they make
together cannot show a blind spot they share; the warnings' precision is judged on these
as well (benches/warning_precision.py --independent). This script makes the experiment
with nothing of idim's:

- the plant M q̈ = gτ·ν + d − Fv·q̇ − Fc·tanh(q̇/0.5e-4) integrated by scipy's `solve_ivp`
  (DOP853, rtol 1e-10) over each sampling period, the controller output held;
- the benchmark's PD law at 1 kHz, ν = kv·(kp·(q_r − q_k) − (q_k − q_{k−2})/(2T)), ±10 V;
- the disturbance d: white noise through a second-order Butterworth low-pass at CUTOFF Hz
  (scipy.signal), scaled to STD newtons and held over each period: a band-limited force,
  not the AR(1) of idim's presets;
- references: the benchmark's own (emps_trapezoid.csv's qg, and the pulses file's qg with
  its 5 V pulses added to ν as the Simulink model does, written as `pulses_N`), or a smooth multi-sine of its own
  (four sines of 0.07–0.6 Hz, random phases, 0.15 m peak);
- the measured position on an encoder grid (5e-8 m, or 5e-6 m as the paper's coarse one).

It writes idim's axis CSV (t, qm, qg, vir) with `#` lines naming the command, the versions
and the truth. Run from the repository root, with ../shared beside it:

    python3 tests/reference/independent_axis.py OUT.csv REFERENCE SEED [KEY=VALUE …]

REFERENCE is trapezoid, pulses or multisine; keys: M, Fv, Fc, kp, kv, std, cutoff,
encoder, seconds (multisine only). Made with numpy 2.4.6, scipy 1.17.1, Python 3.11.7.
"""
import math
import os
import platform
import sys

import numpy as np
import scipy
import scipy.integrate
import scipy.signal

RATE = 1000.0
GTAU = 35.15065188248547
UMAX = 10.0
SMOOTH_SIGN = 0.5e-4  # m/s: idim's axis simulator takes 1e-4
DEFAULTS = dict(M=95.1089, Fv=203.5034, Fc=20.3935, kp=160.18, kv=243.45,
                std=2.0, cutoff=5.0, encoder=5e-8, seconds=25.0)


def shared_csv(name):
    here = os.path.dirname(os.path.abspath(__file__))
    folder = os.environ.get("IDIM_EMPS_DIR", os.path.join(here, "..", "..", "..", "shared", "emps"))
    return np.loadtxt(os.path.join(folder, name), delimiter=",", skiprows=1)


def reference(kind, rng, seconds):
    """The reference position and the pulses added to the controller output, per sample."""
    if kind in ("trapezoid", "pulses"):
        table = shared_csv("emps_trapezoid.csv" if kind == "trapezoid" else "emps_pulses.csv")
        pulses = table[:, 4] if kind == "pulses" else np.zeros(len(table))
        return table[:, 2], pulses
    n = int(round(seconds * RATE))
    t = np.arange(n) / RATE
    freqs = np.array([0.07, 0.16, 0.31, 0.6])
    phases = rng.uniform(0, 2 * math.pi, len(freqs))
    q = sum(np.sin(2 * math.pi * f * t + p) / (1 + 3 * f) for f, p in zip(freqs, phases))
    q *= 0.15 / np.max(np.abs(q))
    start = np.minimum(t / 2.0, 1.0) ** 3  # a smooth start from rest
    q = q * start * (10 - 15 * np.minimum(t / 2.0, 1.0) + 6 * np.minimum(t / 2.0, 1.0) ** 2)
    return q + 0.2, np.zeros(n)


def disturbance(rng, n, std, cutoff):
    b, a = scipy.signal.butter(2, cutoff / (RATE / 2))
    d = scipy.signal.lfilter(b, a, rng.standard_normal(n + 2000))[2000:]
    return d * std / np.std(d)


def simulate(p, qg, pulses, d):
    n = len(qg)
    dt = 1.0 / RATE
    state = np.array([qg[0], 0.0])
    qm = np.zeros(n)
    vir = np.zeros(n)

    def rhs(_t, x, force):
        return [x[1], (force - p["Fv"] * x[1] - p["Fc"] * math.tanh(x[1] / SMOOTH_SIGN)) / p["M"]]

    for k in range(n):
        qm[k] = np.round(state[0] / p["encoder"]) * p["encoder"]
        speed = (qm[k] - qm[max(k - 2, 0)]) / (2 * dt)
        u = p["kv"] * (p["kp"] * (qg[k] - qm[k]) - speed)
        vir[k] = min(max(u, -UMAX), UMAX) + pulses[k]
        force = GTAU * vir[k] + d[k]
        step = scipy.integrate.solve_ivp(rhs, (0.0, dt), state, method="DOP853",
                                         rtol=1e-10, atol=[1e-13, 1e-11], args=(force,))
        state = step.y[:, -1]
    return qm, vir


def main():
    out, kind, seed = sys.argv[1], sys.argv[2], int(sys.argv[3])
    p = dict(DEFAULTS)
    for item in sys.argv[4:]:
        key, value = item.split("=")
        if key not in p:
            sys.exit(f"unknown key {key!r}; expected one of {', '.join(p)}")
        p[key] = float(value)
    rng = np.random.default_rng(seed)
    qg, pulses = reference(kind, rng, p["seconds"])
    d = disturbance(rng, len(qg), p["std"], p["cutoff"])
    qm, vir = simulate(p, qg, pulses, d)
    t = np.arange(len(qg)) / RATE
    header = [
        "# independent axis simulator (tests/reference/independent_axis.py), not idim's",
        f"# command = python3 {' '.join(sys.argv)}",
        f"# versions = Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}",
        f"# truth = M = {p['M']}, Fv = {p['Fv']}, Fc = {p['Fc']}",
        f"# kp = {p['kp']}",
        f"# kv = {p['kv']}",
        f"# gtau = {GTAU}",
        "t,qm,qg,vir" + (",pulses_N" if kind == "pulses" else ""),
    ]
    columns = [t, qm, qg, vir] + ([pulses] if kind == "pulses" else [])
    with open(out, "w") as f:
        f.write("\n".join(header) + "\n")
        for row in zip(*columns):
            f.write(",".join(repr(float(v)) for v in row) + "\n")


if __name__ == "__main__":
    main()
