"""The distance of idim's robot estimates to the nearest physical robot, by a conic solver.

idim finds it with its own barrier path (src/robot/nearest_physical.rs). This script solves
the same convex problem with Clarabel's interior-point method and its positive
semidefinite cone, with nothing of idim's solver:

    min over φ of (Kφ − θ)ᵀ C⁻¹ (Kφ − θ)
    subject to  J(φ_link) ⪰ 0 for every link,  φ_term ≥ 0 for armature and friction,

where θ and C are a method's base estimate and covariance from idim's JSON report, K the
base parameters' definitions (`base_parameters[].definition`), and J the pseudo-inertia
[[½tr(I)𝟙 − I, h], [hᵀ, m]] of the link's ten standard parameters (m, mx, my, mz, Ixx,
Ixy, Iyy, Ixz, Iyz, Izz; I about the link frame's origin). A term is non-negative when its
name, less a motor's trailing `m`, is an armature, inertia, viscous or Coulomb friction
(Ia, M, Fv, Fv+, Fv-, Fv2, Fc, Fc+, Fc-), as idim's term grammar declares them. The
minimum is the infimum: the masses of the directions the data do not see may run off to
10⁵ kg on the way, which idim's path does not allow, so idim's distance is at or a little
above this one (docs/validation.md).

    idim identify DATA --robot R.toml --method all --format json > report.json
    python3 tests/reference/nearest_physical.py report.json [--fixture OUT.json]

Made with clarabel 0.11.1, numpy 2.4.6, scipy 1.17.1, Python 3.11.7.
"""
import json
import sys

import clarabel
import numpy as np
import scipy.sparse as sp

BODY = ["m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz"]
NON_NEGATIVE = {"Ia", "M", "Fv", "Fv+", "Fv-", "Fv2", "Fc", "Fc+", "Fc-"}


def standard_names(report):
    joints = [j["joint"] for j in report["results"][0]["joints"]]
    names = [f"{p}.{j}" for j in joints for p in BODY]
    for p in report["base_parameters"]:
        for name in p["definition"]:
            if name not in names:
                names.append(name)
    return joints, names


def pseudo_inertia_rows(index, joint, n):
    """J's upper triangle, column by column, as rows over φ (Clarabel's svec order)."""
    def comb(*terms):
        row = np.zeros(n)
        for p, s in terms:
            row[index[f"{p}.{joint}"]] += s
        return row
    h = 0.5
    j = [[None] * 4 for _ in range(4)]
    j[0][0] = comb(("Ixx", -h), ("Iyy", h), ("Izz", h))
    j[1][1] = comb(("Ixx", h), ("Iyy", -h), ("Izz", h))
    j[2][2] = comb(("Ixx", h), ("Iyy", h), ("Izz", -h))
    j[0][1], j[0][2], j[1][2] = comb(("Ixy", -1)), comb(("Ixz", -1)), comb(("Iyz", -1))
    j[0][3], j[1][3], j[2][3], j[3][3] = comb(("mx", 1)), comb(("my", 1)), comb(("mz", 1)), comb(("m", 1))
    rows = []
    for col in range(4):
        for row in range(col + 1):
            rows.append((1.0 if row == col else np.sqrt(2.0)) * j[row][col])
    return rows


def distance(report, result):
    joints, names = standard_names(report)
    index = {name: k for k, name in enumerate(names)}
    n = len(names)
    k = np.zeros((len(report["base_parameters"]), n))
    for r, p in enumerate(report["base_parameters"]):
        for name, c in p["definition"].items():
            k[r, index[name]] = c
    theta = np.array([p["value"] for p in result["base_parameters"]])
    lower = np.linalg.cholesky(np.array(result["covariance_matrix"]))
    m, c = np.linalg.solve(lower, k), np.linalg.solve(lower, theta)
    a_rows, cones = [], []
    non_negative = [i for i, name in enumerate(names)
                    if name.split(".")[0] in NON_NEGATIVE or name.split(".")[0][:-1] in NON_NEGATIVE]
    for i in non_negative:
        row = np.zeros(n)
        row[i] = -1.0
        a_rows.append(row)
    if non_negative:
        cones.append(clarabel.NonnegativeConeT(len(non_negative)))
    for joint in joints:
        a_rows.extend(-row for row in pseudo_inertia_rows(index, joint, n))
        cones.append(clarabel.PSDTriangleConeT(4))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-12
    solver = clarabel.DefaultSolver(
        sp.csc_matrix(2 * m.T @ m), -2 * m.T @ c, sp.csc_matrix(np.array(a_rows)),
        np.zeros(len(a_rows)), cones, settings)
    solution = solver.solve()
    residual = m @ np.array(solution.x) - c
    return str(solution.status), float(np.sqrt(max(residual @ residual, 0.0)))


def main():
    report = json.load(open(sys.argv[1]))
    out = {}
    for result in report["results"]:
        status, d = distance(report, result)
        idim = result["physical"]["distance_sigmas"]
        print(f"{result['method']}: clarabel {d:.6f} σ ({status}), idim {idim:.6f} σ")
        out[result["method"]] = d
    if "--fixture" in sys.argv:
        path = sys.argv[sys.argv.index("--fixture") + 1]
        with open(path, "w") as f:
            json.dump({"made_by": "tests/reference/nearest_physical.py (clarabel 0.11.1)",
                       "report": sys.argv[1], "distance_sigmas": out}, f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()
