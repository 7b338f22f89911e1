#!/usr/bin/env python3
"""The warnings' precision: how often each warning fires on data whose model is correct.

Simulates closed-loop experiments with `idim simulate` (the model identified is the model
simulated, so a warning that says "model error", "AIV and IV disagree" or "implausible" is
contradicted by the truth) over trajectories (the trapezoid, the EMPS pulses reference, a
reference of many speeds with dwell between moves), noise regimes, plant friction laws,
masses and controller gains, identifies each with the defaults, and counts every warning
code per method. Then the same count on the two real EMPS files, and on the benchmark's own
Simulink run (every method), whose model is known.

    benches/warning_precision.py [EMPS_DIR] [-- FLAG …]     # needs cargo build --release

Flags after `--` are given to every `identify` of the simulated experiments and the real
files (e.g. `-- --alignment zoh4`), to see how a setting changes the table.

Prints a markdown table (docs/validation.md, "The warnings' precision").
"""

import collections
import json
import math
import os
import subprocess
import sys
import tempfile

IDIM = os.path.join(os.path.dirname(__file__), "..", "target", "release", "idim")
ARGS, FLAGS = (sys.argv[1:sys.argv.index("--")], sys.argv[sys.argv.index("--") + 1:]) \
    if "--" in sys.argv else (sys.argv[1:], [])
EMPS = ARGS[0] if ARGS else os.path.join("..", "shared", "emps")

# Warnings whose statement a correct model with known truth contradicts whenever they fire.
CONTRADICTED = {
    "implausible": "the truth is plausible",
    "not_excited": "the trajectory moves both ways",
    "position_periodic": "the simulated model has no ripple",
    "offset_missing": "the simulated model has no offset",
    "controller_misfit": "the simulated controller is the declared one",
}

# Warnings that say AIV's estimate or its σ cannot be taken as they stand (the verdict then
# reports IV): the truth contradicts one only in a run where AIV is within 3 of its σ of the
# truth on every parameter, and confirms it where AIV is not.
SIGMA_CLAIMS = {
    "model_error": "the residual repeats from lap to lap, so AIV's σ do not hold",
    "ar_dc_gain": "the residual is probably not noise",
    "aiv_iv_disagree": "one of AIV's and IV's σ is wrong",
    "residual_ratio": "AIV fits worse than IV",
}
HOLDS_SIGMAS = 3.0


def run(args):
    out = subprocess.run([IDIM, *args], capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"idim {' '.join(args)}: {out.stderr.strip()}")
    return out.stdout


def dwell_reference(path):
    """Moves at five speeds, each followed by a 0.5 s dwell, out and back, 1 kHz, 24 s."""
    ts, q, t, rows = 1e-3, 0.0, 0.0, []
    speeds = [0.02, 0.05, 0.1, 0.15, 0.2]
    plan = []
    for v in speeds:
        plan += [(v, 0.4), (0.0, 0.5), (-v, 0.4), (0.0, 0.5)]
    plan = plan * 3
    for v, dur in plan:
        for _ in range(int(round(dur / ts))):
            rows.append((t, q))
            q += v * ts
            t += ts
    with open(path, "w") as f:
        f.write("t,qm,qg,vir\n")
        for k, (t, q) in enumerate(rows):
            f.write(f"{t:.6f},{q:.9f},{q:.9f},{0.1 * math.sin(k * 1e-3):.6f}\n")


def simulink_run(emps, path):
    """The benchmark's own Simulink run (M 95.1089, Fv 203.5034, Fc 20.3935, OF -3.1648) as a
    data file: its position and force, and the recorded reference read at its own instants,
    as its model does (tests/simulink_reference.rs)."""
    def read(name, wanted):
        with open(os.path.join(emps, name)) as f:
            rows = [line.split(",") for line in f.read().splitlines()[1:]]
        return [[float(r[j]) for r in rows] for j in wanted]

    t, q, force = read("emps_trapezoid_simulink_reference.csv", [0, 1, 4])
    tm, qg = read("emps_trapezoid.csv", [0, 2])
    gtau, k = 35.15065188248547, 0
    with open(path, "w") as f:
        f.write(f"# gtau = {gtau!r}\n# kp = 160.18\n# kv = 243.45\nt,qm,qg,vir\n")
        for i, ti in enumerate(t):
            while k + 2 < len(tm) and tm[k + 1] <= ti:
                k += 1
            a = min(max((ti - tm[k]) / (tm[k + 1] - tm[k]), 0.0), 1.0)
            f.write(f"{ti!r},{q[i]!r},{qg[k] + a * (qg[k + 1] - qg[k])!r},{force[i] / gtau!r}\n")


def report_of(data, *extra):
    return json.loads(run(["identify", data, "--format", "json", *extra]))


def warnings_of(data, *extra):
    report = report_of(data, *extra)
    for r in report["results"]:
        for w in r["warnings"]:
            yield r["method"], w["code"]


