#!/usr/bin/python3
"""Issue 13's ratio in instructions, which the load of the machine does not change: `auto` (or
another integrator) against the hand-written DOP853 loop on fc-pwl-heave, callgrind counts of
the warm-up and three runs of each (collection toggled on jn_bench's run_once and the loop's
run) over a ladder of tolerances, each scored against the reference by `jn_bench score`; then
the ratio at equal tolerance and at equal achieved state error, by the same log-log
interpolation on the Pareto front as bench/summary.py's CPU-time table. Prints CSV rows
`rtol,what,instructions_per_run,state_err,steps,rhs` and then `equal_error,E,auto,loop,ratio`.
Needs the Release build of bench/run (build-bench/) and a reference in --dir (`jn_bench ref`).
  bench/tools/instr_ratio.py --dir bench/results/ref [--integrator auto] [--no-warnings]
                             [--rtol 1e-4,1e-6,1e-8,1e-10,1e-11,1e-12]"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from summary import time_at  # noqa: E402  (the interpolation of the CPU-time table)

B, PD = "build-bench/bench/jn_bench", "build-bench/bench/plain_dop853"
CALLS = 4  # the warm-up and --repeats 3


def collected(err):
    m = re.search(r"Collected : (\d+)", err)
    if not m:
        sys.exit("instr_ratio: callgrind printed no count:\n" + err)
    return int(m.group(1))


def row(text, case):
    """state error, steps, RHS of the last CSV row of `case` (jn_bench's columns)."""
    rows = [line.split(",") for line in text.splitlines() if line.startswith(case + ",")]
    if not rows or rows[-1][6] != "ok":
        sys.exit("instr_ratio: the run failed:\n" + text)
    return float(rows[-1][24]), int(rows[-1][11]), int(rows[-1][12])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True)
    ap.add_argument("--integrator", default="auto")
    ap.add_argument("--no-warnings", action="store_true")
    ap.add_argument("--rtol", default="1e-4,1e-6,1e-8,1e-10,1e-11,1e-12")
    a = ap.parse_args()
    vg = ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null"]
    curves = {"auto": [], "loop": []}
    print("rtol,what,instructions_per_run,state_err,steps,rhs")
    with tempfile.TemporaryDirectory() as runs:
        for tol in a.rtol.split(","):
            cmd = vg + ["--toggle-collect=run_once", B, "run", "--case", "fc-pwl-heave",
                        "--integrator", a.integrator, "--rtol", tol, "--repeats", "3",
                        "--min-time", "0", "--dir", a.dir] + (["--no-warnings"] if a.no_warnings else [])
            p = subprocess.run(cmd, capture_output=True, text=True)
            ins = collected(p.stderr) / CALLS
            err, steps, rhs = row(p.stdout, "fc-pwl-heave")
            curves["auto"].append((ins, err, tol))
            print(f"{tol},{a.integrator},{ins:.0f},{err:.4g},{steps},{rhs}")
            cmd = vg + ["--toggle-collect=run", PD, "--rtol", tol, "--repeats", "3", "--min-time",
                        "0", "--out", runs]
            p = subprocess.run(cmd, capture_output=True, text=True)
            ins = collected(p.stderr) / CALLS
            s = subprocess.run([B, "score", "--dir", a.dir, "--runs", runs], input=p.stdout,
                               capture_output=True, text=True)
            err, steps, rhs = row(s.stdout, "fc-pwl-heave")
            curves["loop"].append((ins, err, tol))
            print(f"{tol},plain-dop853,{ins:.0f},{err:.4g},{steps},{rhs}")
    print("equal_error,E,auto,loop,ratio")
    for e in (1e-6, 1e-8, 1e-10, 1e-11):
        ia, il = time_at(curves["auto"], e), time_at(curves["loop"], e)
        ratio = f"{ia / il:.3f}" if ia and il else ""
        print(f"equal_error,{e:.0e},{ia or 0:.0f},{il or 0:.0f},{ratio}")


if __name__ == "__main__":
    main()
