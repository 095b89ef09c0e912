#!/usr/bin/python3
"""Linear modes of branches where on-off semi-active dampers slide on their switching surfaces
(issue 15 item 8), against an independent computation: the descriptor (DAE) pencil of the
constrained system, solved by SciPy's QZ, which never forms jounce's projector or its basis.

While damper j slides, its reference velocity W_j = R_j x' stays 0 and its force is the
multiplier lambda_j that keeps it there (Filippov's equivalent control), so the linearised
motion is the DAE
    x' = v,   M v' = -K x - C v - sum_j B_j^T lambda_j,   0 = R_j v
(K, C: the springs' k1 and the linear dampers' c over the element rows B_e; the sliding
dampers carry no c of their own). Its finite generalised eigenvalues are those of the flow on
the sliding surface: 2n - k of them, k exactly zero (R x is constant while sliding) and the
others the modes, which jounce lists (`modes --damped --branch B --json`, a conjugate pair as
one mode). Both sets must agree to 1e-9 relative, and each shape of jounce must satisfy R x = 0
and the pencil's eigen-equation (the residual of the position part) to 1e-9.

Cases: a three-mass network with one skyhook on a combination reference (k = 1, two modes
left), the same with a second skyhook (k = 2, one mode left), and the quarter car with skyhook
(the wheel hop, sqrt(kt / m2), a closed form) and groundhook (the body without any restoring
force: every eigenvalue zero).

NNMs of the same sliding branches (`nnm --branch B`, both methods), against computations of
this script's own: the flow on the sliding surface here is M a = F(x, v) - B_s lambda with
lambda from R a = 0, written from the element laws (never jounce's projector or its basis).
- Linear springs: the NNM is exactly the invariant plane of the pencil's eigenpair: the
  eigenvalue, and the graph's degree-1 slave terms (x_i = a u + b v over the master pair) or
  the parametrisation's W_10 = phi / (2 phi_k) and R_10 = lambda, to 1e-9; every term of
  degree >= 2 zero.
- A cubic spring (k3 on element bc): the invariance residual of jounce's series, evaluated
  here on this flow over the master circle |(u, v / w)| = A, falls as A^(K+2) for K = 1, 3, 5
  (the degree-(K+1) terms vanish for an odd law), for both methods.
- The frequency-amplitude relation: with the damper's own rate as its reference (it locks
  the two masses while it slides) and no other damping, the sliding flow is the conservative
  two-mass chain y = x_a = x_b (mass 3), z = x_c; its NNM periodic orbits, shot from rest with
  SciPy, against the parametrisation's backbone f(A) at order 3, 5, 7 (the error falls with
  the order, and to 2e-7 Hz at order 7).

usage: slide_modes.py JOUNCE
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import eig, eigh
from scipy.optimize import fsolve

import peer_run
import quarter_cubic

TOL = 1e-9

NET = peer_run.network([("a", 2), ("b", 1), ("c", 1.5)],
                       [("ga", "between = a ground; k1 = 1000; damper = linear; c = 3"),
                        ("ab", "between = a b; k1 = 500; damper = skyhook; c_min = 1; c_max = 10; "
                               "reference = 1 b -0.5 a"),
                        ("bc", "between = b c; k1 = 800; %s"),
                        ("cg", "between = c ground; k1 = 300")])
BC_LINEAR = "damper = linear\nc = 2"
BC_SKY = "damper = skyhook\nc_min = 2\nc_max = 20\nreference = c"

QUARTER = quarter_cubic.ini("law = %s\nc_min = 300\nc_max = 3000")


def net_case(second):
    """Masses, element rows (B, k1, c) and the sliding rows (B_j, R_j) of the network."""
    mass = np.array([2.0, 1.0, 1.5])
    e = np.eye(3)
    elements = [(e[0], 1000.0, 3.0), (e[0] - e[1], 500.0, 0.0), (e[1] - e[2], 800.0, 0.0 if second else 2.0),
                (e[2], 300.0, 0.0)]
    sliding = [(e[0] - e[1], -0.5 * e[0] + e[1])]
    if second:
        sliding.append((e[1] - e[2], e[2]))
    return mass, elements, sliding


def quarter_case():
    mass = np.array([quarter_cubic.M, quarter_cubic.m])
    e = np.eye(2)
    return mass, [(e[0] - e[1], quarter_cubic.K1, 0.0), (e[1], quarter_cubic.KT, 0.0)]


def pencil(mass, elements, sliding):
    """The descriptor pencil (A, E) of the sliding DAE, and its K and C."""
    n, k = len(mass), len(sliding)
    K = sum(kk * np.outer(b, b) for b, kk, _ in elements)
    C = sum(c * np.outer(b, b) for b, _, c in elements)
    N = 2 * n + k
    A = np.zeros((N, N))
    E = np.zeros((N, N))
    A[:n, n:2 * n] = np.eye(n)
    E[:n, :n] = np.eye(n)
    A[n:2 * n, :n] = -K
    A[n:2 * n, n:2 * n] = -C
    E[n:2 * n, n:2 * n] = np.diag(mass)
    for j, (b, r) in enumerate(sliding):
        A[n:2 * n, 2 * n + j] = -b
        A[2 * n + j, n:2 * n] = r
    return A, E, K, C


def pencil_eigs(mass, elements, sliding):
    A, E, K, C = pencil(mass, elements, sliding)
    w = eig(A, E, right=False, homogeneous_eigvals=True)
    alpha, beta = w[0], w[1]
    finite = np.abs(beta) > 1e-12 * np.abs(alpha)
    lam = alpha[finite] / beta[finite]
    return lam, K, C


def jounce_modes(jounce, text, branch):
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "m.ini")
        with open(path, "w") as f:
            f.write(text)
        out = subprocess.run([jounce, "modes", "--model", path, "--damped", "--branch", str(branch), "--json"],
                             check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def sliding_branch(jounce, text, branch, dampers):
    """The modes of `branch`, which must be the one where exactly `dampers` slide: an on-off
    law has three guards in the element's order, V, W and the sliding one (docs/models.md),
    and a linear damper or a plain spring none, so the sliding bits are 2 (+ 3 per on-off law
    before)."""
    js = jounce_modes(jounce, text, branch)
    if js.get("sliding") != dampers:
        raise SystemExit(f"branch {branch}: jounce says {js.get('sliding')} slide, not {dampers}")
    return branch, js


def compare(name, js, lam_ref, mass, K, C, sliding, fails):
    # the pencil's finite eigenvalues less the k exact zeros, against jounce's modes
    k = len(sliding)
    lam_ref = sorted(lam_ref, key=abs)
    zeros, rest = lam_ref[:k], lam_ref[k:]
    scale = max(abs(x) for x in lam_ref)
    if any(abs(z) > TOL * scale for z in zeros):
        fails.append(f"{name}: the pencil's {k} smallest eigenvalues are not zero: {zeros}")
    got = []
    for md in js["modes"]:
        lam = md["lambda_re"] + 1j * md["lambda_im"]
        got.append(lam)
        if md["oscillatory"]:
            got.append(np.conj(lam))
    if len(got) != len(rest):
        fails.append(f"{name}: {len(got)} eigenvalues from jounce, the pencil has {len(rest)} besides the zeros")
        return
    for g in got:
        d = min(abs(g - r) for r in rest)
        if d > TOL * scale:
            fails.append(f"{name}: eigenvalue {g} is {d:.3g} from the pencil's {rest}")
    # each shape: R x = 0, and the position part solves the pencil's eigen-equation:
    # (lam^2 M + lam C + K) x in the span of the sliding B_j
    names = list(js["modes"][0]["shape"].keys())
    Bs = np.array([b for b, _ in sliding]).T
    for md in js["modes"]:
        lam = md["lambda_re"] + 1j * md["lambda_im"]
        x = np.array([md["shape"][c] + 1j * md["shape_im"][c] for c in names])
        for _, r in sliding:
            if abs(r @ x) > TOL:
                fails.append(f"{name}: mode {md['mode']}: R x = {abs(r @ x):.3g}")
        f = (lam * lam * np.diag(mass) + lam * C + K) @ x
        coef, *_ = np.linalg.lstsq(Bs.astype(complex), f, rcond=None)
        res = np.linalg.norm(f - Bs @ coef) / max(np.linalg.norm(K, 2), abs(lam) ** 2 * max(mass))
        if res > TOL:
            fails.append(f"{name}: mode {md['mode']}: eigen-equation residual {res:.3g}")
    print(f"{name}: {len(got)} eigenvalues and {k} zeros agree with the pencil "
          f"(largest |lambda| {scale:.6g} 1/s)")


def run_jounce(jounce, text, args, json_out):
    """jounce ARGS on model text: the JSON it writes (json_out) or its stdout."""
    with tempfile.TemporaryDirectory() as tmp:
        path, out = os.path.join(tmp, "m.ini"), os.path.join(tmp, "n.json")
        with open(path, "w") as f:
            f.write(text)
        cmd = [jounce] + args + ["--model", path] + (["--json", out] if json_out else [])
        std = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        if not json_out:
            return std
        with open(out) as f:
            return json.load(f)


def sliding_accel(mass, laws, sliding, x, v):
    """This script's sliding flow: M a = -sum_e b_e f_e(b_e x, b_e v) - sum_j B_j lambda_j with
    R_j a = 0 (laws: (b, k1, k3, c) per element; the sliding dampers carry no law of their own)."""
    F = np.zeros(len(mass))
    for b, k1, k3, c in laws:
        U, V = b @ x, b @ v
        F -= b * (k1 * U + k3 * U ** 3 + c * V)
    Minv = 1.0 / mass
    Bs = np.array([b for b, _ in sliding])
    Rs = np.array([r for _, r in sliding])
    D = Rs @ (Minv[:, None] * Bs.T)
    lam = np.linalg.solve(D, Rs @ (Minv * F))
    return Minv * (F - Bs.T @ lam)


def graph_eval(js, names, u, v):
    """The graph method's manifold at (u, v): the state, its partials in u and v."""
    n, k = len(names), names.index(js["master"])
    y, yu, yv = np.zeros(2 * n), np.zeros(2 * n), np.zeros(2 * n)
    y[k], y[n + k], yu[k], yv[n + k] = u, v, 1.0, 1.0
    for sl in js["slaves"]:
        i = names.index(sl["name"])
        for row, terms in ((i, sl["X"]), (n + i, sl["Y"])):
            for p, q, a in terms:
                y[row] += a * u ** p * v ** q
                yu[row] += a * p * u ** (p - 1) * v ** q if p else 0.0
                yv[row] += a * q * u ** p * v ** (q - 1) if q else 0.0
    return y, yu, yv, k


