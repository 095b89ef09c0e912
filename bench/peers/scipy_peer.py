#!/usr/bin/python3
"""SciPy peer of the benchmark: the quarter cars and the piecewise-linear full car written by
hand (the paper's eq. 2.1-2.3 and 4.1-4.2, the design notes' parameter tables), integrated by
solve_ivp (RK45, DOP853, LSODA, Radau) with one terminal event per damper (V_i = 0, the
direction that leaves the current branch), a restart at each event, and simultaneous events
(the symmetric heave start switches dampers in pairs) handled by flipping every damper whose
V is zero at the event. The output grid comes from t_eval inside each segment.

Prints rows in jn_bench's CSV format with the error columns empty, and writes the grid and
the events of the last repeat beside them, so that `jn_bench score` scores the peer with the
same code as jounce. Run with Debian's /usr/bin/python3 (python3-scipy).

    scipy_peer.py --case fc-pwl-heave --method DOP853 --rtol 1e-4,1e-6 --ref DIR --out DIR
"""
import argparse
import math
import resource
import statistics
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

GRID = 1000
# A damper whose V is within this (m/s) of zero at an event crosses at the same instant.
SIMULTANEOUS_V = 1e-12


class QuarterCar:
    """x = [x1 body, x2 wheel]; suspension U = x1 - x2, tyre U = x2 (eq. 4.1-4.2)."""

    names = ["x1", "x2", "x1_dot", "x2_dot"]
    n_guards = 1

    def __init__(self, cubic):
        self.M, self.m, self.ct = 592.25, 108.5, 258000.0
        self.k1, self.k3 = 55000.0, (5.5e6 if cubic else 0.0)
        self.c1 = (1000.0, 3000.0)
        self.c3 = (4000.0, 12000.0) if cubic else (0.0, 0.0)

    def guards(self, y):
        return [y[2] - y[3]]

    def accel(self, y, branch):
        U, V = y[0] - y[1], y[2] - y[3]
        b = branch & 1
        F = self.k1 * U + self.k3 * U**3 + V * (self.c1[b] + self.c3[b] * V * V)
        return [-F / self.M, (F - self.ct * y[1]) / self.m]

    def rhs(self, t, y, branch):
        a = self.accel(y, branch)
        return [y[2], y[3], a[0], a[1]]

    def jac(self, t, y, branch):
        U, V = y[0] - y[1], y[2] - y[3]
        b = branch & 1
        k = self.k1 + 3 * self.k3 * U * U
        c = self.c1[b] + 3 * self.c3[b] * V * V
        M, m = self.M, self.m
        return np.array(
            [
                [0, 0, 1, 0],
                [0, 0, 0, 1],
                [-k / M, k / M, -c / M, c / M],
                [k / m, -(k + self.ct) / m, c / m, -c / m],
            ]
        )


