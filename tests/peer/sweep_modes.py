#!/usr/bin/python3
"""`jounce sweep --job skeleton` and `--job nnm` against closed forms (issue 15 item 8).

skeleton: a mass m on a spring k that meets a linear stop spring ks beyond the gap g in
rebound (a network element with gap_rebound and stop_k1), swept over ks and the amplitude.
From rest at x = A > g the motion is harmonic at w1 = sqrt((k + ks) / m) about
x_e = ks g / (k + ks) until it reaches the gap (t1 = acos((g - x_e) / (A - x_e)) / w1, speed
v1 = (A - x_e) w1 sin(w1 t1)), then harmonic at w0 = sqrt(k / m) with amplitude
B = sqrt(g^2 + (v1 / w0)^2): the period is 2 (t1 + asin(g / B) / w0) + pi / w0, and 2 pi / w0
below the gap. f_hz must be 1 / period to 1e-8, f_linear_hz w0 / 2 pi to 1e-12.

nnm: two equal masses, each on a ground spring k + k3 U^3 with a linear damper c, joined by a
spring kc + kc3 U^3: in the in-phase mode the joint never deflects, so NNM 1 is x_b = x_a
exactly, its eigenvalue that of m x'' + c x' + k x = 0: frequency_hz = sqrt(k / m) / 2 pi,
zeta = c / (2 sqrt(k m)), and the invariance residual is rounding (below 1e-12 of amp) at every
amplitude; swept over amp for two dampings.

Run with a second argument (an MPI-enabled jounce), the same sweeps under mpirun -n 2 must
give the same files byte for byte.

usage: sweep_modes.py JOUNCE [JOUNCE_MPI]
"""
import csv
import math
import os
import shutil
import subprocess
import sys
import tempfile

import peer_run

M, K, G = 2.0, 50.0, 0.01
STOP = peer_run.network([("x", M)], [("s", "between = x ground; k1 = %r; gap_rebound = %r; "
                                           "stop_k1 = 150" % (K, G))])

CHAIN = peer_run.network([("a", 3), ("b", 3)],
                         [("ga", "between = a ground; k1 = 40; k3 = 200; damper = linear; c = %r"),
                          ("gb", "between = b ground; k1 = 40; k3 = 200; damper = linear; c = %r"),
                          ("ab", "between = a b; k1 = 25; k3 = 80")])


def stop_hz(ks, A):
    w0, w1 = math.sqrt(K / M), math.sqrt((K + ks) / M)
    if A <= G:
        return w0 / (2 * math.pi)
    xe = ks * G / (K + ks)
    t1 = math.acos((G - xe) / (A - xe)) / w1
    v1 = (A - xe) * w1 * math.sin(w1 * t1)
    B = math.sqrt(G * G + (v1 / w0) ** 2)
    return 1.0 / (2 * (t1 + math.asin(G / B) / w0) + math.pi / w0)


def sweep(jounce, mpi, args, out):
    cmd = [jounce, "sweep"] + args + ["--quiet", "--out", out]
    if mpi:
        cmd = [shutil.which("mpirun"), "--allow-run-as-root", "--oversubscribe", "-n", "2", mpi] + cmd[1:]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(out) as f:
        return list(csv.DictReader(f))


def main():
    jounce, mpi = sys.argv[1], (sys.argv[2] if len(sys.argv) > 2 and shutil.which("mpirun") else None)
    fails = []
    with tempfile.TemporaryDirectory() as tmp:
        model = os.path.join(tmp, "stop.ini")
        with open(model, "w") as f:
            f.write(STOP)
        args = ["--job", "skeleton", "--model", model, "--sweep", "set.element.s.stop_k1=50,150,400",
                "--sweep", "amp=0.005,0.02,0.04", "--threads", "2"]
        rows = sweep(jounce, None, args, os.path.join(tmp, "sk.csv"))
        if len(rows) != 9:
            fails.append(f"skeleton: {len(rows)} rows, not 9")
        worst = 0.0
        for r in rows:
            ks, A = float(r["set.element.s.stop_k1"]), float(r["amp"])
            if r["status"] != "ok":
                fails.append(f"skeleton ks {ks} amp {A}: {r['status']} {r['error']}")
                continue
            f, fl = float(r["f_hz"]), float(r["f_linear_hz"])
            want = stop_hz(ks, A)
            worst = max(worst, abs(f - want) / want)
            if abs(f - want) > 1e-8 * want:
                fails.append(f"skeleton ks {ks} amp {A}: f_hz {f} against the closed form {want}")
            if abs(fl - math.sqrt(K / M) / (2 * math.pi)) > 1e-12 * fl:
                fails.append(f"skeleton: f_linear_hz {fl}")
            if abs(float(r["relative_shift"]) - (f / fl - 1)) > 1e-9:
                fails.append(f"skeleton: relative_shift {r['relative_shift']} is not f_hz / f_linear_hz - 1")
        print(f"skeleton: 9 cases, largest relative difference from the closed form {worst:.2e}")
        if mpi:
            sweep(jounce, mpi, args[:-2], os.path.join(tmp, "skm.csv"))
            if open(os.path.join(tmp, "sk.csv")).read() != open(os.path.join(tmp, "skm.csv")).read():
                fails.append("skeleton: mpirun -n 2 differs from the threaded file")

        for c in (0.5, 3.0):
            model = os.path.join(tmp, "chain%g.ini" % c)
            with open(model, "w") as f:
                f.write(CHAIN % (c, c))
            args = ["--job", "nnm", "--model", model, "--nnm", "1", "--order", "7", "--sweep",
                    "amp=0.1,0.3,0.6", "--threads", "2"]
            out = os.path.join(tmp, "nn%g.csv" % c)
            rows = sweep(jounce, None, args, out)
            fz, z = math.sqrt(40.0 / 3.0) / (2 * math.pi), c / (2 * math.sqrt(40.0 * 3.0))
            for r in rows:
                A = float(r["amp"])
                if r["status"] != "ok":
                    fails.append(f"nnm c {c} amp {A}: {r['status']} {r['error']}")
                    continue
                if abs(float(r["frequency_hz"]) - fz) > 1e-10 * fz or abs(float(r["zeta"]) - z) > 1e-10:
                    fails.append(f"nnm c {c}: frequency_hz {r['frequency_hz']}, zeta {r['zeta']} "
                                 f"against {fz}, {z}")
                if float(r["residual"]) > 1e-12 * A or r["master"] != "a":
                    fails.append(f"nnm c {c} amp {A}: residual {r['residual']} (master {r['master']})")
            print(f"nnm, c = {c}: frequency, damping ratio and x_b = x_a at amp 0.1 .. 0.6 as in closed form")
            if mpi:
                sweep(jounce, mpi, args[:-2], os.path.join(tmp, "nnm.csv"))
                if open(out).read() != open(os.path.join(tmp, "nnm.csv")).read():
                    fails.append("nnm: mpirun -n 2 differs from the threaded file")
    for f in fails:
        print("FAIL:", f)
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
