#!/usr/bin/env python3
"""Latency of the interface as a person sees it: key to new numbers on screen, in tmux.

    benches/tmux_latency.py [DATA] [TRIALS]

Starts `idim tui DATA` (release build) in a detached 100x30 tmux session, turns a knob
back and forth TRIALS times and times each turn from `tmux send-keys` to the capture in which
the mass row of the estimates has changed and `[computing…]` is gone. Prints the median and
the range per knob. The figures include tmux's own round trips (one `send-keys` and a
`capture-pane` every few ms, about 3 ms each on a 2-core machine), so they are upper bounds.
Needs tmux and python3; quoted in README.md ("Speed").
"""
import statistics
import subprocess
import sys
import time

DATA = sys.argv[1] if len(sys.argv) > 1 else "../shared/emps/DATA_EMPS.mat"
TRIALS = int(sys.argv[2]) if len(sys.argv) > 2 else 11
SESSION = "idim-latency"


def tmux(*args):
    return subprocess.run(["tmux", *args], capture_output=True, text=True).stdout


def mass_row(screen):
    for line in screen.splitlines():
        if "││M " in line:
            return line.split("││")[1]
    return None


def turns(keys_to_select, up, down):
    for k in keys_to_select:
        tmux("send-keys", "-t", SESSION, k)
        time.sleep(0.3)
    times = []
    for i in range(TRIALS):
        before = mass_row(tmux("capture-pane", "-p", "-t", SESSION))
        start = time.perf_counter()
        tmux("send-keys", "-t", SESSION, up if i % 2 == 0 else down)
        while True:
            screen = tmux("capture-pane", "-p", "-t", SESSION)
            if mass_row(screen) != before and "computing" not in screen:
                break
            time.sleep(0.002)
            if time.perf_counter() - start > 10:
                raise SystemExit("no new numbers within 10 s")
        times.append((time.perf_counter() - start) * 1000)
        time.sleep(0.3)
    return times


def main():
    tmux("kill-session", "-t", SESSION)
    tmux("new-session", "-d", "-s", SESSION, "-x", "100", "-y", "30",
         f"./target/release/idim tui {DATA}")
    time.sleep(2)
    try:
        # The knob list starts on fq; max AR order is four down, fp one down from fq.
        for name, select, up, down in [
            ("fq turn (LS and IV)", [], "l", "h"),
            ("max AR turn (AIV alone)", ["j", "j", "j", "j"], "h", "l"),
            ("fp turn (everything)", ["k", "k", "k"], "l", "h"),
        ]:
            t = turns(select, up, down)
            print(f"{name:<26} median {statistics.median(t):6.1f} ms"
                  f"  (min {min(t):.1f}, max {max(t):.1f}, {len(t)} turns)")
    finally:
        tmux("kill-session", "-t", SESSION)


if __name__ == "__main__":
    main()
