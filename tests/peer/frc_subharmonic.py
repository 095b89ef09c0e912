#!/usr/bin/python3
"""A subharmonic branch started at a period doubling, against SciPy.

The forced double-well Duffing oscillator x'' + 0.3 x' - x + x^3 = g sin(1.2 t) (a one-mass
network: k1 = -1, k3 = 1, c = 0.3, a force on the mass at f = 1.2 / (2 pi) Hz), written out
here, continued in the forcing amplitude g from 0.2 to 0.4: the orbit in one well period-doubles
on the way to chaos. jounce frc --period 2 --start pd follows the period-1 orbit the motion
from rest settles on, locates its period doubling and continues the period-2 branch from it.
Independently (this script, SciPy's DOP853 at rtol 1e-12):
1. the period doubling: the period-1 orbit by Newton on the period map (its monodromy by
   central differences) from a long run, the real multiplier through -1 by Brent's method in
   g: jounce's start must agree to 1e-6 (relative);
2. on jounce's period-2 branch, at its stable points: a run of 250 forcing periods from the
   branch's orbit, perturbed by 1e-3, must come back to it (x(t + 2T) = x(t) to 1e-7 and its
   state at the end on jounce's orbit to 1e-6 of its size) and be no period-1 orbit (x(t + T)
   differs by more than 1e-2): the branch is the period-2 attractor, and its peak-to-peak
   matches jounce's to 1e-6; before the doubling (g = 0.25) the same run settles on a
   period-1 orbit.
Usage: frc_subharmonic.py PATH/TO/jounce
"""
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

import peer_run

W = 1.2
T = 2 * np.pi / W
MODEL = peer_run.network([("a", 1)],
                         [("s", "between = a ground; k1 = -1; k3 = 1; damper = linear; c = 0.3")])


def flow(g):
    return lambda t, y: [y[1], -0.3 * y[1] + y[0] - y[0] ** 3 + g * np.sin(W * t)]


def run(g, y0, periods, dense=False):
    return solve_ivp(flow(g), (0.0, periods * T), y0, method="DOP853", rtol=1e-12, atol=1e-14,
                     dense_output=dense)


def period_map(g, y0):
    return run(g, y0, 1).y[:, -1]


def orbit(g, y):
    """The period-1 orbit near y by Newton, and its monodromy (central differences)."""
    for _ in range(30):
        P = period_map(g, y)
        J = np.empty((2, 2))
        for k in range(2):
            h = 1e-6 * max(1.0, abs(y[k]))
            e = np.zeros(2)
            e[k] = h
            J[:, k] = (period_map(g, y + e) - period_map(g, y - e)) / (2 * h)
        dy = np.linalg.solve(J - np.eye(2), y - P)
        y = y + dy
        if np.max(np.abs(dy)) < 1e-12:
            return y, J
    raise RuntimeError("no period-1 orbit at g = %g" % g)


def ptp(g, y0, periods):
    """The peak-to-peak over `periods` periods: the extremes of a grid, refined by a bounded
    scalar search on the dense output."""
    sol = run(g, y0, periods, dense=True)
    t = np.linspace(0.0, periods * T, 500 * periods + 1)
    x = sol.sol(t)[0]
    dt = t[1] - t[0]
    ext = []
    for sgn, i in ((1, int(np.argmax(x))), (-1, int(np.argmin(x)))):
        r = minimize_scalar(lambda s: -sgn * sol.sol(s)[0], bounds=(t[i] - dt, t[i] + dt),
                            method="bounded", options={"xatol": 1e-12})
        ext.append(sol.sol(r.x)[0])
    return ext[0] - ext[1]


def main():
    jounce = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        model = os.path.join(tmp, "duffing.ini")
        with open(model, "w") as f:
            f.write(MODEL)
        out = os.path.join(tmp, "p2.csv")
        p = subprocess.run([jounce, "frc", "--model", model, "--force", "mass=a,amplitude=0.2",
                            "--freq", str(W / (2 * np.pi)), "--amp", "0.2:0.4", "--period", "2",
                            "--start", "pd", "--out", out], check=True, stdout=subprocess.PIPE,
                           text=True)
        print(p.stdout, end="")
        rows = list(csv.DictReader(open(out)))
    g_pd_jounce = float(rows[0]["forcing_amplitude"])

    # 1. the period doubling, independently: the well's orbit from a long run at g = 0.25
    y = run(0.25, [0.0, 0.0], 300).y[:, -1]
    y, _ = orbit(0.25, y)
    cache = {0.25: y}

    def mu_plus_one(g):
        near = min(cache, key=lambda k: abs(k - g))
        yo, J = orbit(g, cache[near])
        cache[g] = yo
        ev = np.linalg.eigvals(J)
        real = ev[np.abs(ev.imag) < 1e-12].real
        return (real.min() + 1.0) if len(real) else 1.0

    g_pd = brentq(mu_plus_one, 0.25, 0.275, xtol=1e-13)
    err_pd = abs(g_pd_jounce / g_pd - 1)
    print("period doubling: jounce g = %.10f, SciPy g = %.10f (%.2e)" % (g_pd_jounce, g_pd, err_pd))
    ok = err_pd < 1e-6

    # 2. the period-2 branch is the period-2 attractor
    stable = [r for r in rows if r["stable"] == "1"]
    checked = 0
    for r in stable[1::2]:
        g = float(r["forcing_amplitude"])
        y2 = np.array([float(r["y0_a"]), float(r["y0_a_dot"])])
        end = run(g, y2 * (1 + 1e-3), 250).y[:, -1]
        one, two = period_map(g, end), run(g, end, 2).y[:, -1]
        back = np.max(np.abs(end - y2)) / np.max(np.abs(y2))
        closes = np.max(np.abs(two - end))
        split = np.max(np.abs(one - end))
        a = ptp(g, y2, 2)
        e = abs(a / float(r["amplitude"]) - 1)
        print("g = %.6f: back on the orbit %.1e, x(t + 2T) - x(t) %.1e, x(t + T) - x(t) %.3f, "
              "peak-to-peak %.9f against jounce %.9f (%.1e)"
              % (g, back, closes, split, a, float(r["amplitude"]), e))
        ok = ok and back < 1e-6 and closes < 1e-7 and split > 1e-2 and e < 1e-6
        checked += 1
    end = run(0.25, [0.0, 0.0], 250).y[:, -1]
    split = np.max(np.abs(period_map(0.25, end) - end))
    print("g = 0.25 (before the doubling): x(t + T) - x(t) %.1e after 250 periods" % split)
    ok = ok and checked >= 2 and split < 1e-7
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
