"""What the peers that solve a piecewise-affine hybrid system exactly over a file road share
(semiactive_road.py, constraint_mixed.py): jounce's ISO 8608 class C road (seed 7, checked
against the standard's PSD by road_psd.py) sampled by road_dump every 5 cm over the first 50 m,
shifted so that r(0) = 0 and written as a file road that jounce reads (--road file:path=...)
and the reference interpolates linearly, so that both integrate exactly the same road, knot to
knot; the exact solution itself, a matrix exponential per piece between knots and switches on
the augmented state w = [y, tau, 1] (the road r0 + rd tau is linear on a piece), with every
guard sampled every H_SAMPLE s and located by Brent's method on the exact solution; and the
jounce run over the same road, with its trajectory and events."""
import io
import os
import subprocess

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

import peer_run

SPEED, T_END, DS, S_END = 20.0, 2.0, 0.05, 50.0
SPEC = "iso8608:class=C,length=200,seed=7"
H_SAMPLE = 2.5e-4  # guard sampling of the reference, s (the fastest period is 0.13 s)
GRID = np.round(np.arange(0, T_END + 1e-9, 0.01), 9)


def road(dump, tmp):
    """The knots (s, r) and the path of the file road written to tmp; the road's rms."""
    n = int(round(200.0 / DS))
    p = subprocess.run([dump, SPEC, "200", str(n)], capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit("road_dump failed: " + p.stderr)
    data = np.loadtxt(io.StringIO(p.stdout), delimiter=",", skiprows=1)
    keep = data[:, 0] <= S_END + 1e-9
    ks, kr = data[keep, 0], data[keep, 1] - data[0, 1]
    path = os.path.join(tmp, "road.csv")
    with open(path, "w") as f:
        f.write("s,height\n")
        for a, b in zip(ks, kr):
            f.write("%.17g,%.17g\n" % (a, b))
    return ks, kr, path, float(np.sqrt(np.mean(kr ** 2)))


def solve(ks, kr, y0, st, matrix, guards, cross, simultaneous=None):
    """Exact solution, knot to knot and switch to switch: no ODE integrator. matrix(st, r0, rd)
    is the flow w' = A w of state st on a piece whose road starts at r0 with slope rd;
    guards(st, r0, rd) lists (key, g(w), side) for the guards that count, each to be kept on
    `side` (+1: g >= 0); cross(st, key, w, r, rd) gives the state and w after guard key fired
    at w (road height r). A guard at zero at the start of a piece that leaves it to the wrong
    side is a switch there. Where two guards cross within `simultaneous` s of each other the
    reference cannot order them: an error. Returns the state y at the points of GRID and the
    switches (t, key)."""
    ny = len(y0)
    w = np.concatenate([y0, [0.0, 1.0]])
    tk = ks / SPEED
    out, switches = {}, []
    gi, t = 0, 0.0
    for j in range(len(tk) - 1):
        if tk[j] >= T_END - 1e-15:
            break
        b = min(tk[j + 1], T_END)
        rd = (kr[j + 1] - kr[j]) / (tk[j + 1] - tk[j])
        while t < b - 1e-15:
            r0 = kr[j] + rd * (t - tk[j])
            A = matrix(st, r0, rd)
            w[ny] = 0.0
            wa = w.copy()
            at = lambda tau: expm(A * tau) @ wa
            nsub = max(1, int(np.ceil((b - t) / H_SAMPLE - 1e-9)))
            taus = np.linspace(0.0, b - t, nsub + 1)
            gs = guards(st, r0, rd)
            hit = None
            for k in range(1, nsub + 1):
                cur = at(taus[k])
                cand = []
                for key, g, side in gs:
                    if side * g(cur) >= 0:
                        continue
                    gt = lambda tau, g=g: g(at(tau))
                    lo = taus[k - 1]
                    if side * gt(lo) <= 0:  # the guard sits at zero at the piece's start
                        lo = lo + 1e-13
                    if side * gt(lo) < 0:  # and leaves it to the wrong side: a switch there
                        cand.append((taus[k - 1], key))
                        continue
                    cand.append((brentq(gt, lo, taus[k], xtol=1e-16, rtol=1e-15, maxiter=200),
                                 key))
                if cand:
                    cand.sort(key=lambda c: c[0])
                    if simultaneous and len(cand) > 1 and cand[1][0] - cand[0][0] < simultaneous:
                        raise RuntimeError("simultaneous guards %s at t = %.12g" % (cand[:2], t))
                    hit = cand[0]
                    break
            t_stop = t + (hit[0] if hit else b - t)
            while gi < len(GRID) and GRID[gi] <= t_stop + 1e-12:
                out[round(float(GRID[gi]), 9)] = at(max(0.0, GRID[gi] - t))[:ny]
                gi += 1
            w = at(t_stop - t)
            if hit:
                w[ny] = 0.0
                st, w = cross(st, hit[1], w, r0 + rd * (t_stop - t), rd)
                switches.append((t_stop, hit[1]))
            t = t_stop
    return out, switches


def run_jounce(jounce, model_path, road_path, tmp, integ, ics):
    """jounce simulate over the file road from the initial velocities ics (name -> value):
    the trajectory's rows and the events (t, guard), or (None, None) on failure."""
    args = ["--model", model_path, "--t-end", str(T_END), "--dt-out", "0.01", "--road",
            "file:path=" + road_path, "--speed", str(SPEED)]
    for key, val in ics.items():
        args += ["--ic", "%s=%r" % (key, val)]
    args += ["--integrator", integ, "--rtol", "1e-11", "--atol", "1e-13"]
    rows, evs = peer_run.simulate(jounce, args, tmp)
    if rows is None:
        return None, None
    return rows, [(float(r["t"]), r["guard"]) for r in evs]