class FullCar:
    """q = [z, alpha, beta], wheels x1..x4; corner i moves with H_i q (eq. 2.1), suspension
    U_i = H_i q - x_i with a 7th-degree spring and a piecewise-linear damper per axle, tyres
    U = x_i (eq. 2.2-2.3)."""

    names = ["z", "alpha", "beta", "x1", "x2", "x3", "x4"]
    names = names + [s + "_dot" for s in names]
    n_guards = 4

    def __init__(self):
        l1, l2, d1, d2 = 1.459, 1.486, 0.868, 0.837
        self.H = np.array([[1, -l1, d1], [1, -l1, -d1], [1, l2, d2], [1, l2, -d2]])
        self.Mq = np.array([2369.0, 4108.0, 938.0])
        self.mw = np.array([77.0, 77.0, 108.5, 108.5])
        self.ct = 258000.0
        self.k = np.array([[55000, 1.0e6, 0, 1.0e10]] * 2 + [[60000, 1.2e6, 0, 1.2e10]] * 2)
        self.c = np.array([[700.0, 2100.0]] * 2 + [[900.0, 2700.0]] * 2)
        # B maps x (7) to the four suspension deflections
        self.B = np.zeros((4, 7))
        self.B[:, :3] = self.H
        self.B[:, 3:] = -np.eye(4)
        self.minv = 1.0 / np.concatenate([self.Mq, self.mw])
        self.cb = {}

    def damping(self, branch):
        if branch not in self.cb:
            self.cb[branch] = np.array([self.c[i, (branch >> i) & 1] for i in range(4)])
        return self.cb[branch]

    def guards(self, y):
        return self.B @ y[7:]

    def accel(self, y, branch):
        x, v = y[:7], y[7:]
        U, V = self.B @ x, self.B @ v
        U2 = U * U
        k = self.k
        F = U * (k[:, 0] + U2 * (k[:, 1] + U2 * (k[:, 2] + U2 * k[:, 3]))) + self.damping(branch) * V
        f = -(self.B.T @ F)
        f[3:] -= self.ct * x[3:]
        return f * self.minv

    def rhs(self, t, y, branch):
        return np.concatenate([y[7:], self.accel(y, branch)])

    def jac(self, t, y, branch):
        U = self.B @ y[:7]
        U2 = U * U
        k = self.k
        kr = k[:, 0] + U2 * (3 * k[:, 1] + U2 * (5 * k[:, 2] + U2 * 7 * k[:, 3]))
        Kx = self.B.T @ (kr[:, None] * self.B)
        Kx[3:, 3:] += self.ct * np.eye(4)
        Cx = self.B.T @ (self.damping(branch)[:, None] * self.B)
        J = np.zeros((14, 14))
        J[:7, 7:] = np.eye(7)
        J[7:, :7] = -self.minv[:, None] * Kx
        J[7:, 7:] = -self.minv[:, None] * Cx
        return J


class FullCarNumba(FullCar):
    """The same car with the right-hand side and the guards compiled by numba (python3-numba,
    `scripts/setup-deps --bench`): plain loops over the four corners, no NumPy temporaries.
    Compiled once, before the timed runs (the warm-up run pays it)."""

    def __init__(self):
        super().__init__()
        import numba

        B, kk, cc, minv, ct = self.B.copy(), self.k.astype(float), self.c.copy(), self.minv, self.ct

        @numba.njit(cache=False)
        def rhs_nb(y, branch):
            out = np.empty(14)
            f = np.zeros(7)
            for j in range(7):
                out[j] = y[7 + j]
            for i in range(4):
                U = 0.0
                V = 0.0
                for j in range(7):
                    U += B[i, j] * y[j]
                    V += B[i, j] * y[7 + j]
                U2 = U * U
                F = U * (kk[i, 0] + U2 * (kk[i, 1] + U2 * (kk[i, 2] + U2 * kk[i, 3])))
                F += cc[i, (branch >> i) & 1] * V
                for j in range(7):
                    f[j] -= B[i, j] * F
            for j in range(3, 7):
                f[j] -= ct * y[j]
            for j in range(7):
                out[7 + j] = f[j] * minv[j]
            return out

        @numba.njit(cache=False)
        def guards_nb(y):
            g = np.empty(4)
            for i in range(4):
                V = 0.0
                for j in range(7):
                    V += B[i, j] * y[7 + j]
                g[i] = V
            return g

        self.rhs_nb, self.guards_nb = rhs_nb, guards_nb
        y = np.zeros(14)
        rhs_nb(y, 0), guards_nb(y)  # compile now

    def guards(self, y):
        return self.guards_nb(np.asarray(y, dtype=float))

    def rhs(self, t, y, branch):
        return self.rhs_nb(y, branch)


