#!/usr/bin/python3
"""Fold frequencies of jounce frc against an independent harmonic balance, and the jumps of
slow time-integration sweeps against them.

The quarter car with the cubic spring (55000 U + 5.5e6 U^3) and a linear 2000 N s/m damper on
a 50 mm sine road (body 592.25 kg, wheel 108.5 kg, tyre 258000 N/m), written out here:
  M x1'' + c (x1' - x2') + k1 U + k3 U^3 = 0,
  m x2'' - c (x1' - x2') - k1 U - k3 U^3 + kt (x2 - A sin w t) = 0,   U = x1 - x2.
1. Harmonic balance (this script): H harmonics (0 .. H, cosine and sine) of both coordinates,
   the cubic term by alternating frequency-time on 8 H points, followed in w by
   pseudo-arclength (Newton with the exact Jacobian); each fold is where the
   tangent's w component changes sign, refined by Brent's method along the arclength. H = 25
   and H = 35 must agree to 1e-6 (the truncation is converged), and jounce's two fold
   frequencies must match to 1e-3 (relative).
2. jounce simulate over linear chirps through each fold at four rates (0.5 to 4 mHz/s, 0.35 Hz
   each), started on the periodic orbit of jounce's curve 0.15 Hz before the fold on the branch
   that ends there (the resonant one for the up-sweep, the low one for the down-sweep): the
   jump (where the body's peak-to-peak per half period crosses halfway from where it started
   to where it ends) must lie beyond the fold -- a slow passage through a saddle-node jumps
   late -- and the overshoot must shrink with the rate as the slow-passage scaling says,
   overshoot ~ rate^(2/3): the log-log slope within 0.15 of 2/3 (linear in the rate, or no
   convergence, are 1 and 0), for both folds, so the jumps
   converge onto the folds.
Usage: frc_folds.py PATH/TO/jounce
"""
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.optimize import brentq

import quarter_cubic
from quarter_cubic import K1, K3, KT, M, m

C, A = 2000.0, 0.05
MODEL = quarter_cubic.LINEAR


class HB:
    def __init__(self, H):
        self.H, self.nt = H, 8 * H
        tau = 2 * np.pi * np.arange(self.nt) / self.nt
        k = np.arange(1, H + 1)
        self.E = np.hstack([np.ones((self.nt, 1)), np.cos(np.outer(tau, k)), np.sin(np.outer(tau, k))])
        self.P = np.linalg.pinv(self.E)
        # d/dtau on [a0, a1..aH, b1..bH]: a_k -> k b_k (sine), b_k -> -k a_k (cosine)
        n = 2 * H + 1
        D = np.zeros((n, n))
        for j in range(1, H + 1):
            D[H + j, j] = -j  # cos -> -j sin
            D[j, H + j] = j   # sin -> j cos
        self.D = D
        self.road = np.sin(tau)
        self.n = n

    def residual(self, z, w):
        n = self.n
        c1, c2 = z[:n] * A, z[n:2 * n] * A
        x1, x2 = self.E @ c1, self.E @ c2
        v1, v2 = w * (self.E @ (self.D @ c1)), w * (self.E @ (self.D @ c2))
        a1, a2 = w * w * (self.E @ (self.D @ self.D @ c1)), w * w * (self.E @ (self.D @ self.D @ c2))
        U, V = x1 - x2, v1 - v2
        F = K1 * U + K3 * U**3 + C * V
        r1 = M * a1 + F
        r2 = m * a2 - F + KT * (x2 - A * self.road)
        return np.concatenate([self.P @ r1, self.P @ r2]) / (KT * A)

    def jac(self, u):
        """The residual and its exact Jacobian in (z, w): the cubic term's derivative is
        3 k3 U^2 at the time points, projected like the residual."""
        n, E, D = self.n, self.E, self.D
        z, w = u[:-1], u[-1]
        c1, c2 = z[:n] * A, z[n:2 * n] * A
        U = E @ (c1 - c2)
        ED, ED2 = E @ D, E @ D @ D
        Fc = (K1 + 3 * K3 * U**2)[:, None] * E + C * w * ED
        J = np.zeros((2 * n, 2 * n + 1))
        J[:n, :n] = self.P @ (M * w * w * ED2 + Fc)
        J[:n, n:2 * n] = -self.P @ Fc
        J[n:, :n] = -self.P @ Fc
        J[n:, n:2 * n] = self.P @ (m * w * w * ED2 + Fc + KT * E)
        J[:, :2 * n] *= A / (KT * A)
        dV = ED @ (c1 - c2)
        J[:n, -1] = self.P @ (2 * M * w * (ED2 @ c1) + C * dV) / (KT * A)
        J[n:, -1] = self.P @ (2 * m * w * (ED2 @ c2) - C * dV) / (KT * A)
        return self.residual(z, w), J


