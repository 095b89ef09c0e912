#!/usr/bin/python3
"""Two masses with two dry-friction elements, against an independent SciPy event integration.

Mass a (1 kg) on element ga to the ground (k = 100 N/m, friction 2 N, static 2.5 N), mass b
(2 kg) on element gb to the ground (k = 30 N/m), and element ab between them (k = 50 N/m,
friction 1.5 N, static 2 N). The reference is written here in reduced coordinates, not with
jounce's multipliers: while ga is stuck a is fixed, while ab is stuck a and b move as one
body, with both stuck everything stands; the friction forces that hold them come from the
free-body balance of each case, written out by hand. A sliding element's V reaching 0 is
tested for sticking (its holding force within the static limit, every other stuck element's
still within its own); a stuck one slides when its holding force reaches the static limit,
the way the unbalanced force drives it. Each piece is DOP853 at rtol 1e-12 with terminal
events. jounce simulate must agree on the sequence of branches, on every switch time to
1e-8 s and on the grid positions to 1e-7 m, and the two elements must stick at different
times (and one of them slip again) for the case to mean anything.
Usage: friction_chain.py PATH/TO/jounce
"""
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.integrate import solve_ivp

MA, MB = 1.0, 2.0
KGA, KAB, KGB = 100.0, 50.0, 30.0
F1, FS1 = 2.0, 2.5  # ga
F2, FS2 = 1.5, 2.0  # ab
Y0 = [0.2, -0.2, 0.0, 0.0]
T_END = 10.0
MODEL = f"""[model]
type = network
[mass.a]
mass = {MA}
[mass.b]
mass = {MB}
[element.ga]
between = a ground
k1 = {KGA}
friction = {F1}
friction_static = {FS1}
[element.ab]
between = a b
k1 = {KAB}
friction = {F2}
friction_static = {FS2}
[element.gb]
between = b ground
k1 = {KGB}
"""
STUCK = 0  # a mode is (s1, s2): +1 / -1 sliding with V > 0 / V < 0, 0 stuck


def springs(y):
    xa, xb = y[0], y[1]
    return -KGA * xa - KAB * (xa - xb), KAB * (xa - xb) - KGB * xb


def accel_and_holding(y, mode):
    """Accelerations (a, b) and the holding forces (l1 on a by ga; l2 on a by ab, -l2 on b)."""
    s1, s2 = mode
    fa, fb = springs(y)
    if s1 != STUCK and s2 != STUCK:
        return ((fa - F1 * s1 - F2 * s2) / MA, (fb + F2 * s2) / MB), (0.0, 0.0)
    if s1 == STUCK and s2 != STUCK:  # a fixed
        return (0.0, (fb + F2 * s2) / MB), (-(fa - F2 * s2), 0.0)
    if s2 == STUCK and s1 != STUCK:  # a and b as one body
        w = (fa + fb - F1 * s1) / (MA + MB)
        return (w, w), (0.0, MA * w - fa + F1 * s1)
    return (0.0, 0.0), (-fa - fb, fb)  # all fixed: b balances l2, a balances l1 + l2


def rates(y):
    return y[2], y[2] - y[3]  # V of ga, V of ab


def settle(y, mode):
    """The active-set rule: release the worst stuck element until every holding force fits."""
    mode = list(mode)
    limits = (FS1, FS2)
    for _ in range(3):
        _, lam = accel_and_holding(y, mode)
        worst, excess = -1, 0.0
        for i in range(2):
            if mode[i] == STUCK and abs(lam[i]) > limits[i]:
                if worst < 0 or abs(lam[i]) - limits[i] > excess:
                    worst, excess = i, abs(lam[i]) - limits[i]
        if worst < 0:
            return tuple(mode)
        mode[worst] = -1 if lam[worst] > 0 else 1
    return tuple(mode)


def branch_of(mode):
    code = {-1: 0, 1: 1, STUCK: 2}
    return code[mode[0]] | (code[mode[1]] << 2)


