#!/usr/bin/python3
"""The PSD of a generated ISO 8608 road against the standard's formula, band by band.

Runs road_dump for a 2 km road of several classes and seeds, both tracks, estimates the
displacement PSD with SciPy (a periodogram over the whole road and Welch's method with Hann
windows of 250 m), integrates each estimate over every octave band between 0.05 and 5
cycles/m, and compares with the integral of Gd(n) = Gd(n0) (n / n0)^-2, n0 = 0.1 cycles/m,
Gd(n0) = 16e-6 m^3 for class A and x4 per class (ISO 8608; design notes): every band within
+-15%. The correlation of the two tracks in each band from 0.2 cycles/m up (the real part of
the normalised cross-spectrum) must be the coherence asked for, +-0.1. Nothing here comes from jounce but the samples of the road.

usage: road_psd.py ROAD_DUMP
"""
import io
import subprocess
import sys

import numpy as np
from scipy import signal

L = 2000.0
N = 1 << 17  # 15 mm spacing: Nyquist 33 cycles/m, above the synthesised 10
N0 = 0.1
EDGES = [0.05 * 2 ** k for k in range(7)] + [5.0]  # 0.05 .. 3.2 in octaves, then 3.2 .. 5
EDGES = sorted(set(e for e in EDGES if e <= 5.0))


def band_integral(gd0, a, b):
    return gd0 * N0 ** 2 * (1.0 / a - 1.0 / b)


def band_power(f, p, a, b):
    df = f[1] - f[0]
    sel = (f >= a) & (f < b)
    return float(np.sum(p[sel]) * df)


def main():
    dump = sys.argv[1]
    worst, bad = 0.0, []
    for cls, seed, coh in [("A", 1, 0.0), ("C", 2, 0.0), ("C", 3, 0.6), ("E", 4, 0.0), ("H", 5, 0.0)]:
        spec = "iso8608:class=%s,length=%g,seed=%d,coherence=%g" % (cls, L, seed, coh)
        out = subprocess.run([dump, spec, str(L), str(N)], capture_output=True, text=True)
        if out.returncode != 0:
            sys.exit("road_psd: road_dump failed: " + out.stderr)
        data = np.loadtxt(io.StringIO(out.stdout), delimiter=",", skiprows=1)
        fs = N / L
        gd0 = 16e-6 * 4 ** (ord(cls) - ord("A"))
        for col, track in [(1, "left"), (2, "right")]:
            x = data[:, col]
            est = {
                "periodogram": signal.periodogram(x, fs=fs, window="boxcar", detrend=False),
                "welch": signal.welch(x, fs=fs, window="hann", nperseg=int(250 * fs),
                                      detrend=False),
            }
            for name, (f, p) in est.items():
                for a, b in zip(EDGES[:-1], EDGES[1:]):
                    ratio = band_power(f, p, a, b) / band_integral(gd0, a, b)
                    worst = max(worst, abs(ratio - 1))
                    line = "%s %s %s %-11s band %.3g-%.3g: estimate/formula = %.4f" % (
                        spec, track, "", name, a, b, ratio)
                    if abs(ratio - 1) > 0.15:
                        bad.append(line)
        # the tracks' correlation per band (the real part of the normalised cross-spectrum)
        # is the coherence asked for, in the bands with enough harmonics to average over
        zl, zr = np.fft.rfft(data[:, 1]), np.fft.rfft(data[:, 2])
        f = np.fft.rfftfreq(N, d=L / N)
        for a, b in zip(EDGES[:-1], EDGES[1:]):
            if a < 0.2:
                continue
            sel = (f >= a) & (f < b)
            c = np.real(np.sum(zl[sel] * np.conj(zr[sel]))) / np.sqrt(
                np.sum(abs(zl[sel]) ** 2) * np.sum(abs(zr[sel]) ** 2))
            if abs(c - coh) > 0.1:
                bad.append("%s band %.3g-%.3g: track correlation %.3f, asked %.3g" % (spec, a, b, c, coh))
    for b in bad:
        print("FAIL", b)
    print("road_psd: %d classes x 2 tracks x 2 estimators x %d bands, worst deviation %.1f%%"
          % (5, len(EDGES) - 1, 100 * worst))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
