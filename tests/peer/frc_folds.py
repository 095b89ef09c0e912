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
2. jounce simulate over a linear chirp up (1.8 -> 3 Hz) and down (3 -> 1.8 Hz) at two rates:
   the jump (the largest change of the body's peak-to-peak between 1 s windows) must lie
   beyond the fold it belongs to -- a slow passage through a saddle-node jumps late -- within
   2 % of it, and closer to it at the slower rate (600 s and 2400 s sweeps).
Usage: frc_folds.py PATH/TO/jounce
"""
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.optimize import brentq

M, m, KT, K1, K3, C, A = 592.25, 108.5, 258000.0, 55000.0, 5.5e6, 2000.0, 0.05

MODEL = """[model]
type = quarter-car
[body]
mass = 592.25
[wheel]
mass = 108.5
[tyre]
stiffness = 258000
[spring]
law = cubic
k1 = 55000
k3 = 5.5e6
[damper]
law = linear
c = 2000
"""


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


def sweep_jump(jounce, model, f0, f1, dur, tmp):
    out = os.path.join(tmp, "sweep.csv")
    subprocess.run([jounce, "simulate", "--model", model, "--road",
                    "chirp:amplitude=50mm,f0=%g,f1=%g,duration=%g" % (f0, f1, dur),
                    "--t-end", str(dur), "--dt-out", "0.01", "--rtol", "1e-8", "--atol", "1e-10",
                    "--max-steps", "1e9", "--max-rows", "1e9", "--out", out],
                   check=True, stdout=subprocess.DEVNULL)
    d = np.genfromtxt(out, delimiter=",", names=True)
    t, x = d["t"], d["x1"]
    edges = np.arange(0.0, dur + 1.0, 1.0)
    idx = np.searchsorted(t, edges)
    env = np.array([x[a:b].max() - x[a:b].min() for a, b in zip(idx[:-1], idx[1:])])
    fr = f0 + (f1 - f0) * 0.5 * (edges[:-1] + edges[1:]) / dur
    j = int(np.argmax(np.abs(np.diff(env))))
    return 0.5 * (fr[j] + fr[j + 1])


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
        subprocess.run([jounce, "frc", "--model", model, "--road", "sine:amplitude=50mm",
                        "--freq", "1.5:3.5", "--json", js], check=True)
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
        jumps = {}
        for dur in (600.0, 2400.0):
            jumps[dur] = (sweep_jump(jounce, model, 1.8, 3.0, dur, tmp),
                          sweep_jump(jounce, model, 3.0, 1.8, dur, tmp))
            print("sweep %5.0f s: up-sweep jumps at %.4f Hz (upper fold %.4f), down-sweep at "
                  "%.4f Hz (lower fold %.4f)" % (dur, jumps[dur][0], hi, jumps[dur][1], lo))
        up, down = jumps[2400.0]
        ok = hi < up < 1.02 * hi and 0.98 * lo < down < lo
        ok = ok and up < jumps[600.0][0] and down > jumps[600.0][1]
        if not ok:
            sys.exit("FAIL: the sweeps' jumps do not sit just beyond the folds, closer when slower")


main()
