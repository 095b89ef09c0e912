#!/usr/bin/python3
"""A measured road from a file, knots every 0.1 m, against an independent SciPy integration.

The file holds s,height at s = 0, 0.1, ..., 30 m, heights drawn at random (seeded) within
+-10 mm: linear between the knots, so r' jumps at every knot. The linear quarter car
(quarter-car-linear, written out from jounce show) at 10 m/s meets a knot every 10 ms, 250
of them in 2.5 s. SciPy's DOP853 at rtol 1e-12 runs knot to knot (the exact piecewise-smooth
solution); jounce simulate --road file:path=F --speed 10 must agree to 1e-7 m at every grid
point under auto, dop853, cvode-bdf-klu and arkode-erk. An integrator that stepped across
knots would meet a kink inside a step on every step; the step-level check that every knot is a
step end is tests/test_drive.c's test_file_knots.
Usage: road_file.py PATH/TO/jounce
"""
import os
import sys
import tempfile

import numpy as np
from scipy.integrate import solve_ivp

import peer_run

M, m, KT, K, C = 592.25, 108.5, 258000.0, 55000.0, 2000.0
V, T_END, DT = 10.0, 2.5, 0.005
S = np.round(np.arange(0, 30.0001, 0.1), 10)
R = np.random.default_rng(14).uniform(-0.01, 0.01, S.size)
R[0] = 0.0  # the car starts at rest on the first knot


def main():
    jounce = sys.argv[1]
    fails = 0
    knots = [s / V for s in S if 0 < s / V < T_END]
    grid = np.round(np.arange(0, T_END + 1e-9, DT), 10)
    y = np.zeros(4)
    ref = {}
    for a, b in zip([0.0] + knots, knots + [T_END]):
        # one knot interval at a time: road() picks the interval of the midpoint's side
        mid = 0.5 * (a + b)
        k = np.searchsorted(S, V * mid, side="right") - 1
        slope = (R[k + 1] - R[k]) / (S[k + 1] - S[k])

        def g(t, yy, k=k, slope=slope):
            x1, x2, v1, v2 = yy
            r = R[k] + slope * (V * t - S[k])
            fs = K * (x1 - x2) + C * (v1 - v2)
            return [v1, v2, -fs / M, (fs - KT * (x2 - r)) / m]
        sol = solve_ivp(g, (a, b), y, method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
        for t in grid[(grid >= a) & (grid <= b)]:
            ref[round(float(t), 10)] = sol.sol(t)
        y = sol.y[:, -1]
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "road.csv")
        with open(path, "w") as fh:
            fh.write("s,height\n")
            for s, r in zip(S, R):
                fh.write(f"{s:.1f},{r:.17g}\n")
        for integ in ("auto", "dop853", "cvode-bdf-klu", "arkode-erk"):
            rows, _ = peer_run.simulate_rows(jounce, [
                "--model", "quarter-car-linear", "--t-end", str(T_END), "--dt-out", str(DT),
                "--road", f"file:path={path}", "--speed", str(V), "--integrator", integ,
                "--rtol", "1e-11", "--atol", "1e-13"], tmp)
            if rows is None:
                fails += 1
                continue
            err, n = peer_run.max_error(rows, ref, ("x1", "x2"), digits=10)
            peak = max([abs(float(r["x2"])) for r in rows if round(float(r["t"]), 10) in ref]
                       or [0.0])
            ok = err <= 1e-7 and peak > 1e-3 and n == grid.size
            fails += peer_run.report(ok, f"file road, {len(knots)} knots, {integ}: max |x - ref| = "
                                     f"{err:.3g} m over {n} points (peak x2 {peak:.4f} m)")
    return peer_run.verdict("road_file", fails)


if __name__ == "__main__":
    sys.exit(main())
