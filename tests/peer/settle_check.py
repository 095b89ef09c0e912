#!/usr/bin/python3
"""Independent time-to-settle for `jounce settle` (docs/settle.md, design notes).

Only the NNM series coefficients come from jounce (`jounce nnm --all-branches --json`, they are
data); everything else is done here from the paper and the design notes: the equations of
motion (eq. 4.1 for the quarter car, eqs. 2.1-2.3 for the full car, the preset parameters of
the design notes), the start rule on the manifold, the integration (SciPy solve_ivp, DOP853 at
rtol 1e-12, every damper switch a terminal event), the deviation delta of the design notes
evaluated from the coefficients, and the time-to-settle (last crossing of tol on a 1e-4 s grid
of the dense output, refined by Brent's method).

Usage:
  settle_check.py JOUNCE --model M --nnm J --amp A [--order K] [--tol T] [--t-end T]
                  [--branch B | --all-consistent] [--tau-tol S]
Exits 1 when the self-consistent branches, the switch sequence, a switch time (1e-7 s), delta
just after or before a switch (1e-6) or a time-to-settle (S, default 1e-3 s; null must match
null) disagree, and prints the values side by side.
"""
import argparse
import json
import math
import subprocess
import sys

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

# ---- the models, from the design notes' parameter tables -------------------------------------


def quarter(c3_spring, c1, c3):
    M, m, ct, k1 = 592.25, 108.5, 258000.0, 55000.0
    names = ["x1", "x2"]

    def spring(U):
        return k1 * U + c3_spring * U**3

    def damper(V, rebound):
        return c1[rebound] * V + c3[rebound] * V**3

    def rel(y):  # V per damper (one), U per damper
        return np.array([y[2] - y[3]]), np.array([y[0] - y[1]])

    def flow(y, branch):
        U, V = y[0] - y[1], y[2] - y[3]
        F = spring(U) + damper(V, branch & 1)
        return np.array([y[2], y[3], -F / M, (F - ct * y[1]) / m])

    return names, 1, rel, flow


def full(c1f, c3f, c1r, c3r):
    Mb, Ia, Ib = 2369.0, 4108.0, 938.0  # pitch inertia on alpha, roll on beta (design notes)
    m1, m2, ct = 77.0, 108.5, 258000.0
    l1, l2, d1, d2 = 1.459, 1.486, 0.868, 0.837
    H = np.array([[1, -l1, d1], [1, -l1, -d1], [1, l2, d2], [1, l2, -d2]])  # eq. (2.1)
    ks = [(55000.0, 1.0e6, 0.0, 1.0e10), (60000.0, 1.2e6, 0.0, 1.2e10)]  # front, rear
    cs = [(c1f, c3f), (c1r, c3r)]
    ms = np.array([m1, m1, m2, m2])
    names = ["z", "alpha", "beta", "x1", "x2", "x3", "x4"]

    def rel(y):
        q, x, qd, xd = y[0:3], y[3:7], y[7:10], y[10:14]
        return H @ qd - xd, H @ q - x

    def flow(y, branch):
        q, x, qd, xd = y[0:3], y[3:7], y[7:10], y[10:14]
        U, V = H @ q - x, H @ qd - xd
        F = np.empty(4)
        for i in range(4):
            a = 0 if i < 2 else 1
            k1, k3, k5, k7 = ks[a]
            reb = (branch >> i) & 1
            c1, c3 = cs[a][0][reb], cs[a][1][reb]
            F[i] = k1 * U[i] + k3 * U[i]**3 + k5 * U[i]**5 + k7 * U[i]**7 + c1 * V[i] + c3 * V[i]**3
        qdd = -(H.T @ F) / np.array([Mb, Ia, Ib])  # eq. (2.3)
        xdd = (F - ct * x) / ms
        return np.concatenate([qd, xd, qdd, xdd])

    return names, 4, rel, flow


MODELS = {
    "quarter-car-pwl": lambda: quarter(0.0, (1000.0, 3000.0), (0.0, 0.0)),
    "quarter-car-pwc": lambda: quarter(5.5e6, (1000.0, 3000.0), (4000.0, 12000.0)),
    "full-car-pwl": lambda: full((700.0, 2100.0), (0.0, 0.0), (900.0, 2700.0), (0.0, 0.0)),
    "full-car-pwc": lambda: full((700.0, 2100.0), (2800.0, 8400.0), (900.0, 2700.0), (3600.0, 10800.0)),
}

