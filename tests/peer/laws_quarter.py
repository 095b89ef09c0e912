#!/usr/bin/python3
"""Issue 15's smooth-guard laws on the quarter car against independent SciPy integrations.

The quarter car of the presets (body 592.25 kg, wheel 108.5 kg, tyre 258000 N/m, spring
55000 N/m, piecewise-linear damper 1000 N s/m in compression, 3000 in rebound), written out
here from its equations, over the 70 mm half-sine bump 0.5 m long 1 m ahead at 10 km/h
(r = H sin(pi (v t - X) / L) on the bump, 0 elsewhere, under the tyre):
1. with a bump stop and a rebound stop (gap 15 mm / 20 mm, stop spring 2e5 e + 5e8 e^3 on the
   excess deflection e);
2. with a three-stage valve in compression and a two-stage one in rebound instead of the
   piecewise-linear damper;
3. with a unilateral tyre (static load (M + m) g) over a 0.2 m bump, which throws the wheel
   off the road.
The reference is SciPy's DOP853 at rtol 1e-13 with its own event location: each branch is
the state of every guard (the sign rule: bit set where the guard is >= 0), the pieces are
split at the bump's ends and at every guard crossing, and the law of each piece is the one
of its bits. jounce simulate must agree to 1e-7 m at every grid point and give the same
switches (guard and direction) at times within 1e-8 s.
Usage: laws_quarter.py PATH/TO/jounce
"""
import sys
import tempfile

import numpy as np
from scipy.integrate import solve_ivp

import peer_run
import quarter_cubic

M, m, KT, K = 592.25, 108.5, 258000.0, 55000.0
CC, CR = 1000.0, 3000.0
X, L, SPEED = 1.0, 0.5, 10 / 3.6
T_END = 3.0
G = 9.81


class Case:
    """A quarter car with guards: names, guard functions g(t, y) and the forces of a branch."""

    def __init__(self, name, H, guards, susp_force, tyre_force, sets):
        self.name, self.road, self.guards = name, quarter_cubic.half_sine(H, L, X, SPEED), guards
        self.susp_force, self.tyre_force, self.sets, self.H = susp_force, tyre_force, sets, H

    def rhs(self, bits):
        def f(t, y):
            x1, x2, v1, v2 = y
            r, rd = self.road(t)
            fs = self.susp_force(x1 - x2, v1 - v2, bits)
            ft = self.tyre_force(x2 - r, bits)
            return [v1, v2, -fs / M, (fs - ft) / m]
        return f


def bit(bits, name):
    return bits.get(name, False)


# 1. stops: gaps 15 mm (compression) and 20 mm (rebound)
GC, GR, S1, S3 = 0.015, 0.02, 2e5, 5e8


def stop_force(U, V, bits):
    F = K * U + (CR if bit(bits, "suspension") else CC) * V
    if bit(bits, "suspension_stop_compression"):
        e = -(U + GC)
        F -= S1 * e + S3 * e ** 3
    if bit(bits, "suspension_stop_rebound"):
        e = U - GR
        F += S1 * e + S3 * e ** 3
    return F


def v_rel(t, y):
    return y[2] - y[3]


def lin_tyre(u, bits):
    return KT * u


STOPS = Case("stops", 0.07, {
    "suspension": lambda c, t, y: v_rel(t, y),
    "suspension_stop_compression": lambda c, t, y: -(y[0] - y[1]) - GC,
    "suspension_stop_rebound": lambda c, t, y: (y[0] - y[1]) - GR,
}, stop_force, lin_tyre,
    ["spring.gap_compression=0.015", "spring.gap_rebound=0.02", "spring.stop_k1=2e5",
     "spring.stop_k3=5e8"])

# 2. valve: compression 4000 / knee 0.05 / 1500 / knee 0.2 / 500; rebound 9000 / 0.1 / 2500
VC = [(0.0, 4000.0), (0.05, 1500.0), (0.2, 500.0)]
VR = [(0.0, 9000.0), (0.1, 2500.0)]


def stage_force(stages, n, a):
    """|F| at |V| = a in stage n (the knee below it and the slopes up to it)."""
    F, v = 0.0, 0.0
    for i in range(1, n + 1):
        F += stages[i - 1][1] * (stages[i][0] - v)
        v = stages[i][0]
    return F + stages[n][1] * (a - v)


def valve_force(U, V, bits):
    if bit(bits, "suspension"):
        n = 2 if bit(bits, "suspension_knee2_rebound") else 1 if bit(bits, "suspension_knee1_rebound") else 0
        n = min(n, len(VR) - 1)
        D = stage_force(VR, n, V)
    else:
        n = 2 if bit(bits, "suspension_knee2_compression") else 1 if bit(bits, "suspension_knee1_compression") else 0
        D = -stage_force(VC, n, -V)
    return K * U + D


