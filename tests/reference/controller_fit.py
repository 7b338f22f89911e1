#!/usr/bin/env python3
"""Reference figures of the controller-fit diagnostic, computed apart from idim.

For each EMPS file (the CSV copies of ../shared/emps), the rms of the recorded controller
output vir minus the EMPS PD law kv·(kp·(qg − qm) − v̂), saturated at ±10 V, applied to the
recorded qm and qg, for the two velocity estimates (two-step (q(k) − q(k−2))/(2ts), one-step
(q(k) − q(k−1))/ts) and output delays 0, 1, 2; the pulses file's extra input pulses_N is
part of its recorded output and is subtracted. ts is the mean sample interval.

    python3 tests/reference/controller_fit.py ../shared/emps     # Python 3.11, stdlib only

Prints the figures tests/emps.rs checks (`the_declared_controller_fits_the_recorded_output`).
"""

import csv
import math
import sys

KP, KV, UMAX = 160.18, 243.45, 10.0


def misfit(path, two_step, delay):
    rows = list(csv.DictReader(open(path)))
    t = [float(r["t"]) for r in rows]
    qm = [float(r["qm"]) for r in rows]
    qg = [float(r["qg"]) for r in rows]
    vir = [float(r["vir"]) for r in rows]
    extra = [float(r.get("pulses_N") or 0.0) for r in rows]
    ts = (t[-1] - t[0]) / (len(t) - 1)
    s, c = 0.0, 0
    for k in range(2, len(t) - delay):
        v = (qm[k] - qm[k - 2]) / (2 * ts) if two_step else (qm[k] - qm[k - 1]) / ts
        u = max(-UMAX, min(UMAX, KV * (KP * (qg[k] - qm[k]) - v)))
        e = vir[k + delay] - extra[k + delay] - u
        s, c = s + e * e, c + 1
    return math.sqrt(s / c)


if __name__ == "__main__":
    emps = sys.argv[1] if len(sys.argv) > 1 else "../shared/emps"
    for name in ["emps_trapezoid.csv", "emps_pulses.csv"]:
        for two_step in [True, False]:
            for delay in [0, 1, 2]:
                figure = misfit(f"{emps}/{name}", two_step, delay)
                velocity = "two-step" if two_step else "one-step"
                print(f"{name} {velocity} delay {delay}: {figure!r} V")
