#!/usr/bin/python3
"""The full car over a pothole on the left track against an independent SciPy integration.

The full car (preset full-car: 7th-degree springs, linear dampers 700 / 900 N s/m, bilateral
tyres) drives at 10 m/s over a pothole 40 mm deep and 0.6 m long at s = 1 m on the left track
only. The equations are written out here from the model's parameters (jounce show full-car):
body q = [z, alpha, beta], corner i at H_i q with H = [1, -l1, d1], [1, -l1, -d1], [1, l2, d2],
[1, l2, -d2]; suspension U_i = H_i q - x_i, force f_axle(U) + c V; tyre U = x_i - r_i(t) with
r_1 = r(v t), r_3 = r(v t - (l1 + l2)), r_2 = r_4 = 0. SciPy's DOP853 at rtol 1e-12 runs in
pieces split at the four times a wheel meets the pothole's ends.
Checks: jounce simulate --road ... --speed 10 agrees with it to 1e-7 in every coordinate (m, rad)
under auto and cvode-bdf-klu; the same reference with the rear wheels NOT delayed differs from
jounce by far more (> 1e-3 m), so the agreement is the delay (l1 + l2) / v; the rear-left
wheel's tyre deflection first departs from its static value (l1 + l2) / v after the front-left
one's, within one output step; the body rolls (beta) and pitches (alpha).
And the full car with piecewise-linear dampers (preset full-car-pwl: c_compression where the
suspension's V = H_i q' - x_i' < 0, c_rebound where V >= 0) over a half-sine bump 70 mm high
and 0.5 m long on both tracks at 10 km/h, against the same SciPy integration of that
piecewise (continuous) right-hand side: auto (DOP853) agrees to 1e-7 too. This run once stopped
with a non-finite right-hand side: after resting on the flat road DOP853 kept its long step
across the bump's start, and a stage of that step threw the 7th-degree springs far off.
Usage: road_full_car.py PATH/TO/jounce
"""
import sys
import tempfile

import numpy as np
from scipy.integrate import solve_ivp

import peer_run

M, IP, IR = 2369.0, 4108.0, 938.0
L1, L2, D1, D2 = 1.459, 1.486, 0.868, 0.837
MF, MR, KT = 77.0, 108.5, 258000.0
SPRING = ((55000.0, 1.0e6, 1.0e10), (60000.0, 1.2e6, 1.2e10))  # k1, k3, k7 front, rear
DAMP = (700.0, 900.0)
DEPTH, LEN, AT, V = 0.04, 0.6, 1.0, 10.0
T_END, DT = 1.5, 0.005
SPEC = "pothole:depth=40mm,length=0.6,at=1,track=left"
H = np.array([[1, -L1, D1], [1, -L1, -D1], [1, L2, D2], [1, L2, -D2]])
MASS = np.array([M, IP, IR, MF, MF, MR, MR])


def road(s):
    if AT <= s <= AT + LEN:
        w = 2 * np.pi / LEN
        return -DEPTH * (1 - np.cos(w * (s - AT))) / 2, -DEPTH * w * np.sin(w * (s - AT)) / 2
    return 0.0, 0.0


PWL = ((700.0, 2100.0), (900.0, 2700.0))  # full-car-pwl: c compression, rebound, front, rear
BUMP_H, BUMP_LEN, BUMP_V = 0.07, 0.5, 10 / 3.6
BUMP_SPEC = "half-sine:height=70mm,length=0.5,at=1"


def bump(s):
    if AT <= s <= AT + BUMP_LEN:
        w = np.pi / BUMP_LEN
        return BUMP_H * np.sin(w * (s - AT)), 0.0
    return 0.0, 0.0


