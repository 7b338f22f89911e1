"""Reads the URDF `idim identify --export-urdf` wrote with pinocchio, and compares it with
the consistent estimate idim reported.

pinocchio merges links fixed to a moving one into its body, as idim does; each joint's
body, expressed in the joint's frame, gives the ten standard parameters (m, m·c, the
inertia about the frame's origin) by `Inertia.toDynamicParameters()`, in idim's order, and
the joint's `<dynamics>` its viscous (damping) and Coulomb (friction) friction. The report
is the JSON of the same command (`consistent.standard_parameters`):

    idim identify DATA --robot R.toml --export-urdf OUT.urdf --format json > report.json
    python3 tests/reference/exported_urdf.py OUT.urdf report.json

It prints the largest difference relative to each body's scale and exits 1 above 1e-9.
Made with pinocchio 4.1.0, numpy 2.4.6, Python 3.11.7.
"""
import json
import sys

import numpy as np
import pinocchio as pin

BODY = ["m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz"]


def main():
    model = pin.buildModelFromUrdf(sys.argv[1])
    report = json.load(open(sys.argv[2]))
    values = {p["name"]: p["value"] for p in report["consistent"]["standard_parameters"]}
    worst = 0.0
    for j in range(1, model.njoints):
        name = model.names[j]
        pin_body = model.inertias[j].toDynamicParameters()
        idim_body = np.array([values[f"{p}.{name}"] for p in BODY])
        scale = max(np.abs(idim_body).max(), 1e-12)
        error = np.abs(pin_body - idim_body).max() / scale
        v = model.joints[j].idx_v
        friction = [(model.damping[v], values.get(f"Fv.{name}")),
                    (model.friction[v], values.get(f"Fc.{name}"))]
        for read, written in friction:
            if written is not None:
                error = max(error, abs(read - written) / max(abs(written), 1e-12))
        print(f"{name}: mass {pin_body[0]:.6g} kg, largest relative difference {error:.2e}")
        worst = max(worst, error)
    print(f"largest: {worst:.2e}")
    sys.exit(0 if worst < 1e-9 else 1)


if __name__ == "__main__":
    main()
