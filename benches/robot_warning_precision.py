#!/usr/bin/env python3
"""The robot warnings' precision: how often each fires on data of a simulator that is not idim's.

The experiments come from tests/reference/independent_robot.py (pinocchio's dynamics, its
own excitation, controller, integrator and AR(1) torque disturbance; needs pinocchio,
numpy and scipy): the planar arm and UR5, 20 s each, SEEDS seeds, kept in the temporary
folder's `idim-independent-robot` (the simulation is the slow part). Every record is
identified with `idim identify DATA --robot R --method all` (and the flags after `--`),
and every warning is counted per method.

How a warning is judged against the truth (the simulated model is the one identified):
- `position_periodic`, `offset_missing`, `implausible`, `not_physical`: the truth has no
  ripple, no offset, positive friction and armature, and a physical inertia: contradicted
  whenever they fire.
- `ls_bias` says LS's σ do not cover its error on the parameter it names: contradicted
  where LS's σ hold on that parameter over the robot's seeds (the rms of its error over its
  σ at most the level N(0, 1) errors exceed with probability 0.01).
- Others (`not_white`, `ill_conditioned`, `loop_rings`, …) state facts of the record; they
  are counted, not judged.

    benches/robot_warning_precision.py [SEEDS] [-- FLAG …]   # needs cargo build --release

Prints a markdown table (docs/validation.md, "The warnings' precision", robots).
"""

import collections
import concurrent.futures
import json
import math
import os
import re
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")
sys.path.insert(0, os.path.join(ROOT, "tests", "reference"))
import independent_robot  # noqa: E402  (its ROBOTS: the truth of the joint terms)

IDIM = os.environ.get("IDIM_BINARY", os.path.join(ROOT, "target", "release", "idim"))
ARGS, FLAGS = (sys.argv[1:sys.argv.index("--")], sys.argv[sys.argv.index("--") + 1:]) \
    if "--" in sys.argv else (sys.argv[1:], [])
SEEDS = int(ARGS[0]) if ARGS else 10
FIRST_SEED = 301
HOLDS_LEVEL = 0.01
CONTRADICTED = {
    "position_periodic": "the simulated robot has no ripple",
    "offset_missing": "the simulated robot has no offset",
    "implausible": "the simulated friction and armature are positive",
    "not_physical": "the simulated robot is physical",
}
UR5_DESCRIPTION = """urdf = {urdf!r}
[defaults]
terms = "armature + viscous + coulomb"
kp = 50.0
kv = 10.0
gtau = 20.0
umax = 10.0
values = {{ Ia = 0.05, Fv = 0.5, Fc = 1.0 }}
[joints.wrist_1_joint]
kv = 1.0
gtau = 10.0
[joints.wrist_2_joint]
kv = 1.0
gtau = 10.0
[joints.wrist_3_joint]
kv = 1.0
gtau = 10.0
"""


def run(args):
    out = subprocess.run([IDIM, *args], capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"idim {' '.join(args)}: {out.stderr.strip()}")
    return out.stdout


def records(robot, folder):
    """The robot's records, simulated once (all seeds in one process)."""
    seeds = [str(FIRST_SEED + k) for k in range(SEEDS)]
    paths = [os.path.join(folder, f"{robot}_{s}.mat") for s in seeds]
    missing = [s for s, p in zip(seeds, paths) if not os.path.exists(p)]
    if missing:
        script = os.path.join(ROOT, "tests", "reference", "independent_robot.py")
        subprocess.run([sys.executable, script, robot, folder, "20", *missing], check=True, cwd=ROOT)
    return paths


def description(robot, folder):
    if robot == "planar":
        return os.path.join(ROOT, "data", "robots", "planar_2r.toml")
    path = os.path.join(folder, "ur5.toml")
    urdf = os.path.abspath(os.path.join(ROOT, "..", "shared", "robots", "ur5_robot.urdf"))
    with open(path, "w") as f:
        f.write(UR5_DESCRIPTION.format(urdf=urdf))
    return path


def truth_of(robot, parameter, joint_names):
    """A base parameter's true value: its URDF part plus its joint terms' (Ia, Fv, Fc)."""
    terms = independent_robot.ROBOTS[robot]["joints"]
    value = parameter["urdf_value"]
    for name, coefficient in parameter["definition"].items():
        term, _, joint = name.partition(".")
        column = {"Ia": 4, "Fv": 5, "Fc": 6}.get(term)
        if column is not None and joint in joint_names:
            value += coefficient * terms[joint_names.index(joint)][column]
    return value