def param_eval(js, names, xi):
    """The parametrisation's manifold W(z, conj z) and its rate z' = R at z = xi: the state and
    its time derivative along the reduced dynamics (dW/dz z' + its conjugate)."""
    n = len(names)
    z = xi
    zd = sum(complex(re, im) * z ** p * np.conj(z) ** q for p, q, re, im in js["R"])
    y, yd = np.zeros(2 * n), np.zeros(2 * n)
    for w in js["W"]:
        i = names.index(w["name"])
        for row, terms in ((i, w["X"]), (n + i, w["Y"])):
            val, der = 0j, 0j
            for p, q, re, im in terms:
                c = complex(re, im)
                val += c * z ** p * np.conj(z) ** q
                if p:
                    der += c * p * z ** (p - 1) * np.conj(z) ** q * zd
                if q:
                    der += c * q * z ** p * np.conj(z) ** (q - 1) * np.conj(zd)
            y[row], yd[row] = val.real, der.real
    return y, yd


def circle_residual(js, names, mass, laws, sliding, A, method):
    """max over |(u, v / w)| = A (graph) or |z| = A (parametrisation) of the scaled invariance
    residual |(r_x / w, r_v / w^2)| on this script's sliding flow."""
    n, w, worst = len(names), js["omega"], 0.0
    for t in range(48):
        th = 2 * np.pi * t / 48
        if method == "graph":
            u, v = A * np.cos(th), A * w * np.sin(th)
            y, yu, yv, k = graph_eval(js, names, u, v)
            a = sliding_accel(mass, laws, sliding, y[:n], y[n:])
            yd = yu * v + yv * a[k]
        else:
            y, yd = param_eval(js, names, A * np.exp(1j * th))
            a = sliding_accel(mass, laws, sliding, y[:n], y[n:])
        f = np.concatenate([y[n:], a])
        r = yd - f
        worst = max(worst, np.sqrt(np.sum((r[:n] / w) ** 2) + np.sum((r[n:] / w ** 2) ** 2)))
    return worst