def linear_damper(i, v):
    return DAMP[i // 2] * v


def pwl_damper(i, v):
    return PWL[i // 2][1 if v >= 0 else 0] * v


def rhs(delay, profile=road, damper=linear_damper, speed=V, both_tracks=False):
    off = (L1 + L2) if delay else 0.0

    def f(t, y):
        q, x, qd, xd = y[:3], y[3:7], y[7:10], y[10:14]
        U, Vr = H @ q - x, H @ qd - xd
        F = np.empty(4)
        for i in range(4):
            k1, k3, k7 = SPRING[i // 2]
            F[i] = k1 * U[i] + k3 * U[i] ** 3 + k7 * U[i] ** 7 + damper(i, Vr[i])
        r = np.zeros(4)
        r[0] = profile(speed * t)[0]
        r[2] = profile(speed * t - off)[0]
        if both_tracks:
            r[1], r[3] = r[0], r[2]
        Ft = KT * (x - r)
        acc = np.empty(7)
        acc[:3] = -(H.T @ F) / MASS[:3]
        acc[3:] = (F - Ft) / MASS[3:]
        return np.concatenate([y[7:], acc])
    return f


def reference(delay, length=LEN, speed=V, **kw):
    off = (L1 + L2) if delay else 0.0
    breaks = sorted({b for b in (AT / speed, (AT + length) / speed, (AT + off) / speed,
                                 (AT + length + off) / speed) if 0 < b < T_END})
    grid = np.round(np.arange(0, T_END + 1e-9, DT), 10)
    y = np.zeros(14)
    out = {}
    for a, b in zip([0.0] + breaks, breaks + [T_END]):
        sol = solve_ivp(rhs(delay, speed=speed, **kw), (a, b), y, method="DOP853", rtol=1e-12,
                        atol=1e-14,
                        dense_output=True)
        for t in grid[(grid >= a) & (grid <= b)]:
            out[round(float(t), 10)] = sol.sol(t)
        y = sol.y[:, -1]
    return out


def main():
    jounce = sys.argv[1]
    fails = 0
    ref, flat = reference(True), reference(False)
    names = ["z", "alpha", "beta", "x1", "x2", "x3", "x4"]
    with tempfile.TemporaryDirectory() as tmp:
        for integ in ("auto", "cvode-bdf-klu"):
            rows, _ = peer_run.simulate_rows(jounce, [
                "--model", "full-car", "--t-end", str(T_END), "--dt-out", str(DT), "--road", SPEC,
                "--speed", str(V), "--integrator", integ, "--rtol", "1e-11", "--atol", "1e-13"],
                tmp)
            if rows is None:
                fails += 1
                continue
            err, _ = peer_run.max_error(rows, ref, names, digits=10)
            undelayed, _ = peer_run.max_error(rows, flat, names, digits=10)
            roll = max(abs(float(r["beta"])) for r in rows)
            pitch = max(abs(float(r["alpha"])) for r in rows)
            ok = err <= 1e-7 and undelayed > 1e-3 and roll > 1e-3 and pitch > 1e-3
            fails += peer_run.report(ok, f"full car {integ}: max |q - ref| = {err:.3g}, against an "
                                     f"undelayed rear {undelayed:.3g}; peak roll {roll:.4f} rad, "
                                     f"pitch {pitch:.4f} rad")
            # the first grid time each left wheel is more than 1 mm from rest (the car starts
            # in equilibrium on a flat road, so before its pothole a wheel moves only through
            # the body, by far less)
            resp = {}
            for wheel in ("x1", "x3"):
                for r in rows:
                    if abs(float(r[wheel])) > 1e-3:
                        resp[wheel] = float(r["t"])
                        break
            delay = resp.get("x3", np.inf) - resp.get("x1", 0.0)
            want = (L1 + L2) / V
            ok = abs(delay - want) <= 2 * DT
            fails += peer_run.report(ok, f"left wheels: front responds at {resp.get('x1')} s, rear "
                                     f"at {resp.get('x3')} s: {delay:.3f} s later ((l1 + l2) / v "
                                     f"= {want:.4f} s)")
        fails += check_bump(jounce, tmp, names)
    return peer_run.verdict("road_full_car", fails)


def check_bump(jounce, tmp, names):
    ref = reference(True, length=BUMP_LEN, speed=BUMP_V, profile=bump, damper=pwl_damper,
                    both_tracks=True)
    rows, _ = peer_run.simulate_rows(jounce, [
        "--model", "full-car-pwl", "--t-end", str(T_END), "--dt-out", str(DT), "--road",
        BUMP_SPEC, "--speed", "10kmh", "--rtol", "1e-11", "--atol", "1e-13"], tmp)
    if rows is None:
        return 1
    err, seen = peer_run.max_error(rows, ref, names, digits=10)
    lift = max(float(r["x1"]) for r in rows)
    ok = err <= 1e-7 and seen > 0 and lift > 0.03
    return peer_run.report(ok, f"full-car-pwl over a 70 mm half-sine at 10 km/h, auto: max |q - "
                               f"ref| = {err:.3g}, front wheel up to {lift * 1000:.1f} mm")


if __name__ == "__main__":
    sys.exit(main())
