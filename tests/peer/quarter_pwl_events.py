#!/usr/bin/python3
"""Independent switch times of the piecewise-linear quarter car (preset quarter-car-pwl).

Each branch is a linear ODE y' = A_b y, so between switches y(t) = expm(A_b (t - t_s)) y_s
exactly; a switch is a zero of V = x1' - x2' along that closed form, bracketed on a fine scan
and refined by Brent's method. Nothing here comes from jounce. Usage:
  quarter_pwl_events.py EVENTS.csv X1_0 T_END TOL [MORE.csv ...]
compares with jounce's events file and exits 1 when any time differs by more than TOL; with
more files, each is compared in turn (a line each, named by its file).
"""
import csv
import sys

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

M, m, ct, k = 592.25, 108.5, 258000.0, 55000.0
c = {0: 1000.0, 1: 3000.0}  # 0 compression (V < 0), 1 rebound (V >= 0)


def A(branch):
    d = c[branch]
    return np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                     [-k / M, k / M, -d / M, d / M],
                     [k / m, -(k + ct) / m, d / m, -d / m]])


def V(y):
    return y[2] - y[3]


def switch_times(x1_0, t_end):
    y = np.array([x1_0, 0.0, 0.0, 0.0])
    t = 0.0
    # start from rest: V = 0, the branch is that of the sign of V' (the same in both branches)
    branch = 1 if V(A(0) @ y) > 0 else 0
    times = []
    while True:
        Ab = A(branch)
        f = lambda s: V(expm(Ab * s) @ y)
        h = 1e-3
        s0, g0 = 1e-12, f(1e-12)
        found = None
        while t + s0 < t_end:
            s1 = s0 + h
            g1 = f(s1)
            if g0 * g1 < 0:
                found = brentq(f, s0, s1, xtol=1e-15, rtol=1e-15, maxiter=200)
                break
            s0, g0 = s1, g1
        if found is None or t + found > t_end:
            return times
        y = expm(Ab * found) @ y
        t += found
        times.append(t)
        branch = 1 - branch


def compare(path, ref, tol, label):
    with open(path) as fh:
        got = [float(r["t"]) for r in csv.DictReader(fh)]
    if len(got) != len(ref):
        print(f"{label}FAIL: {len(got)} switches in {path}, {len(ref)} in the closed form")
        return False
    worst = max(abs(a - b) for a, b in zip(got, ref)) if ref else 0.0
    print(f"{label}{len(ref)} switches; largest difference from the closed form {worst:.3e} s (tolerance {tol:g})")
    return worst <= tol


def main():
    path, x1_0, t_end, tol = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    ref = switch_times(x1_0, t_end)
    paths = [path] + sys.argv[5:]
    ok = [compare(p, ref, tol, p[:-4] + ": " if len(paths) > 1 else "") for p in paths]
    return 0 if all(ok) else 1


if __name__ == "__main__":
    sys.exit(main())