def nnm_linear(jounce, fails):
    """Linear springs: both methods' NNMs of the network's sliding branch 4 are the pencil's
    invariant planes."""
    text = NET % BC_LINEAR
    mass, elements, sliding = net_case(False)
    names = ["a", "b", "c"]
    n = 3
    lam_all, vec_all = pencil_vectors(mass, elements, sliding)
    for num in (1, 2):
        for method in ("graph", "parametrisation"):
            js = run_jounce(jounce, text, ["nnm", "--branch", "4", "--nnm", str(num), "--order", "3",
                                           "--method", method], True)
            lam = js["lambda_re"] + 1j * js["lambda_im"]
            j = int(np.argmin(np.abs(lam_all - lam)))
            ref, phi = lam_all[j], vec_all[:, j]
            scale = abs(ref)
            err = abs(lam - ref) / scale
            k = names.index(js["master"])
            worst = 0.0
            if method == "graph":
                # x = Re(c phi e^(lambda t)): (u, v) = Rm (Re c, -Im c), slaves = [Re phi, Im phi] Rm^-1
                Rm = np.array([[phi[k].real, -phi[k].imag], [(ref * phi[k]).real, -(ref * phi[k]).imag]])
                Ri = np.linalg.inv(Rm)
                for sl in js["slaves"]:
                    i = names.index(sl["name"])
                    for terms, comp in ((sl["X"], phi[i]), (sl["Y"], ref * phi[i])):
                        lin = np.array([comp.real, -comp.imag]) @ Ri
                        got = {(p, q): a for p, q, a in terms}
                        for (p, q), a in got.items():
                            if p + q == 1:
                                want = lin[0] if p == 1 else lin[1]
                                sc = 1.0 if p == 1 else scale  # b v: compare b w
                                d = abs(a - want) * sc
                            else:
                                d = abs(a) * scale ** q
                            worst = max(worst, d / (scale if terms is sl["Y"] else 1.0))
                        if (1, 0) not in got and abs(lin[0]) > TOL:
                            worst = max(worst, 1.0)
            else:
                r10 = [complex(re, im) for p, q, re, im in js["R"] if (p, q) == (1, 0)]
                worst = max(worst, abs(r10[0] - ref) / scale if r10 else 1.0)
                for w in js["W"]:
                    i = names.index(w["name"])
                    for terms, comp, sc in ((w["X"], phi[i], 1.0), (w["Y"], ref * phi[i], scale)):
                        want = comp / (2 * phi[k])
                        for p, q, re, im in terms:
                            c = complex(re, im)
                            d = abs(c - want) if (p, q) == (1, 0) else abs(c - np.conj(want)) if (p, q) == (0, 1) else abs(c)
                            worst = max(worst, d / sc)
            if err > TOL or worst > TOL:
                fails.append(f"linear NNM {num} ({method}): eigenvalue off by {err:.3g}, linear terms off by {worst:.3g}")
            print(f"linear springs, NNM {num} of branch 4 ({method}): lambda {err:.2g}, terms {worst:.2g} "
                  f"from the pencil's invariant plane")


