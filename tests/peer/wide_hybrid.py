#!/usr/bin/python3
"""Rigid stops, dry friction and on-off semi-active dampers beyond 30 branch bits (wide
branches: the transitions, guard directions and resets of impacts, sticking and sliding on a
bit vector), each case N decoupled copies that differ, every copy against its own independent
solution (never against jounce):

  drop N     N masses, each on a spring k over a rigid floor with restitution 0.5 and the
             preload P (zeno_drop.py's model), released from rest at x0_i = 0.1 + 0.003 i m
             (2 bits each: 16 -> 32 bits, 32 -> 64, 100 -> 200). zeno_drop.py's closed form of
             each copy: every impact time and the accumulation time within 1e-9 s, then held
             on the floor (x = 0, at rest, code 3 at the end, no further event).
  coulomb N  N masses on springs k_i = 4 pi^2 (1 + 0.02 i) with dry friction F = 1 N,
             F_s = 1.5 N from rest at A0_i = 0.3 + 0.01 i m: the turning points are
             x_n = (-1)^n (A0 - 2 n F / k) at t_n = n pi / w, and the motion sticks at the
             first with k |x_n| <= F_s (code 2 at the end) and stays there: every turning
             time within 1e-9 s and the final position within 1e-9 m.
  skyhook N  N quarter cars with the on-off skyhook damper (3 guards each: 11 -> 33 guards)
             side by side on the same road, semiactive_road.py's (jounce's ISO 8608 class C
             road as a file road), started with different velocities: each car against
             semiactive_road.py's exact solution (a matrix exponential per piece, sliding on
             W = 0 included), over 1 s: 1e-7 m at every output point, every switch of its
             damper's guards within 1e-8 s, in the same number. (The reference samples each
             guard every 0.25 ms, exact_hybrid.H_SAMPLE, and misses a crossing and its return
             closer together than that: with the wheels started at X2_DOT0 (1 - 0.05 i)
             instead, car 3's W grazes zero for 87 us at 0.2496 s, which jounce resolves and
             the reference finds only when sampled every 1e-5 s; these starts have none.)

usage: wide_hybrid.py JOUNCE ROAD_DUMP [CASE N ...]   (default: drop 16 drop 32 drop 100
       coulomb 16 skyhook 11)
"""
import math
import os
import sys
import tempfile

import numpy as np

import exact_hybrid
import peer_run
import semiactive_road
import zeno_drop

TOL_T = 1e-9


def run_copies(jounce, tmp, name, elements, x0, t_end):
    """simulate of the copies, unit masses x0, x1, ... each on its own element to ground
    (elements: the keys of each after its `between`), released from rest at x0, at rtol
    1e-12, atol 1e-13: the summary, the trajectory, the events and each item's two-bit code
    in the final branch (the items' bits follow no others here); the summary is None on
    failure."""
    model = peer_run.network([("x%d" % i, 1) for i in range(len(x0))],
                             [(e % i, "between = x%d ground; " % i + keys)
                              for i, (e, keys) in enumerate(elements)])
    args = ["--model", write(os.path.join(tmp, name), model), "--t-end", repr(t_end), "--rtol",
            "1e-12", "--atol", "1e-13"]
    for i, val in enumerate(x0):
        args += ["--ic", "x%d=%r" % (i, val)]
    summary, rows, evs = peer_run.simulate_json(jounce, args, tmp)
    if summary is None:
        return None, None, None, None
    evs = [(float(r["t"]), r["guard"]) for r in evs]
    b = summary["final_branch"]
    v = int(b, 16) if isinstance(b, str) else int(b)
    return summary, rows, evs, [(v >> (2 * i)) & 3 for i in range(len(x0))]


def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


def case_drop(jounce, n, tmp):
    floor = ("f%d", "k1 = %r; gap_compression = 0; restitution = %r; stop_preload = %r"
             % (zeno_drop.K, zeno_drop.E, zeno_drop.P))
    x0 = [0.1 + 0.003 * i for i in range(n)]
    forms = [zeno_drop.closed_form(10 ** 6, x) for x in x0]
    summary, rows, evs, final = run_copies(jounce, tmp, "drop.ini", [floor] * n, x0,
                                           round(max(t for _, t in forms) + 0.05, 2))
    if summary is None:
        return False
    worst, bad = 0.0, []
    for i in range(n):
        impacts, t_inf = forms[i]
        seen = [t for t, g in evs if g == "f%d_stop" % i]
        other = [t for t, g in evs if g == "f%d_stop_rebound" % i]
        # the bounces, the landing that starts the last flight, the landing of that one
        expect = impacts[:len(seen) - 1] + [t_inf]
        errs = [abs(a - b) for a, b in zip(seen, expect)]
        worst = max([worst] + errs)
        rest = [r for r in rows if float(r["t"]) > t_inf + 1e-6]
        off = max([abs(float(r["x%d" % i])) + abs(float(r["x%d_dot" % i])) for r in rest] or [0])
        if len(seen) < 6 or max(errs) > TOL_T or other or final[i] != 3 or off > 1e-12:
            bad.append(i)
    print("drop %d (%d bits): %d impacts, worst |t - closed form| %.2g s, copies wrong: %s"
          % (n, 2 * n, len(evs), worst, bad or "none"))
    return not bad