VALVE = Case("valve", 0.07, {
    "suspension": lambda c, t, y: v_rel(t, y),
    "suspension_knee1_compression": lambda c, t, y: -v_rel(t, y) - 0.05,
    "suspension_knee2_compression": lambda c, t, y: -v_rel(t, y) - 0.2,
    "suspension_knee1_rebound": lambda c, t, y: v_rel(t, y) - 0.1,
}, valve_force, lin_tyre,
    ["damper.law=valve", "damper.c1_compression=4000", "damper.knee1_compression=0.05",
     "damper.slope2_compression=1500", "damper.knee2_compression=0.2",
     "damper.slope3_compression=500", "damper.c1_rebound=9000", "damper.knee1_rebound=0.1",
     "damper.slope2_rebound=2500"])

# 3. unilateral tyre: preload (M + m) g; lifted it carries the preload (about equilibrium)
P = (M + m) * G


def pwl_force(U, V, bits):
    return K * U + (CR if bit(bits, "suspension") else CC) * V


def contact_tyre(u, bits):
    return P if bit(bits, "tyre") else KT * u


TYRE = Case("tyre", 0.2, {
    "suspension": lambda c, t, y: v_rel(t, y),
    "tyre": lambda c, t, y: KT * (y[1] - c.road(t)[0]) - P,  # minus the load
}, pwl_force, contact_tyre, ["tyre.contact=unilateral"])


def reference(case, grid):
    """Piecewise integration: (grid values, [(t, guard, direction)])."""
    names = list(case.guards)
    y = np.zeros(4)
    # from rest: V = 0 starts in rebound (the start rule: V'' = 0 there until the bump, then
    # the bump's first push compresses it, a switch at its start T1); every other guard < 0
    bits = {n: False for n in names}
    bits["suspension"] = True
    T1, T2 = X / SPEED, (X + L) / SPEED
    out, events = {}, []
    t = T1  # at rest until the bump
    for tg in grid[grid <= T1]:
        out[round(tg, 10)] = y.copy()
    # the bump's start pushes the wheel up: V < 0 right after T1, a switch at T1 itself
    bits["suspension"] = False
    events.append((T1, "suspension", "falling"))
    while t < T_END - 1e-12:
        nxt = min(b for b in (T2, T_END) if b > t + 1e-12)
        evf = []
        for n in names:
            fn = (lambda n: lambda tt, yy: case.guards[n](case, tt, yy))(n)
            fn.terminal = True
            fn.direction = -1 if bits[n] else 1
            evf.append(fn)
        sol = solve_ivp(case.rhs(bits), (t, nxt), y, method="DOP853", rtol=1e-13, atol=1e-15,
                        events=evf, dense_output=True)
        hit = [(te[0], j) for j, te in enumerate(sol.t_events) if len(te) and te[0] > t + 1e-12]
        tend = min(hit)[0] if hit else nxt
        pts = grid[(grid > t + 1e-12) & (grid <= tend + 1e-12)]
        for tg in pts:
            out[round(tg, 10)] = sol.sol(tg)
        y = sol.sol(tend)
        if hit:
            j = min(hit)[1]
            n = names[j]
            events.append((tend, n, "falling" if bits[n] else "rising"))
            bits[n] = not bits[n]
        t = tend
    return out, events


def run_jounce(jounce, case, tmp, integ):
    spec = f"half-sine:height={case.H},length={L},at={X}"
    args = ["--model", "quarter-car-pwl", "--t-end", str(T_END), "--dt-out", "0.01", "--road",
            spec, "--speed", "10kmh", "--integrator", integ, "--rtol", "1e-11", "--atol", "1e-13"]
    for s in case.sets:
        args += ["--set", s]
    rows, evs = peer_run.simulate(jounce, args, tmp)
    if rows is None:
        return None, None
    return rows, [(float(r["t"]), r["guard"], r["direction"]) for r in evs]


def main():
    jounce = sys.argv[1]
    grid = np.round(np.arange(0, T_END + 1e-9, 0.01), 10)
    fails = 0
    with tempfile.TemporaryDirectory() as tmp:
        for case in (STOPS, VALVE, TYRE):
            ref, rev = reference(case, grid)
            kinds = sorted({n for _, n, _ in rev if n != "suspension"})
            for integ in ("auto", "cvode-bdf-klu"):
                rows, evs = run_jounce(jounce, case, tmp, integ)
                if rows is None:
                    fails += 1
                    continue
                err, _ = peer_run.max_error(rows, ref, ("x1", "x2"), digits=10)
                same = len(evs) == len(rev) and all(
                    a[1] == b[1] and a[2] == b[2] for a, b in zip(evs, rev))
                terr = max([abs(a[0] - b[0]) for a, b in zip(evs, rev)] or [np.inf])
                ok = err <= 1e-7 and same and terr <= 1e-8 and len(kinds) > 0
                fails += peer_run.report(ok, f"{case.name} {integ}: {len(evs)} switches (reference "
                                         f"{len(rev)}; {', '.join(kinds)} among them), max |x - "
                                         f"ref| = {err:.3g} m, switch times within {terr:.3g} s")
                if not ok:
                    for a, b in zip(evs, rev):
                        print("   jounce", a, " ref", b)
    print("laws_quarter:", "ok" if fails == 0 else f"{fails} FAILED")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
