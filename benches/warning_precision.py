#!/usr/bin/env python3
"""The warnings' precision: how often each warning fires on data whose model is correct.

Simulates closed-loop experiments with `idim simulate` (the model identified is the model
simulated) over trajectories (the trapezoid, the EMPS pulses reference, a reference of many
speeds with dwell between moves), noise regimes, plant friction laws, masses and controller
gains, each experiment with SEEDS noise seeds, identifies every run with the defaults, and
counts every warning code per method. Then the same count on the two real EMPS files, and on
the benchmark's own Simulink run (every method), whose model is known.

A warning that says AIV's σ do not hold is a statement about the experiment, not about one
draw of its noise: it is judged over the experiment's seeds (the rms of AIV's error over its
σ, against the level that N(0, 1) errors exceed with probability HOLDS_LEVEL). The run-by-run
judgement (within HOLDS_SIGMAS of σ on that run) is printed beside it.

    benches/warning_precision.py [EMPS_DIR] [--independent] [-- FLAG …]   # needs cargo build --release

Flags after `--` are given to every `identify` of the simulated experiments and the real
files (e.g. `-- --alignment zoh4`, `-- --preset poor`), to see how a setting changes the table.

With `--independent` the experiments come from tests/reference/independent_axis.py, a
simulator that shares nothing with idim (scipy's integrator, a band-limited disturbance, a
multi-sine reference of its own; needs numpy and scipy): references trapezoid, pulses and
multi-sine × four disturbances × two masses and gains, INDEPENDENT_SEEDS seeds each. Its
files are kept in the temporary folder's `idim-independent-axis` (the simulation is the
slow part), so a second run with other flags reuses them.

Prints a markdown table (docs/validation.md, "The warnings' precision").
"""

import collections
import concurrent.futures
import json
import math
import statistics
import os
import subprocess
import sys
import tempfile

IDIM = os.environ.get("IDIM_BINARY", os.path.join(os.path.dirname(__file__), "..", "target", "release", "idim"))
ARGS, FLAGS = (sys.argv[1:sys.argv.index("--")], sys.argv[sys.argv.index("--") + 1:]) \
    if "--" in sys.argv else (sys.argv[1:], [])
INDEPENDENT = "--independent" in ARGS
ARGS = [a for a in ARGS if a != "--independent"]
EMPS = ARGS[0] if ARGS else os.path.join("..", "shared", "emps")
INDEPENDENT_SIMULATOR = os.path.join(os.path.dirname(__file__), "..", "tests", "reference", "independent_axis.py")
INDEPENDENT_SEEDS = 10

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
    "derivative_bias": "AIV's own derivatives bias it beyond its σ",
    "aiv_iv_disagree": "one of AIV's and IV's σ is wrong",
    "residual_ratio": "AIV fits worse than IV",
}
# `ar_dc_gain` was a claim on AIV's σ ("the residual is probably model error") until
# 2026-12-25; it now says what the noise model does (weighs the slow rows little), which
# no truth contradicts. On the independent simulator's data it had fired where AIV's σ held.
HOLDS_SIGMAS = 3.0
HOLDS_LEVEL = 0.01
SEEDS = 20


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


def aiv_z_scores(report, truth):
    """AIV's error on each parameter in units of its own σ."""
    aiv = next(r for r in report["results"] if r["method"] == "aiv")
    return [
        (aiv["parameters"][n]["value"] - t) / aiv["parameters"][n]["std"]
        for n, t in zip(["M", "Fv", "Fc"], truth)
    ]


def rms_limit(n):
    """The rms of n draws of N(0, 1) that is exceeded with probability HOLDS_LEVEL / 3 (one
    test per parameter): the χ² quantile by the Wilson–Hilferty approximation."""
    z = statistics.NormalDist().inv_cdf(1.0 - HOLDS_LEVEL / 3.0)
    chi2 = n * (1.0 - 2.0 / (9.0 * n) + z * math.sqrt(2.0 / (9.0 * n))) ** 3
    return math.sqrt(chi2 / n)