def reference():
    y = np.array(Y0, float)
    V = rates(y)
    mode = settle(y, tuple(STUCK if v == 0 else (1 if v > 0 else -1) for v in V))
    t, events, pieces = 0.0, [], []
    while t < T_END:
        def f(_t, z, mode=mode):
            (aa, ab), _ = accel_and_holding(z, mode)
            return [z[2], z[3], aa, ab]
        evs = []
        for i, lim in ((0, FS1), (1, FS2)):
            if mode[i] == STUCK:
                for sgn in (1, -1):
                    def g(_t, z, i=i, sgn=sgn, lim=lim, mode=mode):
                        return lim - sgn * accel_and_holding(z, mode)[1][i]
                    g.terminal, g.direction = True, -1
                    evs.append((g, i, "slip", sgn))
            else:
                def g(_t, z, i=i):
                    return rates(z)[i]
                g.terminal, g.direction = True, -mode[i]
                evs.append((g, i, "stick", 0))
        sol = solve_ivp(f, (t, T_END), y, method="DOP853", rtol=1e-12, atol=1e-14,
                        events=[e[0] for e in evs], dense_output=True)
        pieces.append((t, sol.t[-1], sol.sol))
        hit = [k for k in range(len(evs)) if len(sol.t_events[k])]
        if not hit:
            break
        k = min(hit, key=lambda k: sol.t_events[k][0])
        t, y = sol.t_events[k][0], np.array(sol.y_events[k][0])
        _, i, what, sgn = evs[k]
        new = list(mode)
        if what == "stick":
            new[i] = STUCK
            if i == 0:  # a stops (and b with it if ab holds them together)
                y[2] = 0.0
                if mode[1] == STUCK:
                    y[3] = 0.0
            elif mode[0] == STUCK:  # b stops against the fixed a
                y[3] = 0.0
            else:  # V_ab = 0 with the momentum kept
                y[2] = y[3] = (MA * y[2] + MB * y[3]) / (MA + MB)
        else:
            new[i] = -sgn  # the holding force reached +-F_s: it slides the other way
        mode = settle(y, tuple(new))
        events.append((t, branch_of(mode)))
    return events, pieces


def state_at(pieces, t):
    for t0, t1, s in pieces:
        if t0 <= t <= t1:
            return s(t)
    return pieces[-1][2](pieces[-1][1])


def main():
    jounce = sys.argv[1]
    ref_events, pieces = reference()
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        model, out, ev = (os.path.join(tmp, n) for n in ("chain.ini", "t.csv", "e.csv"))
        with open(model, "w") as f:
            f.write(MODEL)
        cmd = [jounce, "simulate", "--model", model, "--ic", f"a={Y0[0]}", "--ic", f"b={Y0[1]}",
               "--t-end", str(T_END), "--dt-out", "0.01", "--rtol", "1e-12", "--atol", "1e-14",
               "--out", out, "--events", ev]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            print("FAIL:", " ".join(cmd), p.stderr)
            return 1
        with open(ev) as f:
            rows = list(csv.DictReader(f))
        got = []
        for r in rows:  # one row per guard that fired: one event per instant
            if not got or float(r["t"]) != got[-1][0]:
                got.append((float(r["t"]), int(r["to"])))
        with open(out) as f:
            traj = list(csv.DictReader(f))
    stuck_at = {0: None, 1: None}
    slips = 0
    for (t, b), (tr, br) in zip(got, ref_events):
        if b != br or abs(t - tr) > 1e-8:
            print(f"FAIL: event at {t:.12f} to branch {b}; reference {tr:.12f} to {br}")
            failures += 1
    for t, b in ref_events:
        for i in range(2):
            if (b >> (2 * i)) & 3 == 2 and stuck_at[i] is None:
                stuck_at[i] = t
    for (_, b0), (_, b1) in zip(ref_events, ref_events[1:]):
        slips += any((b0 >> (2 * i)) & 3 == 2 and (b1 >> (2 * i)) & 3 != 2 for i in range(2))
    if len(got) != len(ref_events):
        print(f"FAIL: {len(got)} events, reference {len(ref_events)}")
        failures += 1
    worst = 0.0
    for r in traj:
        t = float(r["t"])
        z = state_at(pieces, t)
        worst = max(worst, abs(float(r["a"]) - z[0]), abs(float(r["b"]) - z[1]))
    if worst > 1e-7:
        print(f"FAIL: positions differ by {worst:.3g} m (limit 1e-7)")
        failures += 1
    if None in stuck_at.values() or stuck_at[0] == stuck_at[1] or slips == 0:
        print(f"FAIL: the case does not stick at two different times and slip again: "
              f"first stuck {stuck_at}, {slips} slips")
        failures += 1
    print(f"{len(ref_events)} events, worst switch time "
          f"{max(abs(a[0] - b[0]) for a, b in zip(got, ref_events)):.3g} s, positions "
          f"{worst:.3g} m; ga first stuck at {stuck_at[0]:.9f} s, ab at {stuck_at[1]:.9f} s, "
          f"{slips} slips")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
