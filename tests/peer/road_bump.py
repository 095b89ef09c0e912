#!/usr/bin/python3
"""The quarter car over the issue's road bump against an independent SciPy integration.

A 70 mm half-sine bump 0.5 m long starting 1 m ahead at 10 km/h, r = H sin(pi (v t - X) / L)
on the bump, 0 elsewhere, under the tyre (U = x2 - r). Written out here from the model's
parameters (jounce show): body 592.25 kg, wheel 108.5 kg, tyre 258000 N/m, spring 55000 N/m.
1. quarter-car-linear (damper 2000 N s/m): SciPy's DOP853 at rtol 1e-12 in three pieces split
   at the bump's start and end; jounce simulate --road ... --speed 10kmh must agree to 1e-7 m
   at every grid point, under auto, cvode-bdf-klu and arkode-erk.
2. quarter-car-pwl (damper 1000 compression, 3000 rebound; switch at V = x1' - x2' = 0): the
   reference integrates each branch with SciPy's event location (pieces split at the bump's
   ends and at every switch); every switch time of jounce's --events must match to 1e-8 s
   under auto, dop853 and cvode-bdf-klu, and the first, at the bump's start from rest, must
   be the stop time exactly.
Usage: road_bump.py PATH/TO/jounce
"""
import sys
import tempfile

import numpy as np
from scipy.integrate import solve_ivp

import peer_run
import quarter_cubic

M, m, KT, K = 592.25, 108.5, 258000.0, 55000.0
H, L, X, V = 0.07, 0.5, 1.0, 10 / 3.6
T_END = 3.0
SPEC = "half-sine:height=70mm,length=0.5,at=1"
T1, T2 = X / V, (X + L) / V
road = quarter_cubic.half_sine(H, L, X, V)


def rhs(c):
    def f(t, y):
        x1, x2, v1, v2 = y
        r, rd = road(t)
        fs = K * (x1 - x2) + c(v1 - v2) * (v1 - v2)
        ft = KT * (x2 - r)
        return [v1, v2, -fs / M, (fs - ft) / m]
    return f


def run_jounce(jounce, model, integ, tmp, extra=()):
    rows, evs = peer_run.simulate(jounce, [
        "--model", model, "--t-end", str(T_END), "--dt-out", "0.01", "--road", SPEC, "--speed",
        "10kmh", "--integrator", integ, "--rtol", "1e-11", "--atol", "1e-13", *extra], tmp)
    if rows is None:
        return None, None
    return rows, [float(r["t"]) for r in evs]


def main():
    jounce = sys.argv[1]
    fails = 0
    grid = np.round(np.arange(0, T_END + 1e-9, 0.01), 10)
    # 1. linear
    f = rhs(lambda dv: 2000.0)
    y = [0.0, 0.0, 0.0, 0.0]
    ts, ys = [], []
    for a, b in ((0.0, T1), (T1, T2), (T2, T_END)):
        sol = solve_ivp(f, (a, b), y, method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
        pts = grid[(grid >= a) & (grid <= b)]
        ts += list(pts)
        ys += list(sol.sol(pts).T)
        y = sol.y[:, -1]
    ref = {round(t, 10): v for t, v in zip(ts, ys)}
    with tempfile.TemporaryDirectory() as tmp:
        for integ in ("auto", "cvode-bdf-klu", "arkode-erk"):
            rows, _ = run_jounce(jounce, "quarter-car-linear", integ, tmp)
            if rows is None:
                fails += 1
                continue
            err, _ = peer_run.max_error(rows, ref, ("x1", "x2"), digits=10)
            peak = max(abs(float(r["x2"])) for r in rows)
            ok = err <= 1e-7 and peak > 0.02
            fails += peer_run.report(
                ok, f"linear {integ}: max |x - ref| = {err:.3g} m (peak x2 {peak:.4f} m)")
        # 2. piecewise-linear: switch times
        switches = []
        y = [0.0, 0.0, 0.0, 0.0]
        t = 0.0
        # from rest V = 0 until the bump: rebound (V >= 0, the start rule), and the bump's first
        # push on the wheel (V < 0) is a switch right at its start
        reb, just = True, False
        t = T1  # at rest until the bump, exactly
        while t < T_END - 1e-12:
            nxt = min([b for b in (T1, T2, T_END) if b > t + 1e-12])
            c = 3000.0 if reb else 1000.0
            g = lambda tt, yy: yy[2] - yy[3]
            g.terminal = True
            g.direction = -1 if reb else 1
            sol = solve_ivp(rhs(lambda dv, c=c: c), (t, nxt), y, method="DOP853", rtol=1e-13,
                            atol=1e-15, events=g)
            ev = [te for te in sol.t_events[0] if not (just and te - t < 1e-9)]
            if ev:
                sol = solve_ivp(rhs(lambda dv, c=c: c), (t, ev[0]), y, method="DOP853",
                                rtol=1e-13, atol=1e-15) if ev[0] > t else None
                t = ev[0]
                y = sol.y[:, -1] if sol is not None else y
                switches.append(t)
                reb, just = not reb, True
            else:
                t, y, just = nxt, sol.y[:, -1], False
        # The first switch is the bump's start (t = 0.36 s) from rest, where V = 0 and V'' < 0:
        # the simulator switches at the stop time itself (before, the guard band let V ~ tau^2
        # be seen only 8.8e-9 s later). The rest are located on the dense output: 1e-12 s for
        # DOP853 at rtol 1e-11, a few 1e-10 s for BDF (its order-5 interpolant).
        for integ, limit in (("auto", 1e-8), ("dop853", 1e-8), ("cvode-bdf-klu", 1e-8)):
            _, evs = run_jounce(jounce, "quarter-car-pwl", integ, tmp)
            if evs is None:
                fails += 1
                continue
            # before the bump V = 0 exactly: jounce starts in rebound (V >= 0) like this reference
            n = min(len(evs), len(switches))
            err = max([abs(a - b) for a, b in zip(evs[:n], switches[:n])] or [np.inf])
            ok = len(evs) == len(switches) and len(evs) > 0 and err <= limit
            ok = ok and evs[0] == T1  # exactly at the stop time
            if integ == "cvode-bdf-klu" or not ok:
                for i, (a, b) in enumerate(zip(evs[:n], switches[:n])):
                    print(f"  switch {i}: jounce {a:.12f} reference {b:.12f} diff {a - b:.3g}")
            fails += peer_run.report(
                ok, f"piecewise-linear {integ}: {len(evs)} switches (reference {len(switches)}), "
                f"max |t - ref| = {err:.3g} s (limit {limit:g})")
    return peer_run.verdict("road_bump", fails)


if __name__ == "__main__":
    sys.exit(main())
