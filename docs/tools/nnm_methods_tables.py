#!/usr/bin/python3
"""The tables and ratios of docs/nnm-methods.md, printed from the files docs/tools/nnm_methods.sh
writes (nnm-methods.csv: amp, method, order, residual, drift as `jounce nnm --check` printed
them; nnm-methods-backbone.csv: the shooting frequency and the normal form's f(A) at orders 5,
9, 15), so that the page and the files cannot drift apart (docs_check binds the page's numbers
to this output), and a fresh partial run compared with the committed files.
Usage: nnm_methods_tables.py residual|drift|reach|ratios|backbone DIR
       nnm_methods_tables.py compare DIR FRESH_DIR    the rows FRESH_DIR has, to 2 digits
"""
import csv
import os
import sys

METHODS = ("graph", "param-nf", "param-graph")
ORDERS = (5, 9, 15)


def load(d):
    rows = {}
    for r in csv.DictReader(open(os.path.join(d, "nnm-methods.csv"))):
        rows[(r["amp"], r["method"], int(r["order"]))] = (float(r["residual"]), float(r["drift"]))
    amps = sorted({k[0] for k in rows}, key=float)
    return rows, amps


def e1(x):
    m, e = ("%.1e" % x).split("e")
    return "%se%d" % (m, int(e))


def table(d, col):
    rows, amps = load(d)
    for a in amps:
        print("| %s | %s |" % (a, " | ".join(e1(rows[(a, m, k)][col]) for k in ORDERS for m in METHODS)))


def reach(d):
    """Per order and method, the largest amplitude up to which every amplitude has measure / A
    at most 0.1 % (1 %)."""
    rows, amps = load(d)
    for k in ORDERS:
        cells = []
        for m in METHODS:
            parts = []
            for col in (0, 1):
                r = []
                for lim in (1e-3, 1e-2):
                    best = None
                    for a in amps:
                        if rows[(a, m, k)][col] / float(a) > lim:
                            break
                        best = a
                    r.append(best or "-")
                parts.append("%s (%s)" % tuple(r))
            cells.append(", ".join(parts) + " m")
        print("| %d | %s |" % (k, " | ".join(cells)))


def ratios(d):
    rows, amps = load(d)
    for a in ("0.05", "0.075", "0.08", "0.09", "0.1"):
        for c, name in ((0, "residual"), (1, "drift")):
            q = [rows[(a, m, 9)][c] / rows[(a, m, 15)][c] for m in METHODS]
            print("order 9 / order 15 %s at %s m: %.2g to %.2g" % (name, a, min(q), max(q)))
    # measures below 1e-11 m are rounding (the residual) and the integrator (the drift)
    for lo, hi, label in (("0.01", "0.09", "up to 0.09 m"), ("0.1", "0.1", "at 0.1 m")):
        sel = [a for a in amps if float(lo) <= float(a) <= float(hi)]
        for m in ("param-nf", "param-graph"):
            q = [rows[(a, m, k)][c] / rows[(a, "graph", k)][c] for a in sel for k in ORDERS
                 for c in (0, 1) if min(rows[(a, m, k)][c], rows[(a, "graph", k)][c]) > 1e-11]
            print("%s against graph %s: %.2g to %.2g" % (m, label, min(q), max(q)))
    print("normal form against graph style, order-15 drift at 0.1 m: %.2g"
          % (rows[("0.1", "param-nf", 15)][1] / rows[("0.1", "param-graph", 15)][1]))


def backbone(d):
    for r in csv.DictReader(open(os.path.join(d, "nnm-methods-backbone.csv"))):
        s = float(r["shooting_hz"])
        print("| %s | %s | %s |" % (r["amp"], r["shooting_hz"], " | ".join(
            e1(abs(float(r["nf%d_hz" % k]) - s) / s) for k in ORDERS)))


def compare(d, fresh):
    rows, _ = load(d)
    new, amps = load(fresh)
    bad = [k for k in new if k not in rows or any(e1(x) != e1(y) for x, y in zip(new[k], rows[k]))]
    for k in bad:
        print("differs: %s %s order %d: committed %s, now %s" % (k + (rows.get(k), new[k])))
    print("%d of %d rows at %s m as committed (2 digits)" % (len(new) - len(bad), len(new),
                                                               ", ".join(amps)))
    return 1 if bad else 0


def main(argv):
    what, d = argv[1], argv[2]
    if what == "compare":
        return compare(d, argv[3])
    {"residual": lambda: table(d, 0), "drift": lambda: table(d, 1), "reach": lambda: reach(d),
     "ratios": lambda: ratios(d), "backbone": lambda: backbone(d)}[what]()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
