#!/usr/bin/python3
"""Reruns the commands a page of docs/ quotes and compares what they print with what the page
says they print.

A page pairs a ```sh block of commands with the plain ``` block after it (the output). Every
quoted output line is matched, in order, with a line the commands print that has the same text
once its numbers are taken out; then its numbers are compared: integers exactly, the others to
a relative 1e-6 of the larger (the digits printed; below 1e-12 both are rounding), except
numbers followed by "ms" (timings).
A line of the page that holds "..." stands for lines left out. An HTML comment right before an
output block changes the rules for that block:

    <!-- check: skip (why) -->           not rerun (the reason is said in the page)
    <!-- check: tol=1e-3 -->             relative tolerance for the floats of the block
    <!-- check: ignore-field=3 -->       the 3rd field (whitespace-separated) of every line is
                                         a timing too

The commands run in a scratch folder where `build/jounce` and `jounce` are the program under
test and `build/tests/` its test programs, `docs/tools/` and `tests/` the source tree's, so that
the page's paths (build/jounce, jounce-guide/, docs/figures/, tests/peer/) work as written.

Usage: check_docs.py JOUNCE PAGE.md...            exit 0 when every block agrees
       check_docs.py --update JOUNCE PAGE.md...   rewrite the quoted lines with what was printed
       check_docs.py --figures FRESH COMMITTED PAGE.md...
           every figure the pages show is committed, and the gnuplot script a fresh run of
           docs/tools/figures.sh kept for it (in FRESH) is the committed one
"""
import os
import re
import subprocess
import sys
import tempfile

NUM = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def blocks(text):
    """(kind, start, end, body, directive) for every fenced block; kind 'sh' or 'out'."""
    lines = text.split("\n")
    out, i, directive = [], 0, None
    while i < len(lines):
        line = lines[i]
        m = re.match(r"\s*<!-- check: (.*) -->\s*$", line)
        if m:
            directive = m.group(1)
        elif line.startswith("```"):
            lang = line[3:].strip()
            j = i + 1
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            kind = "sh" if lang in ("sh", "bash") else ("out" if lang == "" else "other")
            out.append((kind, i + 1, j, lines[i + 1:j], directive if kind == "out" else None))
            if kind == "out":
                directive = None
            i = j
        elif line.strip() and not line.startswith("<!--"):
            pass
        i += 1
    return out


def shape(line):
    return re.sub(r"\s+", " ", NUM.sub("#", line)).strip()


def numbers(line, ignore_field):
    """The numbers of a line, each with a flag: compare it (True) or not (a timing)."""
    res = []
    fields = line.split()
    skip_spans = []
    if ignore_field:
        pos = 0
        for k, f in enumerate(fields):
            pos = line.index(f, pos)
            if k + 1 == ignore_field:
                skip_spans.append((pos, pos + len(f)))
            pos += len(f)
    for m in NUM.finditer(line):
        after = line[m.end():m.end() + 3]
        timing = after.lstrip().startswith("ms") or any(a <= m.start() < b for a, b in skip_spans)
        res.append((m.group(0), not timing))
    return res


def same_number(a, b, tol):
    if re.fullmatch(r"[-+]?\d+", a) and re.fullmatch(r"[-+]?\d+", b):
        return int(a) == int(b)
    x, y = float(a), float(b)
    # below 1e-12 a printed number is rounding (a deviation of 2e-16 at the start)
    return abs(x - y) <= tol * max(abs(x), abs(y)) or max(abs(x), abs(y)) < 1e-12


def compare(expected, actual, directive):
    """Returns (problems, updated expected lines)."""
    tol, ignore_field = 1e-6, 0
    if directive:
        m = re.search(r"tol=([0-9.eE+-]+)", directive)
        if m:
            tol = float(m.group(1))
        m = re.search(r"ignore-field=(\d+)", directive)
        if m:
            ignore_field = int(m.group(1))
    problems, updated, k = [], [], 0
    for line in expected:
        if "..." in line or not line.strip():
            updated.append(line)
            continue
        want = shape(line)
        candidates = [j for j in range(k, len(actual)) if shape(actual[j]) == want]
        if not candidates:
            problems.append("no printed line like: " + line)
            updated.append(line)
            continue

        def agrees(got):
            return all(not check or same_number(a, b, tol) for (a, check), (b, _) in
                       zip(numbers(line, ignore_field), numbers(got, ignore_field)))

        # after an elision the quoted line is the one whose numbers agree, not the first of
        # its shape
        good = [j for j in candidates if agrees(actual[j])]
        j = good[0] if good else candidates[0]
        got = actual[j]
        k = j + 1
        if not good:
            problems.append("quoted: %s\n    printed: %s" % (line.strip(), got.strip()))
        updated.append(line if good else got)  # a line that agrees keeps its timings
    return problems, updated