# ---- the manifolds, from the coefficients -----------------------------------------------------


class Manifold:
    def __init__(self, entry, names):
        self.n = len(names)
        self.k = names.index(entry["master"])
        self.w = 2 * math.pi * entry["frequency_hz"]  # |lambda| of the NNM in this branch
        self.slaves = []
        for s in entry["slaves"]:
            X = np.array(s["X"], dtype=float).reshape(-1, 3)
            Y = np.array(s["Y"], dtype=float).reshape(-1, 3)
            self.slaves.append((names.index(s["name"]), X, Y))

    @staticmethod
    def series(T, u, v):
        return sum(c * u**p * v**q for p, q, c in T) if len(T) else 0.0 * u

    def point(self, u, v):
        y = np.zeros(2 * self.n)
        y[self.k], y[self.n + self.k] = u, v
        for i, X, Y in self.slaves:
            y[i], y[self.n + i] = self.series(X, u, v), self.series(Y, u, v)
        return y

    def delta(self, Y):
        """delta of the design notes for states Y (2n x m)."""
        n, w = self.n, self.w
        u, v = Y[self.k], Y[n + self.k]
        rr = np.zeros(Y.shape[1])
        for i, X, Yc in self.slaves:
            rr += (Y[i] - self.series(X, u, v))**2 + ((Y[n + i] - self.series(Yc, u, v)) / w)**2
        ss = np.sum(Y[:n]**2, axis=0) + np.sum((Y[n:] / w)**2, axis=0)
        return np.sqrt(rr / ss)


# ---- the independent run ---------------------------------------------------------------------


def branch_of(y, rel, flow, nd, prev, eps=1e-10):
    """The start rule: each damper in the branch of sign(V); where |V| is at rounding level (it
    crosses now), the sign of V' (the flow's, which does not depend on that damper's branch at
    V = 0)."""
    V, _ = rel(y)
    acc = flow(y, prev)
    n = len(y) // 2
    Vd, _ = rel(np.concatenate([np.zeros(n), acc[n:]]))  # V' = B x''
    b = 0
    for j in range(nd):
        s = V[j] if abs(V[j]) > eps else Vd[j]
        if s >= 0:
            b |= 1 << j
    return b


def run(model, man, b0, y0, t_end, tol):
    names, nd, rel, flow = model
    t, y, b = 0.0, y0.copy(), b0
    segs = []
    while t < t_end:
        evs = []
        for j in range(nd):
            def g(tt, yy, j=j):
                return rel(yy)[0][j]
            g.terminal = True
            g.direction = -1 if (b >> j) & 1 else 1
            evs.append(g)
        sol = solve_ivp(lambda tt, yy, b=b: flow(yy, b), (t, t_end), y, method="DOP853",
                        rtol=1e-12, atol=1e-14, events=evs, dense_output=True)
        if sol.status < 0:
            sys.exit("solve_ivp failed: " + sol.message)
        hit = [(te[0], j) for j, te in enumerate(sol.t_events) if len(te)]
        t_next = min(hit)[0] if hit else t_end
        y_next = sol.sol(t_next) if not hit else sol.y_events[min(hit)[1]][0]
        segs.append(measure(man[b], sol.sol, t, t_next, y, y_next, tol, b, bool(hit)))
        if not hit:
            break
        nb = branch_of(y_next, rel, flow, nd, b)
        segs[-1]["to_next"] = nb
        t, y, b = t_next, y_next, nb
    return segs


def measure(mf, dense, ts, tn, ys, yn, tol, b, is_switch):
    m = max(int(math.ceil((tn - ts) / 1e-4)), 50)
    tt = np.linspace(ts, tn, m + 1)
    Y = dense(tt)
    Y[:, 0], Y[:, -1] = ys, yn
    d = mf.delta(Y)
    above = d > tol
    if above[-1]:
        tau = None
    elif not above.any():
        tau = 0.0
    else:
        i = int(np.nonzero(above)[0][-1])
        f = lambda t: mf.delta(dense(np.array([t]))).item() - tol
        tau = brentq(f, tt[i], tt[i + 1], xtol=1e-14) - ts
    return {"t": ts, "branch": b, "delta_after": d[0], "tau": tau, "t_next": tn,
            "delta_before_next": d[-1], "switch": is_switch}


# ---- the comparison ---------------------------------------------------------------------------