def coulomb_form(k, A0, F=1.0, Fs=1.5, m=1.0):
    """The turning times, the position where it sticks (the last turning point)."""
    w, times, n = math.sqrt(k / m), [], 0
    while True:
        n += 1
        x = (-1) ** n * (A0 - 2 * n * F / k)
        times.append(n * math.pi / w)
        if k * abs(x) <= Fs:
            return times, x


def case_coulomb(jounce, n, tmp):
    ks = [4 * math.pi ** 2 * (1 + 0.02 * i) for i in range(n)]
    a0 = [0.3 + 0.01 * i for i in range(n)]
    forms = [coulomb_form(k, a) for k, a in zip(ks, a0)]
    springs = [("s%d", "k1 = %r; friction = 1; friction_static = 1.5" % k) for k in ks]
    summary, _, evs, final = run_copies(jounce, tmp, "coulomb.ini", springs, a0,
                                        round(max(t[-1] for t, _ in forms) + 0.5, 1))
    if summary is None:
        return False
    worst, bad = 0.0, []
    for i in range(n):
        times, x_stuck = forms[i]
        seen = [t for t, g in evs if g.startswith("s%d_friction" % i)]
        errs = [abs(a - b) for a, b in zip(seen, times)] or [1.0]
        worst = max([worst] + errs)
        x_end = summary["final_state"]["x%d" % i]
        if (len(seen) != len(times) or max(errs) > TOL_T or final[i] != 2 or
                abs(x_end - x_stuck) > 1e-9 or summary["final_state"]["x%d_dot" % i] != 0):
            bad.append(i)
    print("coulomb %d (%d bits): %d turning points, worst |t - closed form| %.2g s, copies "
          "wrong: %s" % (n, 2 * n, len(evs), worst, bad or "none"))
    return not bad


def case_skyhook(jounce, dump, n, tmp):
    sa = semiactive_road
    exact_hybrid.T_END = 1.0  # the copies run 1 s (the reference is the costly part)
    exact_hybrid.GRID = np.round(np.arange(0, exact_hybrid.T_END + 1e-9, 0.01), 9)
    ks, kr, road_path, _ = exact_hybrid.road(dump, tmp)
    model = "[model]\ntype = network\n"
    ics = {}
    for i in range(n):
        model += ("[mass.b%d]\nmass = %r\n[mass.w%d]\nmass = %r\n[element.d%d]\nbetween = b%d w%d\n"
                  "k1 = %r\ndamper = skyhook\nc_min = %r\nc_max = %r\nreference = b%d\n"
                  "[element.t%d]\nbetween = w%d road\nk1 = %r\n"
                  % (i, sa.M, i, sa.m, i, i, i, sa.K, sa.C_MIN, sa.C_MAX, i, i, i, sa.KT))
        ics["b%d_dot" % i] = sa.X1_DOT0 * (1 + 0.1 * i)
        ics["w%d_dot" % i] = sa.X2_DOT0 * (1 + 0.05 * i)
    rows, evs = exact_hybrid.run_jounce(jounce, write(os.path.join(tmp, "sky.ini"), model),
                                        road_path, tmp, "auto", ics)
    if rows is None:
        return False
    worst_x, worst_t, bad, total = 0.0, 0.0, [], 0
    for i in range(n):
        y0 = [0.0, 0.0, ics["b%d_dot" % i], ics["w%d_dot" % i]]
        ref, switches = sa.reference(ks, kr, sa.OnOff(sa.ROW_BODY), y0)
        err, seen = peer_run.max_error(rows, ref, ("b%d" % i, "w%d" % i))
        mine = [t for t, g in evs if g == "d%d" % i or g.startswith("d%d_" % i)]
        total += len(switches)
        terr = max([abs(a - b) for a, b in zip(mine, switches)] or [0.0])
        worst_x, worst_t = max(worst_x, err), max(worst_t, terr)
        if (err > sa.TOL_X or seen != len(exact_hybrid.GRID) or len(mine) != len(switches) or
                terr > sa.TOL_T or len(switches) < 5):
            bad.append(i)
            print("  car %d: %d switches, reference %d; first differing: %s" % (
                i, len(mine), len(switches),
                next(((a, b) for a, b in zip(mine, switches) if abs(a - b) > sa.TOL_T), None)))
    slides = sum(1 for _, g in evs if g.endswith("_slide"))
    print("skyhook %d (%d guards): %d switches (%d slide ends), references %d; worst |x - ref| "
          "%.2g m, |t - ref| %.2g s, copies wrong: %s"
          % (n, 3 * n, len(evs), slides, total, worst_x, worst_t, bad or "none"))
    return not bad


def main():
    jounce, dump = sys.argv[1], sys.argv[2]
    args = sys.argv[3:] or ["drop", "16", "drop", "32", "drop", "100", "coulomb", "16",
                            "skyhook", "11"]
    fails = 0
    for name, n in zip(args[::2], args[1::2]):
        with tempfile.TemporaryDirectory() as tmp:
            if name == "skyhook":
                ok = case_skyhook(jounce, dump, int(n), tmp)
            else:
                ok = {"drop": case_drop, "coulomb": case_coulomb}[name](jounce, int(n), tmp)
        fails += not ok
    return peer_run.verdict("wide_hybrid", fails)


if __name__ == "__main__":
    sys.exit(main())