def aiv_holds(report, truth):
    """True if AIV's estimate is within HOLDS_SIGMAS of its σ of the truth on every parameter."""
    aiv = next(r for r in report["results"] if r["method"] == "aiv")
    names = ["M", "Fv", "Fc"]
    return all(
        abs(aiv["parameters"][n]["value"] - t) <= HOLDS_SIGMAS * aiv["parameters"][n]["std"]
        for n, t in zip(names, truth)
    )


def main():
    tmp = tempfile.mkdtemp()
    dwell = os.path.join(tmp, "dwell.csv")
    dwell_reference(dwell)
    trajectories = {"trapezoid": ["--trajectory", "trapezoid"], "dwell, 5 speeds": ["--reference", dwell]}
    pulses = os.path.join(EMPS, "DATA_EMPS_PULSES.mat")
    if os.path.exists(pulses):
        trajectories["EMPS pulses"] = ["--reference", pulses]
    cases = []
    for tname, traj in trajectories.items():
        for noise in ["none", "emps", "paper", "real"]:
            for plant in ["smooth", "exact"]:
                for params, gains in [
                    ("95.1089,203.5034,20.3935", []),
                    ("60,120,10", ["--kp", "100", "--kv", "150"]),
                    ("150,300,35", []),
                ]:
                    for seed in [1, 2]:
                        cases.append((tname, traj, noise, plant, params, gains, seed))
    counts = collections.Counter()
    contradicted = collections.Counter()
    runs = collections.Counter()
    holding = collections.Counter()
    for n, (tname, traj, noise, plant, params, gains, seed) in enumerate(cases):
        out = os.path.join(tmp, f"case{n}.csv")
        run(["simulate", "--out", out, *traj, "--noise", noise, "--plant-friction", plant,
             "--params", params, "--seed", str(seed), *gains])
        runs[tname] += 1
        report = report_of(out, *FLAGS)
        holds = aiv_holds(report, [float(v) for v in params.split(",")])
        holding[tname] += holds
        for method, code in {(r["method"], w["code"]) for r in report["results"] for w in r["warnings"]}:
            counts[(tname, method, code)] += 1
            if code in CONTRADICTED or (code in SIGMA_CLAIMS and holds):
                contradicted[(tname, method, code)] += 1
    codes = sorted({c for (_, _, c) in counts})
    flags = f" and `{' '.join(FLAGS)}`" if FLAGS else ""
    print(f"Correct-model data: {sum(runs.values())} simulated experiments "
          "(noise none/emps/paper/real × plant smooth/exact × three masses and gains × two seeds), "
          f"identified with the defaults{flags}. "
          "Each cell: runs where the warning fired, and in brackets those where the truth contradicts it.\n")
    print("| warning | method | " + " | ".join(f"{t} ({runs[t]})" for t in trajectories) + " | when the truth contradicts it |")
    print("|---|---|" + "---|" * len(trajectories) + "---|")
    for code in codes:
        for method in ["ls", "iv", "aiv"]:
            row = [(counts[(t, method, code)], contradicted[(t, method, code)]) for t in trajectories]
            if sum(c for c, _ in row) == 0:
                continue
            if code in CONTRADICTED:
                when = f"always ({CONTRADICTED[code]})"
            elif code in SIGMA_CLAIMS:
                when = f"when AIV is within {HOLDS_SIGMAS:g} σ of the truth ({SIGMA_CLAIMS[code]})"
            else:
                when = "never"
            print(f"| `{code}` | {method} | " + " | ".join(f"{c} ({x})" for c, x in row) + f" | {when} |")
    print("\nRuns where AIV is within " + f"{HOLDS_SIGMAS:g} σ of the truth on every parameter: "
          + ", ".join(f"{t} {holding[t]} of {runs[t]}" for t in trajectories) + ".")
    print(f"\nThe real files, with the defaults{flags}:\n")
    for name in ["DATA_EMPS.mat", "DATA_EMPS_PULSES.mat"]:
        path = os.path.join(EMPS, name)
        if os.path.exists(path):
            fired = sorted({f"{m} {c}" for m, c in warnings_of(path, *FLAGS)})
            print(f"- {name}: " + ", ".join(f"`{w}`" for w in fired))
    if os.path.exists(os.path.join(EMPS, "emps_trapezoid_simulink_reference.csv")):
        sim = os.path.join(tmp, "simulink.csv")
        simulink_run(EMPS, sim)
        print("\nThe benchmark's own Simulink run (its model is M, Fv, Fc and an offset; its controller has a one-sample delay):\n")
        declared = ["--offset", "--controller", "pd(velocity = two-step, delay = 1)"]
        for label, extra in [("with `--offset` and its controller declared", declared), ("with the defaults", [])]:
            fired = sorted({f"{m} {c}" for m, c in warnings_of(sim, "--method", "every", *extra)})
            print(f"- {label}: " + ", ".join(f"`{w}`" for w in fired))


if __name__ == "__main__":
    main()
