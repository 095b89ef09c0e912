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

usage: slide_modes.py JOUNCE
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.linalg import eig

import quarter_cubic

TOL = 1e-9

NET = """[model]
type = network
[mass.a]
mass = 2
[mass.b]
mass = 1
[mass.c]
mass = 1.5
[element.ga]
between = a ground
k1 = 1000
damper = linear
c = 3
[element.ab]
between = a b
k1 = 500
damper = skyhook
c_min = 1
c_max = 10
reference = 1 b -0.5 a
[element.bc]
between = b c
k1 = 800
%s
[element.cg]
between = c ground
k1 = 300
"""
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


def pencil_eigs(mass, elements, sliding):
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


def main():
    jounce = sys.argv[1]
    fails = []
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
