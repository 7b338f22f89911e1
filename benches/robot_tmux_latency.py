#!/usr/bin/env python3
"""The robot interface's latency as a person sees it: a knob turn to LS, and to every method's end.

    benches/robot_tmux_latency.py DATA ROBOT [TRIALS]

Starts `idim tui DATA --robot ROBOT` (release build) in a detached 120x36 tmux session, waits
for its first run to end, then turns fq up and down TRIALS times. Each turn is timed from
`tmux send-keys` to the first capture whose status line says the methods run (LS's answer
has arrived: "no verdict while IV, AIV run") and to the first in which nothing runs any more.
Then `idim identify DATA --robot ROBOT --method all --fq F` runs TRIALS times as whole
processes at the same settings, alternating the two cut-offs, for the ratio the issue asks
(all methods within 1.5x of the batch command). The captures cost tmux's own round trips
(a few ms each), so the interface's figures are upper bounds. `IDIM=PATH` times another
binary. Needs tmux and python3.

UR5 as in docs/performance.md: the description of tests/common (`ur5_description_file`),
the record `idim simulate --robot ur5.toml --duration 20 --noise encoder=5e-8,ar1=0.2@0.95
--out ur5_20.csv`.
"""
import os
import statistics
import subprocess
import sys
import time

SESSION = "idim-robot-latency"
IDIM = os.environ.get("IDIM", "./target/release/idim")


def tmux(*args):
    return subprocess.run(["tmux", *args], capture_output=True, text=True).stdout


def status(screen):
    """The verdict line: third from the bottom."""
    lines = screen.splitlines()
    return lines[-3] if len(lines) >= 3 else ""


def wait_idle(limit):
    start = time.perf_counter()
    while time.perf_counter() - start < limit:
        line = status(tmux("capture-pane", "-p", "-t", SESSION))
        if line.startswith("report") or line.startswith("no verdict:"):
            return
        time.sleep(0.05)
    raise SystemExit(f"the interface did not settle within {limit} s")


def turn(key, limit=60.0):
    """(seconds to LS's answer, seconds to the end of every method) of one key."""
    start = time.perf_counter()
    tmux("send-keys", "-t", SESSION, key)
    to_ls = None
    while True:
        now = time.perf_counter() - start
        if now > limit:
            raise SystemExit(f"no end within {limit} s")
        line = status(tmux("capture-pane", "-p", "-t", SESSION))
        if to_ls is None and "while" in line and "recompute" not in line:
            to_ls = now
        if to_ls is not None and "while" not in line:
            return to_ls, now
        time.sleep(0.005)


def batch(data, robot, fq):
    start = time.perf_counter()
    subprocess.run(
        [IDIM, "identify", data, "--robot", robot, "--method", "all", "--fq", fq,
         "--format", "json"],
        check=True, capture_output=True)
    return time.perf_counter() - start


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    data, robot = sys.argv[1], sys.argv[2]
    trials = int(sys.argv[3]) if len(sys.argv) > 3 else 7
    tmux("kill-session", "-t", SESSION)
    tmux("new-session", "-d", "-s", SESSION, "-x", "120", "-y", "36",
         f"{IDIM} tui {data} --robot {robot}")
    try:
        wait_idle(120)
        times = []
        for i in range(trials):
            times.append(turn("l" if i % 2 == 0 else "h"))
            time.sleep(0.5)
    finally:
        tmux("kill-session", "-t", SESSION)
    # fq starts at 60 Hz: the turns alternate 65 and 60.
    batches = [batch(data, robot, "65" if i % 2 == 0 else "60") for i in range(trials)]
    ls = [t[0] for t in times]
    done = [t[1] for t in times]
    print(f"knob turn to LS on screen      median {statistics.median(ls):5.2f} s"
          f"  (min {min(ls):.2f}, max {max(ls):.2f}, {trials} turns)")
    print(f"knob turn to every method      median {statistics.median(done):5.2f} s"
          f"  (min {min(done):.2f}, max {max(done):.2f})")
    print(f"identify --method all (process) median {statistics.median(batches):5.2f} s"
          f"  (min {min(batches):.2f}, max {max(batches):.2f})")
    print(f"ratio of the medians            {statistics.median(done) / statistics.median(batches):.2f}")


if __name__ == "__main__":
    main()