def tangent(hb, u, old):
    _, J = hb.jac(u)
    Mx = np.vstack([J, old])
    t = np.linalg.solve(Mx, np.concatenate([np.zeros(len(u) - 1), [1.0]]))
    t /= np.linalg.norm(t)
    return t if t @ old > 0 else -t


def correct(hb, up, t):
    u = up.copy()
    for _ in range(30):
        r, J = hb.jac(u)
        Mx = np.vstack([J, t])
        rhs = -np.concatenate([r, [t @ (u - up)]])
        du = np.linalg.solve(Mx, rhs)
        u += du
        if np.max(np.abs(du)) < 1e-12:
            return u
    raise RuntimeError("harmonic balance: no convergence")


def folds(H, f_start=1.5, f_end=3.5):
    hb = HB(H)
    n = hb.n
    u = np.zeros(2 * n + 1)
    u[-1] = 2 * np.pi * f_start
    # Newton at fixed w from rest
    for _ in range(50):
        r, J = hb.jac(u)
        du = np.linalg.lstsq(J[:, :-1], -r, rcond=None)[0]
        u[:-1] += du
        if np.max(np.abs(du)) < 1e-13:
            break
    t = np.zeros(len(u))
    t[-1] = 1.0
    t = tangent(hb, u, t)
    h, found = 0.05, []
    while u[-1] < 2 * np.pi * f_end:
        try:
            un = correct(hb, u + h * t, t)
        except (RuntimeError, np.linalg.LinAlgError):
            h *= 0.5
            continue
        tn = tangent(hb, un, t)
        if tn @ t < 0.99 and h > 1e-4:
            h *= 0.5
            continue
        if tn[-1] * t[-1] < 0:  # a fold between u and un: refine along the arclength
            u0, t0 = u.copy(), t.copy()

            def wdot(s):
                return tangent(hb, correct(hb, u0 + s * t0, t0), t0)[-1]

            s = brentq(wdot, 0.0, h, xtol=1e-12)
            found.append(correct(hb, u0 + s * t0, t0)[-1] / (2 * np.pi))
        u, t = un, tn
        h = min(0.2, h * 1.3)
    return found


RATES = (0.0005, 0.001, 0.002, 0.004)  # Hz/s
WINDOW = 0.35  # Hz swept, starting on the branch that ends at the fold


def start_orbit(rows, f, upper):
    """The orbit of jounce's curve nearest to f on the upper (resonant) or lower stable branch:
    its frequency and state at t = 0."""
    cand = [r for r in rows if r["stable"] == "1" and abs(float(r["frequency_hz"]) - f) < 0.02]
    pick = (max if upper else min)(cand, key=lambda r: float(r["amplitude"]))
    return float(pick["frequency_hz"]), {k[3:]: float(v) for k, v in pick.items()
                                          if k.startswith("y0_")}


def sweep_jump(jounce, model, f0, f1, y0, rate, tmp):
    """The frequency at which a chirp from the periodic orbit y0 at f0 (on the branch that ends
    at `fold`) jumps: the body's peak-to-peak per half period (between consecutive extremes)
    crosses halfway between where it started and where it ends."""
    dur = abs(f1 - f0) / rate
    out = os.path.join(tmp, "sweep.csv")
    ic = sum((["--ic", "%s=%.17g" % kv] for kv in y0.items()), [])
    subprocess.run([jounce, "simulate", "--model", model, "--road",
                    "chirp:amplitude=50mm,f0=%.17g,f1=%.17g,duration=%.17g" % (f0, f1, dur),
                    "--t-end", str(dur), "--dt-out", "0.01", "--rtol", "1e-9", "--atol", "1e-11",
                    "--max-steps", "1e9", "--max-rows", "1e9", "--out", out] + ic,
                   check=True, stdout=subprocess.DEVNULL)
    d = np.genfromtxt(out, delimiter=",", names=True)
    t, x = d["t"], d["x1"]
    k = np.where((x[1:-1] - x[:-2]) * (x[2:] - x[1:-1]) < 0)[0] + 1  # the extremes
    env, te = np.abs(np.diff(x[k])), 0.5 * (t[k][1:] + t[k][:-1])
    level = 0.5 * (np.median(env[:20]) + np.median(env[-20:]))
    big = env > level if env[0] > level else env < level
    j = int(np.argmin(big))  # the first half period on the other side
    tj = te[j - 1] + (level - env[j - 1]) / (env[j] - env[j - 1]) * (te[j] - te[j - 1])
    return f0 + (f1 - f0) * tj / dur


