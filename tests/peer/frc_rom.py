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
Usage: frc_rom.py PATH/TO/jounce
"""
import csv
import os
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


def errors(jounce, tmp, amp):
    model = os.path.join(tmp, "cubic.ini")
    with open(model, "w") as f:
        f.write(MODEL)
    out = os.path.join(tmp, "rom.csv")
    subprocess.run([jounce, "frc", "--model", model, "--road", f"sine:amplitude={amp}",
                    "--freq", "0.5:4", "--method", "rom", "--out", out], check=True,
                   stdout=subprocess.DEVNULL)
    rows = [r for r in csv.DictReader(open(out)) if r["method"] == "rom"]
    single = full = 0.0
    for r in rows:
        f = float(r["frequency_hz"])
        s, u = ptp(f, amp, PAIR), ptp(f, amp, range(4))
        for k, key in enumerate(("ptp_x1", "ptp_x2")):
            single = max(single, abs(float(r[key]) / s[k] - 1))
            full = max(full, abs(float(r[key]) / u[k] - 1))
    return len(rows), single, full


def main():
    jounce = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        n1, e1, full1 = errors(jounce, tmp, 1e-4)
        n2, e2, _ = errors(jounce, tmp, 1e-3)
    print(f"rom vs single-mode closed form: 0.1 mm {e1:.3g} ({n1} points), 1 mm {e2:.3g} "
          f"({n2} points), ratio {e2 / e1:.1f}; vs the full linear response {full1:.3g}")
    ok = n1 > 20 and n2 > 20 and e1 < 1e-4 and 30 < e2 / e1 < 300 and full1 > 0.1
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
