#!/usr/bin/python3
"""jounce frc's shooting curve against steady states reached by long time integration (SciPy).

The piecewise-cubic quarter car (quarter-car-pwc: body 592.25 kg, wheel 108.5 kg, tyre
258000 N/m, spring 55000 U + 5.5e6 U^3, damper 1000 V + 4000 V^3 in compression, 3000 V +
12000 V^3 in rebound, U = x1 - x2, V = U') on a 20 mm sine road, written out here. For ten
points of jounce's curve, five below and five above the body resonance, SciPy's DOP853 at
rtol 1e-12 integrates from rest, every damper switch located by an event and restarted, period
after period until the state at the period boundary stops changing (1e-11 relative: the transient then lies far below
the 1e-6 compared), then
measures the body's peak-to-peak over one more period (dense output, extremes refined by a
bounded scalar search). Every one must match jounce's amplitude to 1e-6 (relative), and the
orbit's state at t = 0 must match the steady state's to 1e-6 of its size.
Usage: frc_longtime.py PATH/TO/jounce
"""
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

M, m, KT, K1, K3 = 592.25, 108.5, 258000.0, 55000.0, 5.5e6
C1 = (1000.0, 3000.0)  # compression, rebound
C3 = (4000.0, 12000.0)
A = 0.02


def rhs(f, side):
    w = 2 * np.pi * f

    def g(t, y):
        x1, x2, v1, v2 = y
        U, V = x1 - x2, v1 - v2
        F = K1 * U + K3 * U**3 + C1[side] * V + C3[side] * V**3
        r = A * np.sin(w * t)
        return [v1, v2, -F / M, (F - KT * (x2 - r)) / m]

    return g


def switch_from(side):
    """V = x1' - x2' leaving the branch: falling in rebound, rising in compression (so a
    restart on the guard itself does not fire again)."""

    def g(t, y):
        return y[2] - y[3]

    g.terminal = True
    g.direction = -1 if side == 1 else 1
    return g


def side_of(f, t, y):
    V = y[2] - y[3]
    if abs(V) > 1e-12:
        return 1 if V > 0 else 0
    a = rhs(f, 1)(t, y)  # on the guard the damper force is ~0 on both sides: V' decides
    return 1 if a[2] - a[3] >= 0 else 0


def advance(f, t0, t1, y, dense=False):
    """Integrates from t0 to t1 across every switch; returns the state and dense pieces."""
    t, pieces = t0, []
    y = np.array(y, float)
    side = side_of(f, t, y)
    while t < t1:
        sol = solve_ivp(rhs(f, side), (t, t1), y, method="DOP853", rtol=1e-12, atol=1e-15,
                        events=switch_from(side), dense_output=dense)
        if not sol.success:
            sys.exit("solve_ivp failed: " + sol.message)
        if dense and sol.t[-1] > sol.t[0]:
            pieces.append((sol.t[0], sol.t[-1], sol.sol))
        if sol.status == 1:  # a switch: restart on the guard in the other branch
            y, t = sol.y_events[0][-1].copy(), sol.t_events[0][-1]
            side = 1 - side  # (also where the start itself sat on the guard, V' = 0 there)
        else:
            y, t = sol.y[:, -1].copy(), sol.t[-1]
    return y, pieces


def steady(f):
    T = 1.0 / f
    y = np.zeros(4)
    for k in range(600):
        yn, _ = advance(f, k * T, (k + 1) * T, y)
        if np.max(np.abs(yn - y)) <= 1e-11 * np.max(np.abs(yn)):
            return k + 1, yn
        y = yn
    sys.exit("no steady state at %g Hz" % f)


def ptp_body(f, k, y):
    T = 1.0 / f
    _, pieces = advance(f, k * T, (k + 1) * T, y, dense=True)
    ts = np.concatenate([np.linspace(a, b, 200) for a, b, _ in pieces])
    xs = np.concatenate([p(np.linspace(a, b, 200))[0] for a, b, p in pieces])

    def at(t):
        for a, b, p in pieces:
            if a <= t <= b:
                return p(t)[0]
        return p(t)[0]

    i, j = int(np.argmax(xs)), int(np.argmin(xs))
    hi = -minimize_scalar(lambda t: -at(t), bounds=(ts[max(i - 1, 0)], ts[min(i + 1, len(ts) - 1)]),
                          method="bounded", options={"xatol": 1e-12}).fun
    lo = minimize_scalar(at, bounds=(ts[max(j - 1, 0)], ts[min(j + 1, len(ts) - 1)]),
                         method="bounded", options={"xatol": 1e-12}).fun
    return max(hi, xs.max()) - min(lo, xs.min())


def main():
    jounce = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "curve.csv")
        subprocess.run([jounce, "frc", "--model", "quarter-car-pwc", "--road",
                        "sine:amplitude=20mm", "--freq", "0.5:4", "--out", out], check=True)
        rows = list(csv.DictReader(open(out)))
    f = np.array([float(r["frequency_hz"]) for r in rows])
    amp = np.array([float(r["amplitude"]) for r in rows])
    assert all(r["stable"] == "1" for r in rows), "the 20 mm curve is stable everywhere"
    assert np.all(np.diff(f) > 0), "the 20 mm curve has no fold"
    peak = f[np.argmax(amp)]
    below = [i for i in range(len(f)) if f[i] < peak - 0.05]
    above = [i for i in range(len(f)) if f[i] > peak + 0.05]
    pick = [below[int(k)] for k in np.linspace(0, len(below) - 1, 5)]
    pick += [above[int(k)] for k in np.linspace(0, len(above) - 1, 5)]
    worst = worst_y = 0.0
    for i in pick:
        k, y = steady(f[i])
        ref = ptp_body(f[i], k, y)
        err = abs(amp[i] - ref) / ref
        y0 = np.array([float(rows[i]["y0_" + s]) for s in ("x1", "x2", "x1_dot", "x2_dot")])
        err_y = np.max(np.abs(y0 - y)) / np.max(np.abs(y))
        worst, worst_y = max(worst, err), max(worst_y, err_y)
        print("f %.6f Hz: periods %4d  ptp jounce %.12g  scipy %.12g  rel %.2e  y0 %.2e"
              % (f[i], k, amp[i], ref, err, err_y))
    print("peak at %.4f Hz; worst relative amplitude error %.2e, worst y0 error %.2e"
          % (peak, worst, worst_y))
    if worst > 1e-6 or worst_y > 1e-6:
        sys.exit("FAIL: shooting and long time integration differ by more than 1e-6")


main()
