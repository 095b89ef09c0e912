#!/usr/bin/python3
"""Measurements behind docs/validation.md, taken from the CSV files `jounce compare --out` writes.

Documentation tool only: jounce never runs it, and the tests do not depend on it. For each
case it prints
  - the local period of chosen coordinates (x1, ...) from successive maxima, each refined by a
    parabola through the three grid points around it, for the nonlinear run and its linearised
    twin;
  - how the motion shares out over the linear normal modes of the full car: the state is
    projected on the undamped, mass-normalised modes of the linearised car (computed here from
    the paper's Table 1 values (docs/conventions.md), not read from jounce), each mode gets the energy
    (eta'^2 + w^2 eta^2) / 2, and the share of the four high-frequency (wheel-hop) modes is
    averaged over time windows.
The modal share uses the linear springs for the nonlinear run too, so it describes the shape
of the motion (body-like or wheel-like), not the nonlinear energy.

Usage: validation_measure.py NAME=FILE.csv[:var,var...] ...
  e.g. validation_measure.py heave=/tmp/heave.csv:x1,alpha pitch=/tmp/pitch.csv:x1,x3
Needs NumPy.
"""
import sys

import numpy as np

# Table 1 of the paper, as in docs/conventions.md (linear terms of the springs)
M, IP, IR = 2369.0, 4108.0, 938.0
M1, M2, CT = 77.0, 108.5, 258000.0
L1, L2, D1, D2 = 1.459, 1.486, 0.868, 0.837
K_SPRING = [55000.0, 55000.0, 60000.0, 60000.0]  # front 1, 2; rear 3, 4
C_DAMP = [700.0, 700.0, 900.0, 900.0]
H = np.array([[1, -L1, D1], [1, -L1, -D1], [1, L2, D2], [1, L2, -D2]])
NAMES = ["z", "alpha", "beta", "x1", "x2", "x3", "x4"]


def matrices():
    B = np.hstack([H, -np.eye(4)])  # U = H q - x
    Mm = np.diag([M, IP, IR, M1, M1, M2, M2])
    K = B.T @ np.diag(K_SPRING) @ B
    K[3:, 3:] += CT * np.eye(4)
    C = B.T @ np.diag(C_DAMP) @ B
    return Mm, K, C


def linear_modes():
    """Undamped modes (w, mass-normalised Phi) by increasing w; damped |lambda| and Im."""
    Mm, K, C = matrices()
    Lc = np.linalg.cholesky(Mm)
    Li = np.linalg.inv(Lc)
    w2, V = np.linalg.eigh(Li @ K @ Li.T)
    Phi = Li.T @ V  # Phi^T M Phi = I
    A = np.block([[np.zeros((7, 7)), np.eye(7)],
                  [-np.linalg.solve(Mm, K), -np.linalg.solve(Mm, C)]])
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))]
    return np.sqrt(w2), Phi, lam


def load(path):
    with open(path) as fh:
        head = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return {h: data[:, i] for i, h in enumerate(head)}


def maxima(t, x):
    """Times and values of the local maxima of x, refined by a parabola through three grid
    points."""
    i = np.where((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]))[0] + 1
    ts, xs = [], []
    for k in i:
        a, b, c = x[k - 1], x[k], x[k + 1]
        den = a - 2 * b + c
        s = 0.5 * (a - c) / den if den != 0 else 0.0
        ts.append(t[k] + s * (t[k + 1] - t[k]))
        xs.append(b - 0.25 * (a - c) * s)
    return np.array(ts), np.array(xs)


def hop_share(d, suffix, w, Phi, hop):
    Mm, _, _ = matrices()
    x = np.stack([d[n + suffix] for n in NAMES])
    v = np.stack([d[n + "_dot" + suffix] for n in NAMES])
    eta, etad = Phi.T @ Mm @ x, Phi.T @ Mm @ v
    E = 0.5 * (etad ** 2 + (w[:, None] * eta) ** 2)
    return E[hop].sum(axis=0) / E.sum(axis=0)


def report(name, path, variables, w, Phi, lam, hop):
    d = load(path)
    t = d["t"]
    print(f"== {name}: {path}")
    for var in variables:
        for suffix, label in (("", "nonlinear "), ("_lin", "linearised")):
            p, val = maxima(t, d[var + suffix])
            T = np.diff(p)
            scale, unit = (180 / np.pi, "deg") if var in ("alpha", "beta") else (1e3, "mm")
            mid = 0.5 * (p[1:] + p[:-1])
            early, late = T[mid < 0.5], T[mid > 1.5]
            print(f"  {var:5s} {label}: maxima at " + " ".join(f"{x:.3f}" for x in p))
            print(f"  {'':5s} {'':10s}  values ({unit}) " + " ".join(f"{x * scale:.3g}" for x in val))
            print(f"  {'':5s} {'':10s}  periods " + " ".join(f"{x:.3f}" for x in T))
            if len(early):
                print(f"  {'':5s} {'':10s}  t < 0.5 s: mean period {early.mean():.4f} s "
                      f"({1 / early.mean():.2f} Hz), {len(early)} periods")
            if len(late):
                print(f"  {'':5s} {'':10s}  t > 1.5 s: mean period {late.mean():.4f} s "
                      f"({1 / late.mean():.2f} Hz), {len(late)} periods, "
                      f"first {late[0]:.4f} last {late[-1]:.4f}")
    windows = [(0, 0.0), (0.0, 0.25), (0.25, 0.5), (0.5, 1.0), (1.0, 2.0), (2.0, 5.0)]
    for suffix, label in (("", "nonlinear "), ("_lin", "linearised")):
        s = hop_share(d, suffix, w, Phi, hop)
        parts = []
        for a, b in windows:
            sel = (t == 0) if b == 0 else (t >= a) & (t < b + 1e-12)
            parts.append(("t=0" if b == 0 else f"[{a:g},{b:g}]") + f" {s[sel].mean():.3g}")
        after = t[np.where(s > 0.01)[0][-1] + 1] if (s > 0.01).any() else 0.0
        print(f"  wheel-hop share {label}: " + ", ".join(parts)
              + f"; below 1% from t = {after:.3f} s")


def main():
    w, Phi, lam = linear_modes()
    Mm, _, _ = matrices()
    body_ke = np.array([(Phi[:3, j] ** 2 * np.diag(Mm)[:3]).sum() for j in range(7)])
    hop = body_ke < 0.5  # modes whose kinetic energy sits mostly in the wheels
    print("linear undamped modes of the full car (Table 1 values, springs' linear terms):")
    for j in range(7):
        main_dof = NAMES[int(np.argmax(np.abs(Phi[:, j]) * np.sqrt(np.diag(Mm))))]
        print(f"  mode {j + 1}: {w[j] / (2 * np.pi):7.3f} Hz undamped, damped |lambda| "
              f"{abs(lam[j]) / (2 * np.pi):7.3f} Hz, Im {lam[j].imag / (2 * np.pi):7.3f} Hz "
              f"(period {2 * np.pi / lam[j].imag:.4f} s), decay time {-1 / lam[j].real:.3f} s, body share of kinetic energy "
              f"{body_ke[j]:.3f}, largest {main_dof}{'  [wheel hop]' if hop[j] else ''}")
    for arg in sys.argv[1:]:
        name, rest = arg.split("=", 1)
        path, _, vs = rest.partition(":")
        report(name, path, vs.split(",") if vs else ["x1"], w, Phi, lam, hop)
    return 0


if __name__ == "__main__":
    sys.exit(main())