def pencil_vectors(mass, elements, sliding):
    """The pencil's finite eigenvalues and the position parts of their eigenvectors."""
    A, E, _, _ = pencil(mass, elements, sliding)
    w, V = eig(A, E)
    finite = np.isfinite(w) & (np.abs(w) < 1e12)
    return w[finite], V[:len(mass), finite]


NET_CUBIC = NET.replace("k1 = 800\n", "k1 = 800\nk3 = 4e6\n", 1)


def nnm_cubic(jounce, fails):
    """The cubic spring: the residual on this script's flow falls as A^(K+2)."""
    text = NET_CUBIC % BC_LINEAR
    mass, elements, sliding = net_case(False)
    laws = [(b, k1, 4e6 if i == 2 else 0.0, c) for i, (b, k1, c) in enumerate(elements)]
    laws[1] = (laws[1][0], laws[1][1], 0.0, 0.0)  # the sliding damper: its spring only
    names = ["a", "b", "c"]
    for method in ("graph", "parametrisation"):
        for K in (1, 3, 5):
            js = run_jounce(jounce, text, ["nnm", "--branch", "4", "--nnm", "1", "--order", str(K),
                                           "--method", method], True)
            r1 = circle_residual(js, names, mass, laws, sliding, 2e-3, method)
            r2 = circle_residual(js, names, mass, laws, sliding, 1e-3, method)
            slope = np.log2(r1 / r2)
            if abs(slope - (K + 2)) > 0.15:
                fails.append(f"cubic, {method}, order {K}: the residual falls as A^{slope:.2f}, not A^{K + 2}")
            print(f"cubic spring, {method}, order {K}: residual {r1:.3g} at A = 2e-3, {r2:.3g} at 1e-3: A^{slope:.2f}")


LOCK = NET_CUBIC.replace("reference = 1 b -0.5 a", "reference = 1 b -1 a").replace(
    "k1 = 1000\ndamper = linear\nc = 3", "k1 = 3000").replace("k3 = 4e6", "k3 = 2e7")


