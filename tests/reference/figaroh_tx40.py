"""FIGAROH's own least squares on the Stäubli TX40 record, for docs/real-robot.md.

Run with FIGAROH's examples checked out (github.com/thanhndv212/figaroh-examples; its
`examples/staubli_TX40/`, `examples/templates/` and `models/staubli_tx40_description/`):

    python3 tests/reference/figaroh_tx40.py PATH/TO/figaroh-examples

Made with figaroh 1.0.2, pin (pinocchio) 4.1.0, numpy 2.4.6, scipy 1.17.1, Python 3.11
(2026-12-25). The example's unified configuration (`staubli_tx40_unified_config.yaml`)
says `sampling_frequency: 1000.0`, while its legacy one and the record are 5 kHz
(ts = 0.2 ms); the script runs both, the shipped file and a copy at 5000 Hz, and prints
for each the number of base parameters, the condition number, and each joint's residual
RMS on the decimated identification rows (FIGAROH's own solve: Butterworth 100 Hz of
order 4, decimation by 10, ordinary least squares, no coupled wrist: `add_additional_parameters`
is not called by 1.0.2's solve, and the base parameters stay 58).
"""
import os
import shutil
import sys

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402


def prepare(examples):
    """The TX40 example folder with the templates its configuration extends beside it."""
    tx40 = os.path.join(examples, "examples", "staubli_TX40")
    config = os.path.join(tx40, "config")
    for name in ("base_robot_config.yaml", "manipulator_robot.yaml"):
        source = os.path.join(examples, "examples", "templates", name)
        for folder in (config, os.path.join(tx40, "templates")):
            os.makedirs(folder, exist_ok=True)
            shutil.copy(source, os.path.join(folder, name))
    shipped = os.path.join(config, "staubli_tx40_unified_config.yaml")
    at_5khz = os.path.join(config, "tx40_5khz.yaml")
    with open(shipped) as f:
        text = f.read()
    with open(at_5khz, "w") as f:
        f.write(text.replace("sampling_frequency: 1000.0", "sampling_frequency: 5000.0"))
    lower = os.path.join(examples, "examples", "staubli_tx40")
    if not os.path.exists(lower):
        os.symlink("staubli_TX40", lower)
    return tx40, {"shipped (1000 Hz)": shipped, "at 5000 Hz": at_5khz}


def run(examples, tx40, config):
    sys.path.insert(0, examples)
    os.chdir(tx40)
    from examples.staubli_tx40.utils.staubli_tx40_tools import TX40Identification
    from figaroh.tools.robot import load_robot

    robot = load_robot(
        "urdf/tx40_mdh_modified.urdf",
        package_dirs=os.path.join(examples, "models"),
    )
    identification = TX40Identification(robot, config)
    identification.initialize()
    identification.solve(decimate=True, plotting=False, save_results=False, wls=False)
    tau = identification.tau_noised
    residual = tau - identification.dynamic_regressor_base @ identification.phi_base
    n = 6
    rows = len(tau) // n
    rms = [float(np.sqrt(np.mean(residual[i * rows:(i + 1) * rows] ** 2))) for i in range(n)]
    return len(identification.params_base), identification.result["condition number"], rms


def main():
    examples = os.path.abspath(sys.argv[1])
    tx40, configs = prepare(examples)
    for label, config in configs.items():
        base, condition, rms = run(examples, tx40, config)
        print(f"{label}: {base} base parameters, condition number {condition:.1f}")
        print("  residual RMS per joint, N·m: " + " / ".join(f"{r:.2f}" for r in rms))


if __name__ == "__main__":
    main()