def experiments():
    """(trajectory name, simulate flags, label) of every experiment, each run for SEEDS seeds."""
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
                    flags = [*traj, "--noise", noise, "--plant-friction", plant, "--params", params, *gains]
                    cases.append((tname, flags, [float(v) for v in params.split(",")]))
    return tmp, list(trajectories), cases


def independent_experiments():
    """(reference, simulator keys, truth) of the independent simulator's experiments; the
    noise is named in the keys as `std` and `cutoff` (and `encoder`)."""
    cases = []
    for reference in ["trapezoid", "pulses", "multisine"]:
        for noise in [["cutoff=1", "encoder=5e-6"], ["cutoff=5"], ["cutoff=5", "encoder=5e-6"], ["cutoff=100"]]:
            for params in [["M=95.1089", "Fv=203.5034", "Fc=20.3935"],
                           ["M=60", "Fv=120", "Fc=10", "kp=100", "kv=150"]]:
                truth = [float(k.split("=")[1]) for k in params[:3]]
                cases.append((reference, [*noise, *params], truth))
    return cases


def independent_file(reference, keys, seed):
    folder = os.path.join(tempfile.gettempdir(), "idim-independent-axis")
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, f"{reference}-{'-'.join(keys)}-{seed}.csv")
    if not os.path.exists(path):
        partial = path + ".partial"
        subprocess.run([sys.executable, INDEPENDENT_SIMULATOR, partial, reference, str(seed), *keys], check=True)
        os.replace(partial, path)
    return path


def one_run(tmp, n, flags, seed, truth):
    """Simulates one experiment with one seed and identifies it: AIV's z-scores and the
    (method, code) of every warning that fired."""
    if INDEPENDENT:
        report = report_of(independent_file(flags[0], flags[1:], seed), *FLAGS)
        return aiv_z_scores(report, truth), fired_in(report)
    out = os.path.join(tmp, f"case{n}-{seed}.csv")
    run(["simulate", "--out", out, *flags, "--seed", str(seed)])
    report = report_of(out, *FLAGS)
    os.remove(out)
    return aiv_z_scores(report, truth), fired_in(report)


def fired_in(report):
    return {(r["method"], w["code"]) for r in report["results"] for w in r["warnings"]}


def print_experiments(cases, runs_of, limit):
    """Per trajectory and noise: in how many of the six experiments AIV's σ hold, the range
    of the largest rms z over the parameters, and how often the warnings on AIV's σ fired."""
    groups = collections.defaultdict(list)
    for (tname, flags, _), results in zip(cases, runs_of):
        noise = " ".join(k for k in flags if k.split("=")[0] in ("cutoff", "encoder")) + " Hz/m" \
            if INDEPENDENT else flags[flags.index("--noise") + 1]
        rms = max(math.sqrt(statistics.fmean(z[j] ** 2 for z, _ in results)) for j in range(3))
        fired = sum(any(c in SIGMA_CLAIMS for m, c in f if m == "aiv") for _, f in results)
        groups[(tname, noise)].append((rms, fired, len(results)))
    print("| trajectory | noise | AIV's σ hold | largest rms of AIV's error / σ | runs where a warning on AIV's σ fired |")
    print("|---|---|---|---|---|")
    for (tname, noise), rows in groups.items():
        held = sum(r <= limit for r, _, _ in rows)
        lo, hi = min(r for r, _, _ in rows), max(r for r, _, _ in rows)
        fired = sum(f for _, f, _ in rows)
        total = sum(n for _, _, n in rows)
        print(f"| {tname} | {noise} | {held} of {len(rows)} | {lo:.2f}–{hi:.2f} | {fired} of {total} |")
    print()


