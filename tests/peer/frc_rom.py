#!/usr/bin/python3
"""jounce frc --method rom at small amplitude against the linear single-mode transmissibility.

The quarter car with the cubic spring and the linear damper (body 592.25 kg, wheel 108.5 kg,
tyre 258000 N/m, spring 55000 U + 5.5e6 U^3, damper 2000 V; quarter_cubic.py), on a sine road
of amplitude A. Its linearisation is y' = J y + b(t), b = (0, 0, 0, kt r(t) / m), r = A sin wt.
The closed form of one mode's share of the linear response (NumPy's eigenvectors, nothing from
jounce): with J = R diag(lambda) R^-1, Y = sum over the body mode's pair lambda, conj(lambda)
of R_i (R^-1 B)_i / (i w - lambda_i), and the peak-to-peak of state k is 2 |Y_k|.

jounce's forced ROM on NNM 1 must tend to it as A -> 0, at every point of its curve
(0.5-4 Hz, the body and the wheel): within 1e-4 (relative) at A = 0.1 mm, and the error must
fall as A^2 (the cubic spring's first correction), so the 1 mm error is 30 to 300 times the
0.1 mm one. That the comparison can fail: the same ROM is compared with the full (two-mode)
linear transmissibility, from which it must differ by more than 10% somewhere (the wheel,
whose motion the other mode dominates): a ROM that carried the whole linear response, or
projected the forcing wrongly, would not pass both.

The ROM's domain (the stop at the manifolds' invariance defect): with a linear spring (k3 = 0)
the manifold is exactly the body mode's eigenplane, so at any amplitude (here 0.5 m) the ROM
is the single-mode closed form to 1e-7 over the whole range and never stops; with the cubic
spring at 50 mm, where the series no longer hold, the ROM curve stops with a message naming the
frequency, before the body resonance (below 1.4 Hz, the linear mode's 1.36 Hz and the shooting
peak above 2 Hz), and its last point lies below that frequency. The default limit (0.1) and a
tighter one (0.02) must stop in that order: a smaller defect is reached at a smaller amplitude.
Usage: frc_rom.py PATH/TO/jounce
"""
import csv
import math
import os
import re
import subprocess
import sys
import tempfile

import numpy as np

import quarter_cubic
from quarter_cubic import K1, KT, M, m

C = 2000.0
MODEL = quarter_cubic.LINEAR

J = np.zeros((4, 4))
J[0, 2] = J[1, 3] = 1
J[2, :] = [-K1 / M, K1 / M, -C / M, C / M]
J[3, :] = [K1 / m, -(K1 + KT) / m, C / m, -C / m]
LAM, R = np.linalg.eig(J)
RINV = np.linalg.inv(R)
BODY = min((i for i in range(4) if LAM[i].imag > 0), key=lambda i: abs(LAM[i]))
PAIR = [i for i in range(4) if min(abs(LAM[i] - LAM[BODY]), abs(LAM[i] - LAM[BODY].conj())) < 1e-9]


def ptp(f, amp, modes):
    w = 2 * np.pi * f
    B = np.array([0, 0, 0, KT * amp / m], dtype=complex)
    Y = sum(R[:, i] * (RINV[i] @ B) / (1j * w - LAM[i]) for i in modes)
    return 2 * np.abs(Y)


def run_rom(jounce, tmp, amp, k3=5.5e6, freq="0.5:4", extra=()):
    """The ROM rows of the CSV and the summary's stop line of the ROM curve ("" when none)."""
    model = os.path.join(tmp, "cubic.ini")
    with open(model, "w") as f:
        f.write(MODEL.replace("k3 = 5.5e6", f"k3 = {k3!r}"))
    out = os.path.join(tmp, "rom.csv")
    summary = subprocess.run([jounce, "frc", "--model", model, "--road", f"sine:amplitude={amp}",
                              "--freq", freq, "--method", "rom", "--out", out, *extra],
                             check=True, stdout=subprocess.PIPE, text=True).stdout
    rom_part = summary.split(", rom:", 1)[1]
    stop = [ln for ln in rom_part.splitlines() if ln.strip().startswith("stopped:")]
    rows = [r for r in csv.DictReader(open(out)) if r["method"] == "rom"]
    return rows, stop[0].strip() if stop else ""


def errors(jounce, tmp, amp, k3=5.5e6):
    rows, stop = run_rom(jounce, tmp, amp, k3)
    single = full = 0.0
    for r in rows:
        f = float(r["frequency_hz"])
        s, u = ptp(f, amp, PAIR), ptp(f, amp, range(4))
        for k, key in enumerate(("ptp_x1", "ptp_x2")):
            single = max(single, abs(float(r[key]) / s[k] - 1))
            full = max(full, abs(float(r[key]) / u[k] - 1))
    return len(rows), single, full, stop, rows


def stop_frequency(stop):
    m = re.search(r"the ROM left its manifolds' domain at f ([0-9.eE+-]+):", stop)
    return float(m.group(1)) if m else math.nan


def main():
    jounce = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        n1, e1, full1, _, _ = errors(jounce, tmp, 1e-4)
        n2, e2, _, _, _ = errors(jounce, tmp, 1e-3)
        lin = [errors(jounce, tmp, 0.5, k3=0.0)]
        rows, stop = run_rom(jounce, tmp, 0.05, freq="0.5:1.5")
        rows2, stop2 = run_rom(jounce, tmp, 0.05, freq="0.5:1.5", extra=("--defect-max", "0.02"))
    print(f"rom vs single-mode closed form: 0.1 mm {e1:.3g} ({n1} points), 1 mm {e2:.3g} "
          f"({n2} points), ratio {e2 / e1:.1f}; vs the full linear response {full1:.3g}")
    ok = n1 > 20 and n2 > 20 and e1 < 1e-4 and 30 < e2 / e1 < 300 and full1 > 0.1
    for a, (n, e, _, st, rs) in zip((0.5,), lin):
        last = float(rs[-1]["frequency_hz"]) if rs else math.nan
        print(f"linear spring at {a * 1e3:g} mm: rom vs single-mode closed form {e:.3g} "
              f"({n} points, last at {last:g} Hz), stop: {st or 'none'}")
        ok = ok and n > 20 and e < 1e-7 and st == "" and abs(last - 4.0) < 1e-9
    fs, fs2 = stop_frequency(stop), stop_frequency(stop2)
    last = float(rows[-1]["frequency_hz"]) if rows else math.nan
    print(f"cubic spring at 50 mm: {len(rows)} points, last at {last:.6g} Hz; {stop}")
    print(f"  with --defect-max 0.02: {len(rows2)} points; stops at {fs2:.6g} Hz")
    ok = ok and 0.5 < fs < 1.4 and last < fs and 0.5 < fs2 < fs and len(rows2) < len(rows)
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
