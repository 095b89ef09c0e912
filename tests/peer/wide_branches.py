#!/usr/bin/python3
"""Every command at 31, 64 and 200 piecewise dampers (wide branches, beyond an int mask).

A network of three masses (a, b, c) on springs, with N piecewise-linear dampers in parallel on
three pairs (a-b, b-c, a-ground), each with its own coefficients, so that N guards give N
branch bits. Everything jounce says is checked against what is computed here from the model's
parameters, with NumPy and SciPy, never from jounce's output:
  modes --damped --branch B: the eigenvalues of the branch's state matrix (numpy.linalg.eig);
  nnm --branch B (graph): the frequency and the linear terms of the slave series, the real
    invariant plane of the eigenpair written over the master, S1 = W R^-1; the same for every
    entry of nnm --all-branches --branches B1,B2,B3 (and the entries' branches, in order);
  nnm --method parametrisation: the frequency and the degree-1 term, phi / (2 phi_master);
  simulate: the final state against solve_ivp (DOP853, rtol 1e-12) of the same piecewise
    right-hand side (continuous: a damper's force vanishes at V = 0), and the branch it
    reports at the end against the signs of the dampers' V there;
  simulate --events --out: every instant of the events CSV against the crossings of solve_ivp's
    events on the three pairs' V, the guards named at it against the dampers of the pairs that
    cross there, its from and to as --branch writes them (a number below 2^30, 0x... beyond),
    to = from with exactly the named guards' bits toggled (rising sets, falling clears) and
    against the signs of the pairs' V just after, each to the next instant's from (the first
    from the JSON's initial branch, the last to its final one), and the trajectory's mode
    column, row by row, the branch of the last instant at or before the row;
  compare: its linearised twin (mean damping, springs linear) against solve_ivp of that ODE,
    and its mode column at the end against the signs of the dampers' V of solve_ivp's state;
  sweep: each row's final-state norm against solve_ivp from that start;
  skeleton --method harmonic: at small amplitude, the undamped linear frequency;
  settle: its start branch against the signs of the dampers' V at its start state, and every
    switch (time and the branch after it) against the crossings of solve_ivp's events on the
    three pairs' V from that start;
  rom: on the same network with linear springs, where NNM 1 of a branch is exactly the plane
    of its eigenpair (S1 = W R^-1 as above), against a reduced model written here: the 2x2
    restriction of each branch's state matrix to its plane, switched where a pair's V on the
    plane changes sign, started in the branch the start rule leads to from branch 0; its
    start branch, switch count and times and the master's path on the grid.
  frc --method rom (a force on a, the linear-spring network, master b): at every ROM point,
    the forced reduced model written here -- on each branch's eigenplane (S1 as for rom), the
    2x2 restriction of the state matrix plus the force projected onto the plane along the
    other modes (P = (L S1)^-1 L, L the real and imaginary parts of the mode's left
    eigenvector), switched where a pair's V on the plane changes sign -- integrated over one
    period from jounce's (x_b, v_b): it returns, its peak-to-peak of b is jounce's, jounce's
    full state at t = 0 is S1 (x_b, v_b) on the start branch, and at the first point the two
    multipliers are those of a central-difference monodromy of that integration.
  frc (shooting, a force F sin(2 pi f t) on a, a short range near the first resonance): at
    each point the orbit by an integration here of the same forced piecewise right-hand side
    over one period from jounce's start state, segment by segment between the pairs' switches
    (solve_ivp events, DOP853, rtol 1e-13): the end state returns to the start, the
    peak-to-peak of a (its extremes where a' = 0, a switch of the a-ground pair) is jounce's
    amplitude, and at the first point the Floquet multipliers are the eigenvalues of a
    central-difference monodromy of that integration.
Branches B: 0 (all in compression), every bit set (all in rebound), and a mixed mask, written
as 0x... (bit j = guard j).
Usage: wide_branches.py PATH/TO/jounce
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.integrate import solve_ivp

J = sys.argv[1]
MASS = {"a": 2.0, "b": 1.0, "c": 1.5}
NAMES = ["a", "b", "c"]
SPRINGS = [("ga", "a", None, 1000.0, 1e5), ("ab", "a", "b", 500.0, 0.0),
           ("bc", "b", "c", 800.0, 0.0), ("cg", "c", None, 600.0, 0.0)]
PAIRS = [("a", "b"), ("b", "c"), ("a", None)]
failures = []
passes = 0


def check(ok, what):
    global passes
    if ok:
        passes += 1
    else:
        failures.append(what)
        print("FAIL", what)


def dampers(N):
    return [(PAIRS[i % 3], 0.05 + 0.001 * i, 0.15 + 0.002 * i) for i in range(N)]


def write_model(N, path, linear=False):
    L = ["[model]", "type = network"]
    for m in NAMES:
        L += ["[mass.%s]" % m, "mass = %r" % MASS[m]]
    for name, p, q, k1, k3 in SPRINGS:
        L += ["[element.%s]" % name, "between = %s %s" % (p, q or "ground"), "k1 = %r" % k1]
        if k3 and not linear:
            L.append("k3 = %r" % k3)
    for i, ((p, q), cc, cr) in enumerate(dampers(N)):
        L += ["[element.d%d]" % i, "between = %s %s" % (p, q or "ground"),
              "damper = piecewise-linear", "c1_compression = %r" % cc, "c1_rebound = %r" % cr]
    open(path, "w").write("\n".join(L) + "\n")


def row(p, q):
    b = np.zeros(3)
    b[NAMES.index(p)] = 1.0
    if q:
        b[NAMES.index(q)] = -1.0
    return b


def matrices(N, bits, linear=False):
    """K (linear springs) and C of the branch (bits[i]: damper i in rebound); or the twin."""
    K = np.zeros((3, 3))
    C = np.zeros((3, 3))
    for _, p, q, k1, _ in SPRINGS:
        b = row(p, q)
        K += k1 * np.outer(b, b)
    for i, ((p, q), cc, cr) in enumerate(dampers(N)):
        b = row(p, q)
        c = 0.5 * (cc + cr) if linear else (cr if bits[i] else cc)
        C += c * np.outer(b, b)
    return K, C


def state_matrix(K, C):
    M = np.diag([MASS[m] for m in NAMES])
    Mi = np.linalg.inv(M)
    return np.block([[np.zeros((3, 3)), np.eye(3)], [-Mi @ K, -Mi @ C]])


def rhs(N, linear=False):
    D = dampers(N)
    B = np.array([row(p, q) for (p, q), _, _ in D])
    cc = np.array([d[1] for d in D])
    cr = np.array([d[2] for d in D])
    cm = 0.5 * (cc + cr)
    Bs = np.array([row(p, q) for _, p, q, _, _ in SPRINGS])
    k1 = np.array([s[3] for s in SPRINGS])
    k3 = np.zeros(len(SPRINGS)) if linear else np.array([s[4] for s in SPRINGS])
    m = np.array([MASS[n] for n in NAMES])

    def f(t, y):
        x, v = y[:3], y[3:]
        U = Bs @ x
        V = B @ v
        Fs = k1 * U + k3 * U ** 3
        Fd = (cm if linear else np.where(V >= 0, cr, cc)) * V
        a = -(Bs.T @ Fs + B.T @ Fd) / m
        return np.concatenate([v, a])
    return f, B


def reference(N, y0, t_end, linear=False):
    f, _ = rhs(N, linear)
    sol = solve_ivp(f, (0, t_end), y0, method="DOP853", rtol=1e-12, atol=1e-14)
    return sol.y[:, -1]


def run(*args, expect=0):
    p = subprocess.run([J] + [str(a) for a in args], capture_output=True, text=True)
    if p.returncode != expect:
        failures.append("%s: exit %d (%s)" % (" ".join(map(str, args)), p.returncode,
                                                p.stderr.strip()))
        print("FAIL", failures[-1])
        return None
    return p


def hexmask(bits):
    v = sum(1 << i for i, b in enumerate(bits) if b)
    return "0x%x" % v if v else "0"


def json_branch(bits):
    """A branch as the JSON holds it: a number below 2^30, else the 0x text."""
    v = sum(1 << i for i, b in enumerate(bits) if b)
    return v if v < 2 ** 30 else "0x%x" % v


def bits_of(json_branch_value, N):
    """The bits (list of N 0/1) of a branch as the JSON writes it."""
    v = json_branch_value
    if isinstance(v, str):
        v = int(v, 16) if v.startswith("0x") else int(v)
    return [(v >> i) & 1 for i in range(N)]


def pair_signs_to_bits(N, signs):
    """Every damper's bit from the sign of its pair's V (1 where V >= 0)."""
    return [int(signs[i % 3]) for i in range(N)]


def pair_rows():
    return np.array([row(p, q) for p, q in PAIRS])


def branch_name(v):
    """A branch as --branch takes it and jounce writes it: the number below 2^30, else 0x..."""
    return str(v) if v < 2 ** 30 else "0x%x" % v


def check_events(N, model, tmp):
    ev, tr = os.path.join(tmp, "ev.csv"), os.path.join(tmp, "tr.csv")
    p = run("simulate", "--model", model, "--ic", "a=0.1", "--t-end", 1, "--events", ev, "--out",
            tr, "--json")
    if not p:
        return
    js = json.loads(p.stdout)
    rows = [l.strip().split(",") for l in open(ev)][1:]
    instants, split = [], 0  # (t, from, to, {guard index: direction}), one per switch
    for t, guard, direction, fr, to in rows:
        if not instants or float(t) != instants[-1][0]:
            instants.append((float(t), fr, to, {}))
        split += fr != instants[-1][1] or to != instants[-1][2]
        instants[-1][3][int(guard[1:])] = direction
    check(split == 0, "N=%d events: %d rows whose from, to differ from their instant's" % (N, split))
    texts = [x for _, fr, to, _ in instants for x in (fr, to)]
    named = all(x == branch_name(int(x, 0)) for x in texts)
    check(named and any(x.startswith("0x") for x in texts),
          "N=%d events: from and to written as --branch takes them" % N)
    if not named:
        return
    f, _ = rhs(N)
    P = pair_rows()
    sol = solve_ivp(f, (0, 1), np.array([0.1, 0, 0, 0, 0, 0]), method="DOP853", rtol=1e-12,
                    atol=1e-14, events=[lambda t, y, r=r: r @ y[3:] for r in P], dense_output=True)
    cross = sorted((t, k) for k, te in enumerate(sol.t_events) for t in te if t > 0)
    times = sorted(set(round(t, 7) for t, _ in cross))
    check(len(instants) == len(times) and len(times) > 5 and
          all(abs(a[0] - b) < 1e-7 for a, b in zip(instants, times)),
          "N=%d events: %d instants vs %d crossing instants of SciPy" % (N, len(instants),
                                                                       len(times)))
    prev = js["initial_branch"]
    for t, fr, to, fired in instants:
        a, b = int(fr, 0), int(to, 0)
        flips = sum(1 << j for j in fired)
        dirs_ok = all(((b >> j) & 1) == (d == "rising") for j, d in fired.items())
        pairs = {k for tc, k in cross if abs(tc - t) < 1e-7}
        want = {j for j in range(N) if j % 3 in pairs}
        signs = P @ sol.sol(t + 1e-7)[3:] >= 0
        check(fr == branch_name(int(str(prev), 0)) and b == a ^ flips and dirs_ok and
              set(fired) == want and bits_of(b, N) == pair_signs_to_bits(N, signs),
              "N=%d events at t = %.9g: %s -> %s with guards %s" % (N, t, fr, to, sorted(fired)))
        prev = to
    check(str(prev) == str(js["final_branch"]) or int(str(prev), 0) == js["final_branch"],
          "N=%d events: the last to %s vs the final branch %s" % (N, prev, js["final_branch"]))
    head, bad, k, mode = None, 0, 0, str(js["initial_branch"])
    for line in open(tr):
        r = line.strip().split(",")
        if head is None:
            head = r
            continue
        t = float(r[0])
        while k < len(instants) and instants[k][0] <= t:
            mode = instants[k][2]
            k += 1
        bad += r[head.index("mode")] != branch_name(int(mode, 0))
    check(bad == 0, "N=%d trajectory: %d rows whose mode is not the branch of the events" % (N, bad))


def check_settle(N, model, tmp):
    js_path, csv = os.path.join(tmp, "st.json"), os.path.join(tmp, "st.csv")
    if not run("settle", "--model", model, "--nnm", 1, "--amp", 0.05, "--t-end", 0.5,
               "--json", js_path, "--out", csv):
        return
    js = json.load(open(js_path))
    head = open(csv).readline().strip().split(",")
    first = open(csv).readlines()[1].strip().split(",")
    col = {k: float(x) for k, x in zip(head, first) if k != "mode"}
    y0 = np.array([col["a"], col["u"], col["c"], col["a_dot"], col["v"], col["c_dot"]])
    P = pair_rows()
    V0 = P @ y0[3:]
    check(np.all(V0 != 0) and bits_of(js["initial_branch"], N) == pair_signs_to_bits(N, V0 >= 0),
          "N=%d settle: start branch %s vs the signs of V %s" % (N, js["initial_branch"], V0))
    f, _ = rhs(N)
    evs = [lambda t, y, r=r: r @ y[3:] for r in P]
    sol = solve_ivp(f, (0, 0.5), y0, method="DOP853", rtol=1e-12, atol=1e-14, events=evs,
                    dense_output=True)
    cross = sorted(t for te in sol.t_events for t in te if t > 0)
    got = [sw["t"] for sw in js["switches"]]
    err = max([abs(a - b) for a, b in zip(got, cross)] or [0.0])
    bits_ok = all(bits_of(sw["to"], N) ==
                  pair_signs_to_bits(N, P @ sol.sol(sw["t"] + 1e-7)[3:] >= 0)
                  for sw in js["switches"])
    check(len(got) == len(cross) and len(got) > 2 and err < 1e-7 and bits_ok,
          "N=%d settle: %d switches vs %d crossings, times off by %g, branches %s"
          % (N, len(got), len(cross), err, "ok" if bits_ok else "differ"))


FRC_FORCE = 20.0  # N on mass a
FRC_FREQ = "2.1:2.4"  # Hz, below and at the first resonance (2.16 Hz at 20 N)


def forced_period(N, fhz, y0):
    """y(1/f) from y0 under FRC_FORCE sin(2 pi f t) on a, integrated between the pairs' switches
    (terminal events, the pair's side flipped there); the peak-to-peak of a over the period; the
    number of switches."""
    D = dampers(N)
    Bd = np.array([row(p, q) for (p, q), _, _ in D])
    cc, cr = np.array([d[1] for d in D]), np.array([d[2] for d in D])
    Bs = np.array([row(p, q) for _, p, q, _, _ in SPRINGS])
    k1, k3 = np.array([s[3] for s in SPRINGS]), np.array([s[4] for s in SPRINGS])
    m = np.array([MASS[n] for n in NAMES])
    P, pair_of, w, T = pair_rows(), np.arange(N) % 3, 2 * np.pi * fhz, 1.0 / fhz

    def flow(side):
        c = np.where(side[pair_of], cr, cc)

        def f(t, y):
            U = Bs @ y[:3]
            a = -(Bs.T @ (k1 * U + k3 * U ** 3) + Bd.T @ (c * (Bd @ y[3:]))) / m
            a[0] += FRC_FORCE * np.sin(w * t) / m[0]
            return np.concatenate([y[3:], a])
        return f

    side = P @ y0[3:] >= 0
    t, y, switches = 0.0, np.array(y0, float), 0
    lo = hi = y[0]
    while True:
        evs = []
        for k in range(3):
            g = (lambda tt, yy, k=k: P[k] @ yy[3:])
            g.terminal, g.direction = True, (-1 if side[k] else 1)
            evs.append(g)
        evs.append(lambda tt, yy: yy[3])  # the extremes of a
        sol = solve_ivp(flow(side), (t, T), y, method="DOP853", rtol=1e-13, atol=1e-15,
                        events=evs)
        for ye in sol.y_events[3]:
            lo, hi = min(lo, ye[0]), max(hi, ye[0])
        t, y = sol.t[-1], sol.y[:, -1]
        lo, hi = min(lo, y[0]), max(hi, y[0])  # a switch of the a-ground pair is an extreme
        fired = [k for k in range(3) if len(sol.t_events[k])]
        if sol.status != 1 or not fired:
            return y, hi - lo, switches
        switches += 1
        for k in fired:
            side[k] = not side[k]


def forced_rom_period(N, fhz, w0):
    """The forced reduced model over (x_b, v_b) on the branches' eigenplanes, from w0 over one
    period of FRC_FORCE sin(2 pi f t) on a: w(1/f), the peak-to-peak of x_b, the switches, and
    the start branch (jounce rom's start beyond 12 guards: the branch the point on the
    all-compression plane is in)."""
    P, w, T = pair_rows(), 2 * np.pi * fhz, 1.0 / fhz
    start = tuple(bool(x) for x in P @ (eigenplane(N, (False,) * 3)[0] @ w0)[3:] >= 0)
    side, t, u, switches = list(start), 0.0, np.array(w0, float), 0
    lo = hi = u[0]
    while True:
        S1, R, Pr = eigenplane(N, side)
        force = Pr[:, 3] * FRC_FORCE / MASS["a"]
        evs = []
        for k in range(3):
            g = (lambda tt, ww, k=k, S1=S1: P[k] @ (S1 @ ww)[3:])
            g.terminal, g.direction = True, (-1 if side[k] else 1)
            evs.append(g)
        # the extremes of x_b, where x_b' = v_b + (P force)_x vanishes
        evs.append(lambda tt, ww: (R @ ww)[0] + force[0] * np.sin(w * tt))
        sol = solve_ivp(lambda tt, ww: R @ ww + force * np.sin(w * tt), (t, T), u,
                        method="DOP853", rtol=1e-13, atol=1e-15, events=evs)
        for ue in sol.y_events[3]:
            lo, hi = min(lo, ue[0]), max(hi, ue[0])
        t, u = sol.t[-1], sol.y[:, -1]
        fired = [k for k in range(3) if len(sol.t_events[k])]
        if sol.status != 1 or not fired:
            return u, hi - lo, switches, start
        switches += 1
        for k in fired:
            side[k] = not side[k]


def check_frc_rom(N, tmp):
    model = os.path.join(tmp, "wf%d.ini" % N)
    write_model(N, model, linear=True)
    csv, js_path = os.path.join(tmp, "fr.csv"), os.path.join(tmp, "fr.json")
    if not run("frc", "--model", model, "--force", "mass=a,amplitude=%r" % FRC_FORCE, "--freq",
               "2.5:2.7", "--points", 3, "--coord", "b", "--method", "rom", "--out", csv,
               "--json", js_path):
        return
    rows = [l.strip().split(",") for l in open(csv)]
    head = rows[0]
    rows = [r for r in rows[1:] if r[head.index("method")] == "rom"]
    pts = [p for p in json.load(open(js_path))["points"] if p["method"] == "rom"]
    check(len(rows) == 3 and len(pts) == 3, "N=%d frc rom: %d points" % (N, len(pts)))
    for i, (r, p) in enumerate(zip(rows, pts)):
        fhz = float(r[0])
        y0 = np.array([float(r[head.index("y0_" + k)]) for k in
                       ["a", "b", "c", "a_dot", "b_dot", "c_dot"]])
        w0 = y0[[1, 4]]
        wT, ptp, nsw, start = forced_rom_period(N, fhz, w0)
        back = np.max(np.abs(wT - w0)) / np.max(np.abs(w0))
        amp = abs(ptp - p["amplitude"]) / ptp
        lift = np.max(np.abs(eigenplane(N, start)[0] @ w0 - y0)) / np.max(np.abs(y0))
        check(nsw >= 6 and back < 1e-8 and amp < 1e-8 and lift < 1e-9,
              "N=%d frc rom at %.6g Hz: %d switches, returns to %.2g, amplitude off by %.2g, "
              "y0 off the eigenplane by %.2g" % (N, fhz, nsw, back, amp, lift))
        if i:
            continue
        h, M = 1e-5 * np.abs(w0), np.zeros((2, 2))
        for j in range(2):
            e = np.zeros(2)
            e[j] = h[j]
            M[:, j] = (forced_rom_period(N, fhz, w0 + e)[0] -
                       forced_rom_period(N, fhz, w0 - e)[0]) / (2 * h[j])
        lam = np.linalg.eigvals(M)
        mu = [complex(*z) for z in p["multipliers"]]
        err = max(min(abs(lam - z)) for z in mu)
        check(len(mu) == 2 and err < 1e-6,
              "N=%d frc rom at %.6g Hz: multipliers %s off the finite-difference monodromy's %s "
              "by %.2g" % (N, fhz, mu, lam, err))


def check_frc(N, model, tmp):
    csv, js_path = os.path.join(tmp, "f.csv"), os.path.join(tmp, "f.json")
    if not run("frc", "--model", model, "--force", "mass=a,amplitude=%r" % FRC_FORCE, "--freq",
               FRC_FREQ, "--points", 3, "--out", csv, "--json", js_path):
        return
    rows = [l.strip().split(",") for l in open(csv)]
    head, pts = rows[0], json.load(open(js_path))["points"]
    check(len(rows) == 4 and len(pts) == 3, "N=%d frc: %d points" % (N, len(pts)))
    for i, (r, p) in enumerate(zip(rows[1:], pts)):
        fhz = float(r[0])
        y0 = np.array([float(r[head.index("y0_" + k)]) for k in
                       ["a", "b", "c", "a_dot", "b_dot", "c_dot"]])
        yT, ptp, nsw = forced_period(N, fhz, y0)
        back = np.max(np.abs(yT - y0))
        amp = abs(ptp - p["amplitude"]) / ptp
        check(nsw >= 6 and back < 1e-8 and amp < 1e-8,
              "N=%d frc at %.6g Hz: %d switches, the period returns to %.2g, amplitude off by %.2g"
              % (N, fhz, nsw, back, amp))
        if i:
            continue
        h, M = 1e-6, np.zeros((6, 6))
        for j in range(6):
            e = np.zeros(6)
            e[j] = h
            M[:, j] = (forced_period(N, fhz, y0 + e)[0] - forced_period(N, fhz, y0 - e)[0]) / (2 * h)
        lam = np.linalg.eigvals(M)
        mu = [complex(*z) for z in p["multipliers"]]
        near = [int(np.argmin(np.abs(lam - z))) for z in mu]
        err = max(abs(lam[k] - z) for k, z in zip(near, mu))
        check(len(mu) == 6 and sorted(near) == list(range(6)) and err < 1e-6 and
              abs(p["floquet_max"] - max(abs(lam))) < 1e-6 and p["stable"],
              "N=%d frc at %.6g Hz: multipliers off the finite-difference monodromy's by %.2g"
              % (N, fhz, err))


def eigenplane(N, signs):
    """NNM 1 of the branch (its pairs' signs) with linear springs: its eigenplane over master b,
    S1 (the state over (x_b, v_b)); the reduced matrix R; and P, the projection onto the plane
    along the other modes (rows spanning the mode's left eigenvector, P S1 = I)."""
    K, C = matrices(N, pair_signs_to_bits(N, signs))
    A = state_matrix(K, C)
    lam, vec = np.linalg.eig(A)
    j = min((i for i in range(6) if lam[i].imag > 0), key=lambda i: abs(lam[i]))
    W = np.column_stack([vec[:, j].real, vec[:, j].imag])
    S1 = W @ np.linalg.inv(W[[1, 4], :])
    left = np.linalg.inv(vec)[j]
    L = np.vstack([left.real, left.imag])
    return S1, (A @ S1)[[1, 4], :], np.linalg.solve(L @ S1, L)


def linear_rom(N, amp, t_end, grid):
    """NNM 1 of each branch is its eigenplane: the reduced model over master b, written here."""
    P = pair_rows()

    def plane(signs):
        return eigenplane(N, signs)[:2]

    def enters(signs, w):
        return tuple(bool(x) for x in (P @ (plane(signs)[0] @ w)[3:] >= 0))

    w0 = np.array([amp, 0.0])
    b, seen = (False, False, False), []
    while b not in seen and enters(b, w0) != b:
        seen.append(b)
        b = enters(b, w0)
    start = b
    t, w, ts, us = 0.0, w0, [], []
    switches = []
    while t < t_end:
        S1, R = plane(b)
        evs = []
        for k in range(3):
            def g(tt, ww, k=k, S1=S1):
                return P[k] @ (S1 @ ww)[3:]
            g.terminal = True
            g.direction = -1 if b[k] else 1
            evs.append(g)
        seg = solve_ivp(lambda tt, ww: R @ ww, (t, t_end), w, method="DOP853", rtol=1e-12,
                        atol=1e-14, events=evs, dense_output=True)
        t1 = seg.t[-1]
        for tg in grid:
            if t <= tg <= t1 and (not ts or tg > ts[-1]):
                ts.append(tg)
                us.append(seg.sol(tg)[0])
        fired = [k for k in range(3) if len(seg.t_events[k])]
        t, w = t1, seg.y[:, -1]
        if not fired or t >= t_end:
            break
        b = tuple(not b[k] if k in fired else b[k] for k in range(3))
        switches.append(t)
    return start, switches, np.array(ts), np.array(us)


def check_rom(N, tmp):
    model = os.path.join(tmp, "wl%d.ini" % N)
    write_model(N, model, linear=True)
    js_path, csv = os.path.join(tmp, "r.json"), os.path.join(tmp, "r.csv")
    if not run("rom", "--model", model, "--nnm", 1, "--master", "b", "--amp", 0.05, "--t-end",
               1, "--json", js_path, "--out", csv):
        return
    js = json.load(open(js_path))
    rows = [l.strip().split(",") for l in open(csv)]
    head = rows[0]
    t = np.array([float(r[0]) for r in rows[1:]])
    u = np.array([float(r[head.index("u")]) for r in rows[1:]])
    start, switches, ts, us = linear_rom(N, 0.05, 1.0, t)
    sb = js["start_branch"]
    want = pair_signs_to_bits(N, start)
    check(bits_of(sb, N) == want, "N=%d rom: start branch %s" % (N, sb))
    check(js["reduced"]["switches"] == len(switches),
          "N=%d rom: %d switches, the reduced model here %d" % (N, js["reduced"]["switches"],
                                                                len(switches)))
    err = np.max(np.abs(np.interp(ts, t, u) - us)) if len(ts) else 1.0
    check(len(ts) > 100 and err < 1e-6, "N=%d rom: the master's path off by %g" % (N, err))


def check_graph(js, phi, lam1, what):
    """An NNM object (graph method, master b) against the branch's eigenpair: its frequency, and
    its linear terms against the real invariant plane written over the master, S1 = W R^-1."""
    check(abs(js["frequency_hz"] - abs(lam1) / (2 * np.pi)) < 1e-9 * abs(lam1),
          "%s: frequency" % what)
    W = np.column_stack([phi.real, phi.imag])  # state components x, x'
    R = W[[1, 4], :]
    S1 = W @ np.linalg.inv(R)
    err = 0.0
    for sl in js["slaves"]:
        i = NAMES.index(sl["name"])
        for key, comp in (("X", i), ("Y", 3 + i)):
            terms = {(t[0], t[1]): t[2] for t in sl[key]}
            err = max(err, abs(terms[(1, 0)] - S1[comp, 0]), abs(terms[(0, 1)] - S1[comp, 1]))
    check(err < 1e-8, "%s: linear terms (err %g)" % (what, err))


def by_modulus(lams):
    return sorted(lams, key=lambda z: (abs(z), -z.imag))


def main():
    tmp = tempfile.mkdtemp()
    for N in (31, 64, 200):
        model = os.path.join(tmp, "w%d.ini" % N)
        write_model(N, model)
        rng = np.random.default_rng(N)
        masks = [[0] * N, [1] * N, list(rng.integers(0, 2, N))]
        linear = {}  # branch text -> (eigenvector, eigenvalue) of NNM 1
        for bits in masks:
            B = hexmask(bits)
            K, C = matrices(N, bits)
            A = state_matrix(K, C)
            lam, vec = np.linalg.eig(A)
            # modes --damped
            p = run("modes", "--model", model, "--damped", "--branch", B, "--json")
            if p:
                js = json.loads(p.stdout)
                got = by_modulus([complex(m["lambda_re"], m["lambda_im"]) for m in js["modes"]])
                want = by_modulus([z for z in lam if z.imag >= 0])
                check(len(got) == len(want) and
                      max(abs(g - w) / abs(w) for g, w in zip(got, want)) < 1e-9,
                      "N=%d modes --branch %s: eigenvalues" % (N, B))
                check(js["branch"] == json_branch(bits),
                      "N=%d modes --branch %s: the branch in the JSON" % (N, B))
            # NNM 1, the graph method over master b
            j1 = min((i for i in range(6) if lam[i].imag > 0), key=lambda i: abs(lam[i]))
            phi, lam1 = vec[:, j1], lam[j1]
            out = os.path.join(tmp, "n.json")
            linear[B] = (phi, lam1)
            if run("nnm", "--model", model, "--nnm", 1, "--branch", B, "--order", 5,
                   "--master", "b", "--json", out):
                check_graph(json.load(open(out)), phi, lam1, "N=%d nnm --branch %s" % (N, B))
            # the parametrisation: frequency and W_10 = phi / (2 phi_b)
            if run("nnm", "--model", model, "--nnm", 1, "--branch", B, "--order", 3,
                   "--method", "parametrisation", "--master", "b", "--json", out):
                js = json.load(open(out))
                w10 = phi / (2 * phi[1])
                err = 0.0
                for sl in js["W"]:
                    i = NAMES.index(sl["name"])
                    for key, comp in (("X", i), ("Y", 3 + i)):
                        t = [t for t in sl[key] if t[0] == 1 and t[1] == 0][0]
                        err = max(err, abs(complex(t[2], t[3]) - w10[comp]) / abs(w10[comp]))
                check(abs(js["frequency_hz"] - abs(lam1) / (2 * np.pi)) < 1e-9 * abs(lam1) and
                      err < 1e-8, "N=%d nnm parametrisation --branch %s (err %g)" % (N, B, err))
        # simulate from a = 0.1 against SciPy, and the final branch against the signs of V
        y0 = np.array([0.1, 0, 0, 0, 0, 0])
        ref = reference(N, y0, 2.0)
        p = run("simulate", "--model", model, "--ic", "a=0.1", "--t-end", 2, "--json")
        if p:
            js = json.loads(p.stdout)
            y = np.array([js["final_state"][k] for k in
                          ["a", "b", "c", "a_dot", "b_dot", "c_dot"]])
            check(np.max(np.abs(y - ref)) < 1e-6,
                  "N=%d simulate: final state off by %g" % (N, np.max(np.abs(y - ref))))
            _, Bd = rhs(N)
            V = Bd @ y[3:]
            check(js["events"] > 0 and js["final_branch"] == json_branch(list(V >= 0)),
                  "N=%d simulate: final branch %s" % (N, js["final_branch"]))
        check_events(N, model, tmp)
        # compare: the linearised twin
        csv = os.path.join(tmp, "c.csv")
        if run("compare", "--model", model, "--ic", "a=0.1", "--t-end", 1, "--dt-out", 0.5,
               "--out", csv):
            rows = [l.strip().split(",") for l in open(csv)]
            head, last = rows[0], rows[-1]
            lin = reference(N, y0, 1.0, linear=True)
            got = np.array([float(last[head.index(k + "_lin")]) for k in
                            ["a", "b", "c", "a_dot", "b_dot", "c_dot"]])
            check(float(last[0]) == 1.0 and np.max(np.abs(got - lin)) < 1e-6,
                  "N=%d compare: linearised twin off by %g" % (N, np.max(np.abs(got - lin))))
            # its mode column is the nonlinear run's branch, named as --branch takes it
            _, Bd = rhs(N)
            V = Bd @ reference(N, y0, 1.0)[3:]
            want = branch_name(sum(1 << j for j in range(N) if V[j] >= 0))
            check(last[head.index("mode")] == want,
                  "N=%d compare: mode %s at t = 1, the signs of V give %s"
                  % (N, last[head.index("mode")], want))
        # sweep over the start
        csv = os.path.join(tmp, "s.csv")
        if run("sweep", "--job", "simulate", "--model", model, "--sweep", "ic.a=0.02:0.1:3",
               "--t-end", 0.5, "--quiet", "--out", csv):
            rows = [l.strip().split(",") for l in open(csv)]
            head, err = rows[0], 0.0
            for r in rows[1:]:
                a0 = float(r[head.index("ic.a")])
                ref = reference(N, np.array([a0, 0, 0, 0, 0, 0]), 0.5)
                err = max(err, abs(float(r[head.index("final_state_norm")]) -
                                   np.linalg.norm(ref)))
            check(len(rows) == 4 and all(r[head.index("status")] == "ok" for r in rows[1:]) and
                  err < 1e-6, "N=%d sweep: %d rows, norm off by %g" % (N, len(rows) - 1, err))
        # skeleton: the undamped linear frequency at small amplitude
        csv = os.path.join(tmp, "k.csv")
        if run("skeleton", "--model", model, "--nnm", 1, "--method", "harmonic",
               "--amp-max", 1e-5, "--points", 2, "--out", csv):
            rows = [l.strip().split(",") for l in open(csv)]
            f = float(rows[1][rows[0].index("frequency_hz")])
            K, _ = matrices(N, [0] * N)
            M = np.diag([MASS[m] for m in NAMES])
            w0 = np.sqrt(np.min(np.linalg.eigvals(np.linalg.inv(M) @ K).real))
            check(abs(f - w0 / (2 * np.pi)) < 1e-6 * w0,
                  "N=%d skeleton: frequency %s vs %g" % (N, f, w0 / (2 * np.pi)))
        p = run("nnm", "--model", model, "--nnm", 1, "--all-branches", "--json", out, expect=2)
        check(p is not None and "the whole table is written for at most 12 guards" in p.stderr
              and "--branches" in p.stderr, "N=%d nnm --all-branches: the limit" % N)
        # the table of the listed branches, in their order, each entry as nnm --branch's
        listed = [hexmask(bits) for bits in masks]
        if run("nnm", "--model", model, "--nnm", 1, "--all-branches", "--branches",
               ",".join(listed), "--order", 5, "--master", "b", "--json", out):
            js = json.load(open(out))
            check([e["branch"] for e in js["nnms"]] == [json_branch(b) for b in masks],
                  "N=%d nnm --all-branches --branches: the branches listed" % N)
            for B, e in zip(listed, js["nnms"]):
                check_graph(e, linear[B][0], linear[B][1],
                            "N=%d nnm --all-branches --branches ...%s..." % (N, B))
        check_settle(N, model, tmp)
        check_rom(N, tmp)
        check_frc(N, model, tmp)
        check_frc_rom(N, tmp)
    print("%d passed, %d failed" % (passes, len(failures)))
    sys.exit(1 if failures else 0)


main()
