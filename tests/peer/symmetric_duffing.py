#!/usr/bin/python3
"""The symmetric network of issue 11 item 11 against an independent integration.

Two unit masses, each to ground by k1 1000 and k3 1e6, joined by k1 10 and a piecewise-linear
damper 1 / 50, started at a = b = 0.1 m from rest. By symmetry the joint never deflects, its
damper's guard V = a' - b' stays at zero, and each mass is the undamped Duffing oscillator
x'' = -1000 x - 1e6 x^3, integrated here by SciPy's DOP853 at rtol 1e-12 (nothing from jounce).
For each integrator the script runs `jounce simulate` with the exact command of the issue
(--ic a=0.1 --ic b=0.1) to 10 s and checks: exit 0, no switch, a = b and a' = b' to round-off,
the energy of each mass conserved, and a(t) equal to the reference. Usage:
  symmetric_duffing.py PATH/TO/jounce
"""
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.integrate import solve_ivp

import peer_run

MODEL = peer_run.network([("a", 1), ("b", 1)],
                         [("ga", "between = a ground; k1 = 1000; k3 = 1e6"),
                          ("gb", "between = b ground; k1 = 1000; k3 = 1e6"),
                          ("ab", "between = a b; k1 = 10; damper = piecewise-linear; "
                                 "c1_compression = 1; c1_rebound = 50")])
T_END = 10.0
# position tolerance per integrator: the phase error of each method over 10 s of an 18 Hz
# motion at its default tolerances (BDF: about 3e-6 s of phase, a' up to 8 m/s)
CASES = {
    "cvode-bdf-klu": 1e-4,
    "cvode-adams": 1e-5,
    "arkode-erk": 1e-6,
    "arkode-erk8": 1e-6,
    "cvode-bdf-noroot": 1e-4,
    "rk4-fixed": 1e-6,
    "dop853": 1e-6,
    "auto": 1e-6,
}


def energy(x, v):
    return 0.5 * v * v + 500.0 * x * x + 250000.0 * x ** 4


def main():
    jounce = sys.argv[1]
    fails = 0
    with tempfile.TemporaryDirectory() as d:
        model = os.path.join(d, "sym.ini")
        with open(model, "w") as fh:
            fh.write(MODEL)
        for integ, tol in CASES.items():
            out, ev = os.path.join(d, "t.csv"), os.path.join(d, "e.csv")
            r = subprocess.run([jounce, "simulate", "--model", model, "--ic", "a=0.1", "--ic",
                                "b=0.1", "--t-end", str(T_END), "--dt-out", "0.01",
                                "--integrator", integ, "--out", out, "--events", ev],
                               capture_output=True, text=True)
            if r.returncode != 0 or r.stderr:
                print(f"FAIL {integ}: exit {r.returncode}, stderr {r.stderr.strip()}")
                fails += 1
                continue
            with open(ev) as fh:
                n_ev = sum(1 for _ in csv.DictReader(fh))
            with open(out) as fh:
                rows = list(csv.DictReader(fh))
            t = np.array([float(q["t"]) for q in rows])
            a, b = (np.array([float(q[k]) for q in rows]) for k in ("a", "b"))
            ad, bd = (np.array([float(q[k]) for q in rows]) for k in ("a_dot", "b_dot"))
            ref = solve_ivp(lambda s, y: [y[1], -1000 * y[0] - 1e6 * y[0] ** 3], (0, T_END),
                            [0.1, 0.0], method="DOP853", rtol=1e-12, atol=1e-14, t_eval=t)
            sym = max(np.max(np.abs(a - b)), np.max(np.abs(ad - bd)))
            drift = np.max(np.abs(energy(a, ad) - energy(0.1, 0.0))) / energy(0.1, 0.0)
            err = np.max(np.abs(a - ref.y[0]))
            ok = n_ev == 0 and sym < 1e-13 and drift < 1e-5 and err < tol
            print(f"{'ok' if ok else 'FAIL'} {integ}: {n_ev} switches, |a - b| {sym:.2e}, "
                  f"energy drift {drift:.2e}, |a - reference| {err:.2e} m (tolerance {tol:g})")
            fails += not ok
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