def run(commands, work):
    script = "\n".join(commands)
    env = dict(os.environ, PATH=os.path.join(work, "bin") + ":" + os.environ["PATH"])
    p = subprocess.run(["bash", "-c", script], cwd=work, env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    return p.stdout.split("\n")


def check_figures(fresh, committed, pages):
    """Every figure a page shows is in `committed` and was remade in `fresh` (except those of
    another script, named in NOT_JOUNCE), and the gnuplot script jounce kept for it now is the
    committed one: the same lines, numbers to 1e-6."""
    not_jounce = {"nnm-methods.png": "docs/tools/nnm_methods.sh",
                  "python-heave.png": "python/examples/heave_figure.py (matplotlib)"}
    bad = 0
    shown = set()
    for page in pages:
        for m in re.finditer(r"!\[[^]]*\]\(figures/([^)]+)\)", open(page).read()):
            shown.add(m.group(1))
    for name in sorted(shown):
        if not os.path.exists(os.path.join(committed, name)):
            print("figure %s: shown but not in %s" % (name, committed))
            bad += 1
            continue
        if name in not_jounce:
            print("figure %s: made by %s" % (name, not_jounce[name]))
            continue
        gp = os.path.splitext(name)[0] + ".gp"
        if not os.path.exists(os.path.join(fresh, gp)):
            print("figure %s: docs/tools/figures.sh does not make it" % name)
            bad += 1
            continue
        if not os.path.exists(os.path.join(committed, gp)):
            print("figure %s: its script %s is not committed" % (name, gp))
            bad += 1
            continue
        new = open(os.path.join(fresh, gp)).read().split("\n")
        old = open(os.path.join(committed, gp)).read().split("\n")
        problems, _ = compare(old, new, None)
        if len(new) != len(old) or problems:
            print("figure %s: drawn differently now (%d lines differ); rerun docs/tools/figures.sh"
                  % (name, max(len(problems), 1)))
            for p in problems[:5]:
                print("  " + p)
            bad += 1
        else:
            print("figure %s: ok" % name)
    return bad


def main(argv):
    if argv[1:2] == ["--figures"]:
        bad = check_figures(argv[2], argv[3], argv[4:])
        print("%d figure(s) differ" % bad)
        return 1 if bad else 0
    update = argv[1:2] == ["--update"]
    args = argv[2:] if update else argv[1:]
    jounce, pages = os.path.abspath(args[0]), args[1:]
    bad = 0
    with tempfile.TemporaryDirectory() as work:
        for d in ("build", "bin", "jounce-guide", "docs/figures"):
            os.makedirs(os.path.join(work, d), exist_ok=True)
        os.symlink(jounce, os.path.join(work, "build", "jounce"))
        os.symlink(jounce, os.path.join(work, "bin", "jounce"))
        # the pages' own tools (docs/tools/validation_measure.py) and the peers (tests/peer/)
        # from the source tree, the test programs (build/tests/) from the build under test
        tools = os.path.dirname(os.path.abspath(__file__))
        os.symlink(tools, os.path.join(work, "docs", "tools"))
        os.symlink(os.path.join(tools, "..", "..", "tests"), os.path.join(work, "tests"))
        built = os.path.join(os.path.dirname(jounce), "tests")
        if os.path.isdir(built):
            os.symlink(built, os.path.join(work, "build", "tests"))
        for page in pages:
            text = open(page).read()
            lines = text.split("\n")
            last_sh, ran = None, {}
            for kind, start, end, body, directive in blocks(text):
                if kind == "sh":
                    last_sh = (start, body)
                    continue
                if kind != "out" or last_sh is None:
                    continue
                where = "%s:%d" % (page, start)
                if directive and directive.startswith("skip"):
                    print("%s: skipped (%s)" % (where, directive))
                    continue
                if last_sh[0] not in ran:
                    ran[last_sh[0]] = run(last_sh[1], work)
                problems, updated = compare(body, ran[last_sh[0]], directive)
                if problems:
                    bad += 1
                    print("%s: %d line(s) differ from the program's output" % (where, len(problems)))
                    for p in problems:
                        print("  " + p)
                else:
                    print("%s: ok (%d lines)" % (where, sum(1 for b in body if b.strip() and "..." not in b)))
                if update:
                    lines[start:end] = updated
            if update:
                open(page, "w").write("\n".join(lines))
    print("%d block(s) differ" % bad)
    return 1 if bad and not update else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
