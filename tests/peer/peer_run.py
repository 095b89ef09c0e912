"""What the peers share on jounce's side: a network model file's text from its masses and
elements (the network peers); one `jounce simulate` run writing its
trajectory and its events to files in a scratch folder and reading both back, with its JSON
summary where asked (laws_quarter.py, road_bump.py, exact_hybrid.py, wide_hybrid.py), the
largest difference of its trajectory from a reference on the output grid, and the closing
verdict line and exit status of a peer (the road and hybrid peers). Nothing here computes a
reference: each peer's own
integration or closed form is the expected value."""
import csv
import json
import os
import subprocess


def network(masses, elements):
    """A network model file: masses (name, kg) and elements (name, its keys as one line,
    "between = a ground; k1 = 1000; ..."), in that order."""
    text = "[model]\ntype = network\n"
    for name, mass in masses:
        text += "[mass.%s]\nmass = %r\n" % (name, mass)
    for name, keys in elements:
        text += "[element.%s]\n%s\n" % (name, keys.strip().replace("; ", "\n"))
    return text


def read_csv(path):
    """A CSV file's rows as dicts by column."""
    with open(path) as f:
        return list(csv.DictReader(f))


def simulate_rows(jounce, args, tmp, extra=()):
    """jounce simulate args --out tmp/t.csv (and the arguments extra): the trajectory's rows
    and the run, or (None, None) with a FAIL line when jounce fails."""
    out = os.path.join(tmp, "t.csv")
    cmd = [jounce, "simulate", *args, *extra, "--out", out]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        print("FAIL:", " ".join(cmd), "exit", p.returncode, p.stderr.strip())
        return None, None
    return read_csv(out), p


def simulate_json(jounce, args, tmp):
    """jounce simulate args --json --out tmp/t.csv --events tmp/e.csv: the summary (the JSON
    on stdout, as a dict), the trajectory's rows and the events' rows (dicts by column: t,
    guard, direction, ...), or (None, None, None) with a FAIL line when jounce fails."""
    ev = os.path.join(tmp, "e.csv")
    rows, p = simulate_rows(jounce, args, tmp, ("--json", "--events", ev))
    if rows is None:
        return None, None, None
    return json.loads(p.stdout), rows, read_csv(ev)


def simulate(jounce, args, tmp):
    """The same without the summary: the trajectory's rows and the events' rows, or
    (None, None)."""
    _, rows, evs = simulate_json(jounce, args, tmp)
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


def report(ok, line):
    """A check's line, with `ok` or `FAIL` after it; 1 when it failed (to add to a peer's
    count of failures), else 0."""
    print(line, "ok" if ok else "FAIL")
    return 0 if ok else 1


def verdict(name, fails):
    """The peer's last line, `name: ok` or `name: FAIL`, and its exit status."""
    print(name + ":", "FAIL" if fails else "ok")
    return 1 if fails else 0