def model_for(case, numba=False):
    if numba:
        if case not in ("fc-pwl-heave", "fc-pwl-roll"):
            raise SystemExit(f"scipy_peer: no numba model for case {case}")
        return FullCarNumba(), 5.0
    if case == "qc-pwl":
        return QuarterCar(False), 5.0
    if case == "qc-pwc":
        return QuarterCar(True), 5.0
    if case in ("fc-pwl-heave", "fc-pwl-roll"):
        return FullCar(), 5.0
    raise SystemExit(f"scipy_peer: no SciPy model for case {case}")


def start_branch(model, y0):
    """Each damper in the branch of sign(V), where V = 0 of sign(V') (rebound at 0)."""
    y0 = np.asarray(y0, dtype=float)
    g = model.guards(y0)
    a = np.asarray(model.accel(y0, 0))
    n = len(y0) // 2
    y1 = np.concatenate([np.zeros(n), a])  # the rate of V is V evaluated on the accelerations
    r = model.guards(y1)
    b = 0
    for i in range(model.n_guards):
        if g[i] > 0 or (g[i] == 0 and r[i] >= 0):
            b |= 1 << i
    return b


def make_events(model, branch):
    evs = []
    for i in range(model.n_guards):

        def ev(t, y, i=i):
            return model.guards(y)[i]

        ev.terminal = True
        ev.direction = -1 if (branch >> i) & 1 else 1
        evs.append(ev)
    return evs


