"""What the simulate peers share on jounce's side: one `jounce simulate` run writing its
trajectory and its events to files in a scratch folder and reading both back
(laws_quarter.py, road_bump.py, exact_hybrid.py), the largest difference of its trajectory
from a reference on the output grid, and the closing verdict line and exit status of a peer
(the road and hybrid peers). Nothing here computes a reference: each peer's own
integration or closed form is the expected value."""
import csv
import os
import subprocess


def simulate(jounce, args, tmp):
    """jounce simulate args --out tmp/t.csv --events tmp/e.csv: the trajectory's rows and the
    events' rows (dicts by column: t, guard, direction, ...), or (None, None) with a FAIL line
    when jounce fails."""
    out, ev = os.path.join(tmp, "t.csv"), os.path.join(tmp, "e.csv")
    cmd = [jounce, "simulate", *args, "--out", out, "--events", ev]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        print("FAIL:", " ".join(cmd), "exit", p.returncode, p.stderr.strip())
        return None, None
    with open(out) as f:
        rows = list(csv.DictReader(f))
    with open(ev) as f:
        evs = list(csv.DictReader(f))
    return rows, evs


def max_error(rows, ref, columns, digits=9):
    """The largest |jounce - reference| over the rows whose time, rounded to `digits`, is a
    key of ref, and over the columns (the reference's first entries, in order); and how many
    rows were compared."""
    err, seen = 0.0, 0
    for row in rows:
        t = round(float(row["t"]), digits)
        if t in ref:
            seen += 1
            err = max([err] + [abs(float(row[c]) - ref[t][i]) for i, c in enumerate(columns)])
    return err, seen


def verdict(name, fails):
    """The peer's last line, `name: ok` or `name: FAIL`, and its exit status."""
    print(name + ":", "FAIL" if fails else "ok")
    return 1 if fails else 0