def overshoots(jounce, model, rows, lo, hi, tmp):
    """For every sweep rate: how far beyond the upper fold an up-sweep (from the resonant
    branch) jumps down, and how far below the lower fold a down-sweep (from the low branch)
    jumps up."""
    fu, yu = start_orbit(rows, hi - 0.15, True)
    fd, yd = start_orbit(rows, lo + 0.15, False)
    res = []
    for rate in RATES:
        up = sweep_jump(jounce, model, fu, fu + WINDOW, yu, rate, tmp)
        down = sweep_jump(jounce, model, fd, fd - WINDOW, yd, rate, tmp)
        res.append((rate, up - hi, lo - down))
        print("sweep %.4f Hz/s: up-sweep jumps at %.5f Hz (upper fold %.5f, %+.5f), down-sweep "
              "at %.5f Hz (lower fold %.5f, %+.5f)" % (rate, up, hi, up - hi, down, lo, lo - down))
    return res


def main():
    jounce = sys.argv[1]
    hb25, hb35 = sorted(folds(25)), sorted(folds(35))
    print("harmonic balance folds, H = 25:", ["%.9f" % f for f in hb25])
    print("harmonic balance folds, H = 35:", ["%.9f" % f for f in hb35])
    if len(hb25) != 2 or len(hb35) != 2:
        sys.exit("FAIL: harmonic balance should find two folds")
    conv = max(abs(a - b) / b for a, b in zip(hb25, hb35))
    print("truncation: H = 25 against 35 differ by %.2e" % conv)
    if conv > 1e-6:
        sys.exit("FAIL: the harmonic balance is not converged in H")
    with tempfile.TemporaryDirectory() as tmp:
        model = os.path.join(tmp, "cubic_linear.ini")
        with open(model, "w") as fh:
            fh.write(MODEL)
        js = os.path.join(tmp, "frc.json")
        out_csv = os.path.join(tmp, "frc.csv")
        subprocess.run([jounce, "frc", "--model", model, "--road", "sine:amplitude=50mm",
                        "--freq", "1.5:3.5", "--json", js, "--out", out_csv], check=True)
        import json
        bif = json.load(open(js))["bifurcations"]
        jf = sorted(b["frequency_hz"] for b in bif if b["kind"] == "fold")
        print("jounce folds:", ["%.9f" % f for f in jf])
        if len(jf) != 2:
            sys.exit("FAIL: jounce should find two folds")
        err = max(abs(a - b) / b for a, b in zip(jf, hb35))
        print("folds: jounce against harmonic balance, worst relative difference %.2e" % err)
        if err > 1e-3:
            sys.exit("FAIL: fold frequencies differ by more than 1e-3")
        lo, hi = hb35
        rows = list(csv.DictReader(open(out_csv)))
        res = overshoots(jounce, model, rows, lo, hi, tmp)
    # slow passage through a saddle-node: the jump lags the fold by C rate^(2/3)
    ok = True
    for col, name in ((1, "up-sweep beyond the upper fold"), (2, "down-sweep below the lower fold")):
        d = np.array([r[col] for r in res])
        if not np.all(d > 0):
            print("FAIL: a %s did not jump beyond the fold" % name)
            ok = False
            continue
        p = np.polyfit(np.log([r[0] for r in res]), np.log(d), 1)[0]
        print("%s: overshoot ~ rate^%.3f (slow passage: 2/3)" % (name, p))
        ok = ok and abs(p - 2.0 / 3.0) < 0.15 and np.all(np.diff(d) > 0)
    if not ok:
        sys.exit("FAIL: the sweeps' overshoots do not shrink as rate^(2/3) onto the folds")

main()