def simulate(model, y0, t_end, method, rtol, atol, deadline):
    grid_t = np.linspace(0.0, t_end, GRID + 1)
    grid = np.empty((GRID + 1, len(y0)))
    k = 0
    t0, y, branch = 0.0, np.array(y0, dtype=float), start_branch(model, y0)
    events, nfev, njev, restarts = [], 0, 0, 0
    jac_kw = {}
    if method in ("Radau", "LSODA", "BDF"):
        jac_kw = {"jac": lambda t, yy: model.jac(t, yy, branch)}
    while t0 < t_end:
        if time.monotonic() > deadline:
            raise TimeoutError
        b = branch
        if jac_kw:
            jac_kw = {"jac": lambda t, yy, b=b: model.jac(t, yy, b)}
        sol = solve_ivp(
            lambda t, yy, b=b: model.rhs(t, yy, b),
            (t0, t_end),
            y,
            method=method,
            rtol=rtol,
            atol=atol,
            t_eval=grid_t[k:],
            events=make_events(model, branch),
            **jac_kw,
        )
        if sol.status < 0:
            raise RuntimeError(sol.message)
        nfev += sol.nfev
        njev += sol.njev
        if len(sol.t):
            grid[k : k + len(sol.t)] = sol.y.T
            k += len(sol.t)
        if sol.status == 0:
            break
        # a terminal event: the earliest one, and every damper at V = 0 with it
        te = min(float(tv[0]) for tv in sol.t_events if len(tv))
        ye = None
        for i, tv in enumerate(sol.t_events):
            if len(tv):
                ye = sol.y_events[i][0]
        g = model.guards(ye)
        fired = []
        for i in range(model.n_guards):
            up = not (branch >> i) & 1
            if len(sol.t_events[i]) or (abs(g[i]) <= SIMULTANEOUS_V):
                fired.append((i, 1 if up else -1))
        for i, d in fired:
            branch ^= 1 << i
            events.append((te, i, d))
        t0, y = te, ye
        restarts += 1
    return grid, k, events, nfev, njev, restarts


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", required=True)
    ap.add_argument("--method", required=True)
    ap.add_argument("--rtol", default="1e-3,1e-4,1e-5,1e-6,1e-7,1e-8,1e-9,1e-10")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--budget", type=float, default=60.0)
    ap.add_argument("--ref", required=True, help="directory of the references (y0 from them)")
    ap.add_argument("--out", required=True, help="where the grid and event files go")
    ap.add_argument("--header", action="store_true")
    ap.add_argument("--numba", action="store_true", help="the right-hand side compiled by numba")
    ap.add_argument("--once", action="store_true",
                    help="one run at the first rtol, nothing written (the start-up measurement)")
    a = ap.parse_args()
    model, t_end = model_for(a.case, a.numba)
    with open(f"{a.ref}/{a.case}.ref-grid.csv") as f:
        header = f.readline().strip().split(",")
        row0 = [float(v) for v in f.readline().split(",")]
    y0 = [row0[header.index(nm)] for nm in model.names]
    name = "scipy-" + a.method.lower() + ("-numba" if a.numba else "")
    if a.once:
        rtol = float(a.rtol.split(",")[0])
        simulate(model, y0, t_end, a.method, rtol, 1e-3 * rtol, time.monotonic() + a.budget)
        return
    if a.header:
        print(
            "case,integrator,restart,rtol,atol,h,status,repeats,wall_s,wall_min_s,wall_max_s,"
            "steps,rhs_evals,jac_evals,lin_setups,root_evals,err_test_fails,nonlin_conv_fails,"
            "restarts,events,events_ref,matched,missed,spurious,state_err,event_err,peak_rss_kb,"
            "n_states,n_guards,t_end,cpu_s"
        )
    for rtol in [float(s) for s in a.rtol.split(",")]:
        atol = 1e-3 * rtol
        walls, cpus, status, res = [], [], "ok", None
        try:
            deadline = time.monotonic() + a.budget
            t = time.perf_counter()
            res = simulate(model, y0, t_end, a.method, rtol, atol, deadline)  # warm-up
            first = time.perf_counter() - t
            total = 0.0
            # the repeats would not fit the budget: the warm-up's time stands as a lower bound
            if first * a.repeats > a.budget:
                walls_lb = first
            while first * a.repeats <= a.budget and (
                len(walls) < a.repeats or (total < 0.2 and len(walls) < 25)
            ):
                deadline = time.monotonic() + a.budget
                t, c = time.perf_counter(), time.thread_time()
                res = simulate(model, y0, t_end, a.method, rtol, atol, deadline)
                walls.append(time.perf_counter() - t)
                cpus.append(time.thread_time() - c)
                total += walls[-1]
            if len(walls) < a.repeats:
                status = "budget"
        except TimeoutError:
            status = "budget"
        except Exception as e:  # a failed solve is a result too
            print(f"scipy_peer: {a.case} {a.method} rtol {rtol}: {e}", file=sys.stderr)
            status = "fail"
        if res is not None and status != "fail":
            grid, k, events, nfev, njev, restarts = res
            with open(f"{a.out}/{a.case}.{name}.{rtol:.0e}.grid.csv", "w") as f:
                f.write("t," + ",".join(model.names) + "\n")
                for i in range(k):
                    t = t_end if i == GRID else i * t_end / GRID
                    f.write(repr(t) + "," + ",".join(repr(float(v)) for v in grid[i]) + "\n")
            with open(f"{a.out}/{a.case}.{name}.{rtol:.0e}.events.csv", "w") as f:
                f.write("t,guard,dir,name\n")
                for te, i, d in events:
                    f.write(f"{te!r},{i},{d},g{i}\n")
        else:
            nfev = njev = restarts = -1
        med = statistics.median(walls) if walls else float("nan")
        if not walls and status == "budget" and "walls_lb" in locals():
            med = walls_lb
        cmed = statistics.median(cpus) if cpus else float("nan")
        lo = min(walls) if walls else float("nan")
        hi = max(walls) if walls else float("nan")
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        print(
            f"{a.case},{name},reinit,{rtol:.3g},{atol:.3g},0,{status},{len(walls)},"
            f"{med:.6g},{lo:.6g},{hi:.6g},-1,{nfev},{njev},-1,-1,,,{restarts},,,,,,,,"
            f"{rss},{2 * (len(model.names) // 2)},{model.n_guards},{t_end:g},{cmed:.6g}",
            flush=True,
        )
        if status != "ok":
            break


if __name__ == "__main__":
    main()