def nnm_backbone(jounce, fails):
    """The locked chain's NNM backbone against periodic orbits shot from rest."""
    kga, k1, k3, kcg, my, mz = 3000.0, 800.0, 2e7, 300.0, 3.0, 1.5

    def rhs(_, s):
        y, z, vy, vz = s
        f = k1 * (y - z) + k3 * (y - z) ** 3
        return [vy, vz, (-kga * y - f) / my, (-kcg * z + f) / mz]

    w2, V = eigh(np.array([[kga + k1, -k1], [-k1, k1 + kcg]]), np.diag([my, mz]))
    A = 1e-3

    def shoot(p):  # from rest at z = A (the master, c): both velocities zero again at T / 2
        sol = solve_ivp(rhs, [0, p[1]], [p[0], A, 0, 0], rtol=1e-12, atol=1e-16)
        return [sol.y[2, -1], sol.y[3, -1]]

    p = fsolve(shoot, [V[0, 0] / V[1, 0] * A, np.pi / np.sqrt(w2[0])], xtol=1e-13)
    f_ref, f0 = 1 / (2 * p[1]), np.sqrt(w2[0]) / (2 * np.pi)
    out = run_jounce(jounce, LOCK % "damper = linear\nc = 0",
                     ["nnm", "--branch", "4", "--nnm", "1", "--order", "7", "--method", "parametrisation",
                      "--master", "c", "--check", str(A)], False)
    got = {}
    table = False
    for line in out.splitlines():
        if line.startswith("order   residual"):
            table = True
            continue
        parts = line.split()
        if table and parts and parts[0].isdigit():
            got[int(parts[0])] = float(parts[-1])
    errs = [abs(got.get(K, np.nan) - f_ref) for K in (3, 5, 7)]
    if not (errs[0] > errs[1] > errs[2] and errs[2] <= 2e-7):
        fails.append(f"locked chain: backbone f(A = {A}) at orders 3, 5, 7 off by {errs} from the shot {f_ref}")
    print(f"locked chain, sliding: f(A = {A}) shot {f_ref:.9f} Hz (shift {f_ref - f0:.3g} from f0); "
          f"jounce order 3, 5, 7 off by {errs[0]:.2g}, {errs[1]:.2g}, {errs[2]:.2g} Hz")


def main():
    jounce = sys.argv[1]
    fails = []
    nnm_linear(jounce, fails)
    nnm_cubic(jounce, fails)
    nnm_backbone(jounce, fails)
    for second in (False, True):
        text = NET % (BC_SKY if second else BC_LINEAR)
        mass, elements, sliding = net_case(second)
        b, js = sliding_branch(jounce, text, 36 if second else 4, ["ab", "bc"] if second else ["ab"])
        lam, K, C = pencil_eigs(mass, elements, sliding)
        compare(f"network, {len(sliding)} sliding (branch {b})", js, lam, mass, K, C, sliding, fails)
    for law, ref in (("skyhook", np.array([1.0, 0.0])), ("groundhook", np.array([0.0, -1.0]))):
        text = QUARTER % law
        mass, elements = quarter_case()
        sliding = [(np.array([1.0, -1.0]), ref)]
        b, js = sliding_branch(jounce, text, 4, ["suspension"])
        lam, K, C = pencil_eigs(mass, elements, sliding)
        if law == "skyhook":  # the closed form: the body held, the wheel on its tyre alone
            w = np.sqrt(258000.0 / 108.5)
            got = js["modes"][0]["lambda_im"]
            if len(js["modes"]) != 1 or abs(got - w) > TOL * w or js["modes"][0]["lambda_re"] != 0:
                fails.append(f"skyhook quarter car: {js['modes']} is not the wheel hop i {w}")
            compare(f"quarter car, {law} sliding (branch {b})", js, lam, mass, K, C, sliding, fails)
        else:  # nothing restores the body while the wheel is held: all zero, a Jordan chain
            if any(md["omega"] != 0 for md in js["modes"]) or len(js["modes"]) != 2:
                fails.append(f"groundhook quarter car: {js['modes']} are not two zero eigenvalues")
            if any(abs(x) > 1e-5 * 49 for x in lam):
                fails.append(f"groundhook quarter car: the pencil's eigenvalues {lam} are not zero")
            print(f"quarter car, groundhook sliding (branch {b}): every eigenvalue zero, as the pencil's")
    for f in fails:
        print("FAIL:", f)
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