def jounce_json(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("%s failed (%d): %s" % (" ".join(cmd), p.returncode, p.stderr))
    return p.stdout, p.stderr


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("jounce")
    ap.add_argument("--model", required=True)
    ap.add_argument("--nnm", type=int, required=True)
    ap.add_argument("--amp", type=float, required=True)
    ap.add_argument("--order", type=int, default=7)
    ap.add_argument("--tol", type=float, default=1e-3)
    ap.add_argument("--t-end", type=float)
    ap.add_argument("--branch", type=int)
    ap.add_argument("--all-consistent", action="store_true")
    ap.add_argument("--tau-tol", type=float, default=1e-3)
    a = ap.parse_args()
    model = MODELS[a.model]()
    names = model[0]
    out, _ = jounce_json([a.jounce, "nnm", "--model", a.model, "--nnm", str(a.nnm), "--order",
                          str(a.order), "--all-branches", "--json", "-"])
    table = json.loads(out)
    man = {e["branch"]: Manifold(e, names) for e in table["nnms"] if "error" not in e}
    # the start rule on the manifold, independently
    mine = []
    for b in sorted(man):
        y = man[b].point(a.amp, 0.0)
        if branch_of(y, model[2], model[3], model[1], b) == b:
            mine.append(b)
    base = [a.jounce, "settle", "--model", a.model, "--nnm", str(a.nnm), "--amp", repr(a.amp),
            "--order", str(a.order), "--tol", repr(a.tol), "--json"]
    if a.t_end:
        base += ["--t-end", repr(a.t_end)]
    starts = [a.branch] if a.branch is not None else [None]
    if a.all_consistent:
        starts = mine
    bad = 0
    worst = {"t": 0.0, "delta": 0.0, "tau": 0.0}
    for sb in starts:
        out, err = jounce_json(base + (["--branch", str(sb)] if sb is not None else []))
        j = json.loads(out)
        if j["consistent_branches"] != mine:
            print("self-consistent branches: jounce %s, here %s" % (j["consistent_branches"], mine))
            bad += 1
        b0 = j["initial_branch"]
        y0 = man[b0].point(a.amp, 0.0)
        segs = run(model, man, b0, y0, j["t_end"], a.tol)
        js = [dict(j["start"], to=b0, delta_after=j["start"]["delta"])] + j["switches"]
        print("%s NNM %d at %g from branch %d: %d switches (jounce %d)%s" %
              (a.model, a.nnm, a.amp, b0, len(segs) - 1, len(js) - 1,
               "; jounce warns: series unreliable" if "warning" in j["series_check"] else ""))
        if len(segs) != len(js):
            print("  switch count differs")
            bad += 1
        print("  %-3s %-14s %-9s %-12s %-12s %-12s %-12s" % ("#", "t", "branches", "tau jounce",
                                                            "tau here", "d_after j", "d_after here"))
        for i, (p, q) in enumerate(zip(js, segs)):
            fmt = lambda x: "null" if x is None else "%.6f" % x
            print("  %-3d %-14.9f %-9s %-12s %-12s %-12.6g %-12.6g" %
                  (i, q["t"], "%s->%d" % ("" if i == 0 else p["from"], q["branch"]),
                   fmt(p["tau"]), fmt(q["tau"]), p["delta_after"], q["delta_after"]))
            dt = abs(p["t"] - q["t"])
            worst["t"] = max(worst["t"], dt)
            if dt > 1e-7 or p["to"] != q["branch"]:
                print("    switch differs: t %.12g vs %.12g, to %d vs %d" % (p["t"], q["t"], p["to"],
                                                                        q["branch"]))
                bad += 1
            dd = max(abs(p["delta_after"] - q["delta_after"]),
                     abs(p["delta_before_next"] - q["delta_before_next"]))
            worst["delta"] = max(worst["delta"], dd)
            if dd > 1e-6:
                print("    delta differs by %.3g" % dd)
                bad += 1
            if (p["tau"] is None) != (q["tau"] is None):
                print("    tau: one is null")
                bad += 1
            elif p["tau"] is not None:
                worst["tau"] = max(worst["tau"], abs(p["tau"] - q["tau"]))
                if abs(p["tau"] - q["tau"]) > a.tau_tol:
                    print("    tau differs by %.3g s" % abs(p["tau"] - q["tau"]))
                    bad += 1
    print("largest differences: switch time %.3g s, delta %.3g, tau %.3g s; %d failures" %
          (worst["t"], worst["delta"], worst["tau"], bad))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