def main():
    if INDEPENDENT:
        tmp, cases = tempfile.mkdtemp(), [((r, [r, *k], t)) for r, k, t in independent_experiments()]
        trajectories, seeds = ["trapezoid", "pulses", "multisine"], INDEPENDENT_SEEDS
    else:
        (tmp, trajectories, cases), seeds = experiments(), SEEDS
    with concurrent.futures.ThreadPoolExecutor(os.cpu_count() or 1) as pool:
        runs_of = [
            [pool.submit(one_run, tmp, n, flags, seed, truth) for seed in range(1, seeds + 1)]
            for n, (_, flags, truth) in enumerate(cases)
        ]
        runs_of = [[f.result() for f in futures] for futures in runs_of]
    limit = rms_limit(seeds)
    missed = collections.Counter()
    counts = collections.Counter()
    contradicted = collections.Counter()
    contradicted_run_by_run = collections.Counter()
    runs = collections.Counter()
    experiments_held = collections.Counter()
    runs_held = collections.Counter()
    for (tname, _, _), results in zip(cases, runs_of):
        rms = [math.sqrt(statistics.fmean(z[j] ** 2 for z, _ in results)) for j in range(3)]
        holds = max(rms) <= limit
        experiments_held[tname] += holds
        for z, fired in results:
            runs[tname] += 1
            run_holds = all(abs(v) <= HOLDS_SIGMAS for v in z)
            runs_held[tname] += run_holds
            if not holds and not any(m == "aiv" and c in SIGMA_CLAIMS for m, c in fired):
                missed[tname] += 1
            for method, code in fired:
                counts[(tname, method, code)] += 1
                judged = code in SIGMA_CLAIMS and method == "aiv"
                if code in CONTRADICTED or (judged and holds):
                    contradicted[(tname, method, code)] += 1
                if code in CONTRADICTED or (judged and run_holds):
                    contradicted_run_by_run[(tname, method, code)] += 1
    print_experiments(cases, runs_of, limit)
    codes = sorted({c for (_, _, c) in counts})
    flags = f" and `{' '.join(FLAGS)}`" if FLAGS else ""
    per = len(cases) // len(trajectories)
    what = ("the independent simulator's disturbances × two masses and gains" if INDEPENDENT
            else "noise none/emps/paper/real × plant smooth/exact × three masses and gains")
    print(f"Correct-model data: {len(cases)} simulated experiments ({what}), "
          f"each with {seeds} noise seeds, {sum(runs.values())} runs, identified with the defaults{flags}. "
          "Each cell: runs where the warning fired, and in brackets those where the truth contradicts it.\n")
    print("| warning | method | " + " | ".join(f"{t} ({runs[t]})" for t in trajectories) + " | when the truth contradicts it |")
    print("|---|---|" + "---|" * len(trajectories) + "---|")
    for code in codes:
        for method in ["ls", "iv", "aiv", "didim"]:
            row = [(counts[(t, method, code)], contradicted[(t, method, code)]) for t in trajectories]
            if sum(c for c, _ in row) == 0:
                continue
            if code in CONTRADICTED:
                when = f"always ({CONTRADICTED[code]})"
            elif code in SIGMA_CLAIMS and method == "aiv":
                when = f"when AIV's σ hold on that experiment ({SIGMA_CLAIMS[code]})"
            elif code in SIGMA_CLAIMS:
                when = "not judged (a claim on IV's σ, which assume white noise)"
            else:
                when = "never"
            print(f"| `{code}` | {method} | " + " | ".join(f"{c} ({x})" for c, x in row) + f" | {when} |")
    print("\nWhat the warnings miss (runs of experiments where AIV's σ do not hold and no warning on AIV's "
          "σ fired): " + ", ".join(f"{t} {missed[t]}" for t in trajectories) + ".")
    print(f"\nExperiments where AIV's σ hold (over the {seeds} seeds, the rms of AIV's error over its σ "
          f"is at most {limit:.2f} on every parameter, the level N(0, 1) errors exceed with "
          f"probability {HOLDS_LEVEL:g}): "
          + ", ".join(f"{t} {experiments_held[t]} of {per}" for t in trajectories) + ".")
    print(f"\nJudged run by run instead (a run where AIV is within {HOLDS_SIGMAS:g} of its σ of the "
          "truth on every parameter contradicts the warnings on AIV's σ): AIV within "
          + ", ".join(f"{t} {runs_held[t]} of {runs[t]}" for t in trajectories)
          + " runs; contradicted "
          + ", ".join(f"`{c}` {m} {t} {x}" for (t, m, c), x in sorted(contradicted_run_by_run.items()) if x and c in SIGMA_CLAIMS)
          + ".")
    if INDEPENDENT:
        return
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