def one_run(robot, path, desc):
    report = json.loads(run(["identify", path, "--robot", desc, "--method", "all", "--format", "json", *FLAGS]))
    joints = [j["joint"] for j in report["results"][0]["joints"]]
    truth = {p["name"]: truth_of(robot, p, joints) for p in report["base_parameters"]}
    z = {}
    for r in report["results"]:
        z[r["method"]] = {p["name"]: (p["value"] - truth[p["name"]]) / p["std"]
                          for p in r["base_parameters"] if p["std"] > 0}
    # The robot report's warnings are one list; a method's own ones name it.
    def method_of(message):
        for key, title in [("ls", "IDIM-LS"), ("aiv", "IDIM-AIV"), ("iv", "IDIM-IV"), ("didim", "DIDIM")]:
            if title in message:
                return key
        return "data"
    fired = [(method_of(w["message"]), w["code"], w["message"]) for w in report["warnings"]]
    return z, fired


def rms_limit(n):
    z = statistics.NormalDist().inv_cdf(1.0 - HOLDS_LEVEL / 2.0)
    chi2 = n * (1.0 - 2.0 / (9.0 * n) + z * math.sqrt(2.0 / (9.0 * n))) ** 3
    return math.sqrt(chi2 / n)


def main():
    folder = os.path.join(tempfile.gettempdir(), "idim-independent-robot")
    os.makedirs(folder, exist_ok=True)
    robots = ["planar", "ur5"]
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        paths = dict(zip(robots, pool.map(lambda r: records(r, folder), robots)))
        descs = {r: description(r, folder) for r in robots}
        runs = {r: list(pool.map(lambda p, r=r: one_run(r, p, descs[r]), paths[r])) for r in robots}
    limit = rms_limit(SEEDS)
    counts, contradicted, judged = collections.Counter(), collections.Counter(), set()
    held = {}
    for robot in robots:
        for method in ["ls", "iv", "aiv"]:
            names = runs[robot][0][0].get(method, {}).keys()
            held[(robot, method)] = {
                n: math.sqrt(statistics.fmean(z[method][n] ** 2 for z, _ in runs[robot])) <= limit
                for n in names
            }
        for _, fired in runs[robot]:
            for method, code, message in {(m, c, msg) for m, c, msg in fired}:
                counts[(robot, method, code)] += 1
                if code in CONTRADICTED:
                    contradicted[(robot, method, code)] += 1
                elif code == "ls_bias":
                    judged.add(code)
                    name = re.search(r"estimate on (\S+): its σ", message)
                    if name and held[(robot, "ls")].get(name.group(1), False):
                        contradicted[(robot, method, code)] += 1
    flags = f" and `{' '.join(FLAGS)}`" if FLAGS else ""
    print(f"Records of the independent robot simulator: the planar arm and UR5, 20 s, seeds "
          f"{FIRST_SEED}–{FIRST_SEED + SEEDS - 1}, identified with the defaults{flags}. Each cell: "
          "runs where the warning fired, and in brackets those where the truth contradicts it.\n")
    print("| warning | method | planar arm (" + str(SEEDS) + ") | UR5 (" + str(SEEDS) + ") | when the truth contradicts it |")
    print("|---|---|---|---|---|")
    for code in sorted({c for (_, _, c) in counts}):
        for method in sorted({m for (_, m, c) in counts if c == code}):
            cells = [f"{counts[(r, method, code)]} ({contradicted[(r, method, code)]})" for r in robots]
            if code in CONTRADICTED:
                when = f"always ({CONTRADICTED[code]})"
            elif code in judged:
                when = "when LS's σ hold on the parameter it names, over the seeds"
            else:
                when = "not judged (a fact of the record)"
            print(f"| `{code}` | {method} | " + " | ".join(cells) + f" | {when} |")
    for robot in robots:
        for method in ["ls", "iv", "aiv"]:
            h = held[(robot, method)]
            print(f"\n{robot} {method}: σ hold (rms z ≤ {limit:.2f} over the seeds) on {sum(h.values())} "
                  f"of {len(h)} base parameters" + (": not on " + ", ".join(n for n, ok in h.items() if not ok) if not all(h.values()) else ""))


if __name__ == "__main__":
    main()
