#!/usr/bin/python3
"""jounce against SciPy's solve_ivp on the same case: the piecewise-linear full car
(full-car-pwl) released from a 100 mm heave, 5 s.

The SciPy side is what a SciPy user writes: the full car by hand (the design notes' Table 1,
eq. (2.1)), one terminal event per damper on its relative velocity V_i = H_i q' - x_i', and a
restart in the new branch at every switch. Both sides run at the same rtol/atol; the error of
each is measured against a jounce run at rtol 1e-12. Times are the CPU time of this process
(both sides are single-threaded; CPU time is steadier than wall time on a shared machine),
the best of --repeat runs. Usage:

    /usr/bin/python3 python/examples/vs_solve_ivp.py [--repeat N] [--method DOP853|RK45|Radau|LSODA]
"""
import argparse
import time

import numpy as np
from scipy.integrate import solve_ivp

# Table 1 and the assumed springs and dampers of full-car-pwl (design notes)
MB, IP, IR = 2369.0, 4108.0, 938.0
L1, L2, D1, D2 = 1.459, 1.486, 0.868, 0.837
MW = np.array([77.0, 77.0, 108.5, 108.5])
CT = 258000.0
K1 = np.array([55000.0, 55000.0, 60000.0, 60000.0])
K3 = np.array([1.0e6, 1.0e6, 1.2e6, 1.2e6])
K7 = np.array([1.0e10, 1.0e10, 1.2e10, 1.2e10])
C_COMP = np.array([700.0, 700.0, 900.0, 900.0])
C_REB = np.array([2100.0, 2100.0, 2700.0, 2700.0])
H = np.array([[1, -L1, D1], [1, -L1, -D1], [1, L2, D2], [1, L2, -D2]])
MC = np.array([MB, IP, IR])
NAMES = ["z", "alpha", "beta", "x1", "x2", "x3", "x4"]


def rhs(t, y, rebound):
    """y = [q, x, q', x'] (q = z, alpha, beta; x = x1..x4); rebound: 4 booleans."""
    q, x, qd, xd = y[:3], y[3:7], y[7:10], y[10:]
    U, V = H @ q - x, H @ qd - xd
    F = K1 * U + K3 * U**3 + K7 * U**7 + np.where(rebound, C_REB, C_COMP) * V
    return np.concatenate([qd, xd, -(H.T @ F) / MC, (F - CT * x) / MW])


def rel_velocity(y):
    return H @ y[7:10] - y[10:]


def start_branch(y):
    """From rest V = 0: the branch the motion enters, by the sign of V' (then rebound)."""
    V = rel_velocity(y)
    Vd = rel_velocity(rhs(0.0, y, np.zeros(4, bool)))  # V' does not depend on the damper at V=0
    return np.where(V != 0, V >= 0, Vd >= 0)


def solve_scipy(y0, t_end, rtol, atol, method="DOP853", t_eval=None):
    """Event-located integration: returns (event times, guards, final state, RHS calls)."""
    y, t, rebound = np.array(y0, float), 0.0, start_branch(np.array(y0, float))
    times, guards, nfev = [], [], 0

    def make_event(j):
        def ev(t, y, rebound):
            return rel_velocity(y)[j]

        ev.terminal = True
        ev.direction = -1 if rebound[j] else 1
        return ev

    while t < t_end:
        events = [make_event(j) for j in range(4)]
        sol = solve_ivp(rhs, (t, t_end), y, method=method, rtol=rtol, atol=atol, events=events,
                        args=(rebound.copy(),))
        nfev += sol.nfev
        if sol.status != 1:
            y, t = sol.y[:, -1], t_end
            break
        j = min((k for k in range(4) if len(sol.t_events[k])), key=lambda k: sol.t_events[k][0])
        t, y = sol.t_events[j][0], sol.y_events[j][0]
        # the left and right dampers of a symmetric motion cross together, up to rounding:
        # every guard at zero and moving across switches with the one that fired
        V, Vd = rel_velocity(y), rel_velocity(rhs(t, y, rebound))
        fired = [k for k in range(4)
                 if k == j or (abs(V[k]) < 1e-12 and (Vd[k] < 0) == rebound[k])]
        for k in fired:
            rebound[k] = not rebound[k]
            times.append(t)
            guards.append(k)
    return np.array(times), np.array(guards), y, nfev


def main():
    import jounce

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--method", default="DOP853")
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--integrator", default="auto", help="jounce's integrator (default auto)")
    a = ap.parse_args()
    car = jounce.Model.preset("full-car-pwl")
    y0 = np.zeros(14)
    y0[0] = 0.1
    ref = jounce.simulate(car, ic=y0, t_end=a.t_end, dt_out=0, rtol=1e-12, atol=1e-14)
    yref = ref.stats["final_state"]
    r0 = jounce.simulate(car, ic=y0, t_end=a.t_end, dt_out=0, integrator=a.integrator)
    print(f"full-car-pwl, z0 = 100 mm, {a.t_end:g} s; error = max |y(t_end) - reference| "
          f"(reference: jounce at rtol 1e-12, {len(ref.events)} guard crossings); best of "
          f"{a.repeat}, CPU time; jounce {a.integrator} (ran {r0.stats['integrator']}), "
          f"SciPy {a.method}")
    # the times with their unit and the ratio in field 7, which docs/python.md's check skips
    # (timings); the errors and the counts are the same run after run
    print(f"{'rtol':>7} {'jounce':>11} {'scipy':>11} {'':>5}{'ratio':>6} {'jounce err':>11} "
          f"{'scipy err':>11} {'events j/s':>11} {'RHS j/s':>15}")
    for rtol in (1e-6, 1e-8, 1e-10):
        atol = rtol * 1e-2
        tj, ts = [], []
        for _ in range(a.repeat):
            t0 = time.process_time()
            r = jounce.simulate(car, ic=y0, t_end=a.t_end, dt_out=0, rtol=rtol, atol=atol,
                                integrator=a.integrator)
            tj.append(time.process_time() - t0)
            t0 = time.process_time()
            times, guards, ys, nfev = solve_scipy(y0, a.t_end, rtol, atol, a.method)
            ts.append(time.process_time() - t0)
        ej = np.max(np.abs(r.stats["final_state"] - yref))
        es = np.max(np.abs(ys - yref))
        print(f"{rtol:7.0e} {1e3 * min(tj):8.2f} ms {1e3 * min(ts):8.1f} ms ratio "
              f"{min(ts) / min(tj):5.0f} {ej:11.2e} {es:11.2e} {len(r.events):5d}/{len(times):<5d} "
              f"{r.stats['rhs_evals']:7d}/{nfev:<7d}")


if __name__ == "__main__":
    main()
