#!/usr/bin/python3
"""The mass dropped onto a floor of docs/models.md ("Rigid stops and dry friction") against its
closed form: every impact time and the accumulation time of the bounces.

m x'' = -k x - P off the floor (x >= 0; the floor carries P at rest), m = 1 kg,
k = 4 pi^2 N/m, P = 9.81 N, restitution e = 0.5, released from rest at x0 = 0.1 m. The first
impact comes at cos(w t1) = (P/k) / (x0 + P/k) with speed v1 = (x0 + P/k) w sin(w t1); a flight
that leaves at speed v lasts (2/w) atan(v w m / P) and lands at speed v, so the impacts are the
partial sums and the accumulation time the whole series. jounce replaces the tail of the series
by one flight and must land it within 1e-8 s of the sum (at its default tolerances), every
impact before it within 1e-8 s of the closed form.
Usage: zeno_drop.py PATH/TO/jounce [MODEL.ini]   (default: the model written out below; the
docs check passes the page's own file, so the page's model is the one checked)
"""
import csv
import math
import os
import subprocess
import sys
import tempfile

import peer_run

M, K, P, E, X0 = 1.0, 4 * math.pi ** 2, 9.81, 0.5, 0.1
MODEL = peer_run.network([("x", 1)], [("floor", "between = x ground; k1 = 39.47841760435743; "
                                            "gap_compression = 0; restitution = 0.5; "
                                            "stop_preload = 9.81")])


def closed_form(n, x0=X0):
    """The first n impact times and the accumulation time, released from rest at x0."""
    w, d = math.sqrt(K / M), P / K
    t = math.acos(d / (x0 + d)) / w
    v = (x0 + d) * w * math.sin(w * t)
    times = []
    for _ in range(2000):
        times.append(t)
        v *= E
        if v == 0.0:
            break
        t += 2.0 / w * math.atan(v * w * M / P)
    return times[:n], t


def main():
    jounce = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        model = sys.argv[2] if len(sys.argv) > 2 else os.path.join(tmp, "drop.ini")
        if len(sys.argv) <= 2:
            with open(model, "w") as f:
                f.write(MODEL)
        events = os.path.join(tmp, "ev.csv")
        subprocess.run([jounce, "simulate", "--model", model, "--ic", "x=0.1", "--t-end", "1",
                        "--events", events], check=True, stdout=subprocess.DEVNULL)
        rows = list(csv.DictReader(open(events)))
    # codes of the stop's two bits: 0 and 1 free (toggled by a bounce), 2 the last flight, 3 held
    bounces = [float(r["t"]) for r in rows if {r["from"], r["to"]} == {"0", "1"}]
    held = [float(r["t"]) for r in rows if r["to"] == "3"]
    impacts, t_inf = closed_form(len(bounces) + 1)
    print("jounce: %d bounces, then held from %.10f s" % (len(bounces), held[0] if held else -1))
    print("closed form: accumulation at %.10f s; jounce %.1e s from it, its impacts within %.1e s"
          % (t_inf, abs(held[0] - t_inf) if held else -1,
             max(abs(a - b) for a, b in zip(bounces + [float(rows[-2]["t"])], impacts))))
    ok = len(held) == 1 and rows[-1]["to"] == "3" and abs(held[0] - t_inf) < 1e-8
    ok = ok and len(bounces) >= 5 and all(abs(a - b) < 1e-8 for a, b in zip(bounces, impacts))
    # the landing that starts the last flight is an impact too
    ok = ok and abs(float(rows[-2]["t"]) - impacts[len(bounces)]) < 1e-8
    print("ok" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
