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

    <!-- check: file=NAME -->            (before any fenced block) the block is also written to
                                         NAME in the scratch folder, for the commands after it
    <!-- check: run [skip=W1,W2] (why) --> (before a sh block) its commands must all succeed,
                                         except those whose first word is W1 or W2

Numbers in the text: a comment

    <!-- check: prose [tol=T] [status=N]
    COMMANDS
    =>
    LINES THEY PRINT, the numbers the text quotes in braces: lifts at {25.7} mm
    -->

right after a paragraph (or table, or fenced block) runs the commands and finds the lines in
order ("..." in a line stands for any text, a line "..." for lines left out); a braced number
must be written in that paragraph, and agree with the printed one to the digits it is written
with (25.7 holds for 25.65 .. 25.75); the other numbers of the line as in an output block.
The commands must exit with status N (default 0).

The commands run in a scratch folder where `build/jounce` and `jounce` are the program under
test and `build/tests/` its test programs, `docs/tools/` and `tests/` the source tree's, so that
the page's paths (build/jounce, jounce-guide/, docs/figures/, tests/peer/) work as written.

Usage: check_docs.py JOUNCE PAGE.md...            exit 0 when every block agrees
       check_docs.py --update JOUNCE PAGE.md...   rewrite the quoted lines with what was printed
                                                  (and the braced numbers, in the text too)
       check_docs.py --all-blocks JOUNCE PAGE.md... also: every sh block is checked, run or
                                                  skipped with a reason (README.md)
       --skip WORD (repeatable) says the build lacks WORD: commands starting with it are not
       run (and say so), e.g. --skip mpirun without MPI
       check_docs.py --figures FRESH COMMITTED PAGE.md...
           every figure the pages show is committed, and the gnuplot script a fresh run of
           docs/tools/figures.sh kept for it (in FRESH) is the committed one
"""
import math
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
        elif line.lstrip().startswith("<!--") and "-->" not in line:
            while i + 1 < len(lines) and "-->" not in lines[i]:
                i += 1  # a multi-line comment (a prose check) holds no block
        elif line.startswith("```"):
            lang = line[3:].strip()
            j = i + 1
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            kind = "sh" if lang in ("sh", "bash") else ("out" if lang == "" else "other")
            out.append((kind, i + 1, j, lines[i + 1:j], directive))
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


PROSE_START = re.compile(r"\s*<!-- check: prose\b(.*)$")
BRACED = re.compile(r"\{(" + NUM.pattern + r")\}")


def prose_blocks(lines):
    """(start, end, options, script, expected) for every multi-line `<!-- check: prose` comment:
    the lines before `=>` are the commands, the lines after it the output lines they must
    print, with the numbers the prose quotes written in braces."""
    out, i = [], 0
    while i < len(lines):
        m = PROSE_START.match(lines[i])
        if not m:
            i += 1
            continue
        j = i + 1
        while j < len(lines) and lines[j].strip() != "-->":
            j += 1
        body = lines[i + 1:j]
        arrow = [k for k, b in enumerate(body) if b.strip() == "=>"]
        if not arrow:
            out.append((i, j, m.group(1), None, None))
        else:
            out.append((i, j, m.group(1), body[:arrow[0]], body[arrow[0] + 1:]))
        i = j + 1
    return out


def prose_region(lines, start):
    """(first, last) lines of the text a prose check is about: the paragraph (or table, or
    fenced block) right before it, past any other check comments in between."""
    j = start - 1
    while j >= 0:
        if lines[j].strip() == "-->":
            while j >= 0 and not lines[j].lstrip().startswith("<!--"):
                j -= 1
            j -= 1
        elif lines[j].lstrip().startswith("<!-- check:"):
            j -= 1
        else:
            break
    last = j
    if j >= 0 and lines[j].startswith("```"):
        j -= 1
        while j >= 0 and not lines[j].startswith("```"):
            j -= 1
        return j, last
    while j >= 0 and lines[j].strip():
        j -= 1
    return j + 1, last


def unit_of_last_digit(token):
    """The place value of a quoted number's last digit: 0.4238498788 -> 1e-10, 3.2e-5 -> 1e-6;
    an integer is exact (0)."""
    mant, _, exp = token.lower().partition("e")
    if "." not in mant:
        return 0.0 if not exp else 10.0 ** int(exp)
    return 10.0 ** (int(exp or 0) - len(mant.split(".")[1]))


def like(token, value):
    """`value` written with the digits of `token` (its style, significant digits, exponent)."""
    mant, e, exp = token.lower().partition("e")
    decimals = len(mant.split(".")[1]) if "." in mant else 0
    if not e:
        return "%.*f" % (decimals, value) if "." in mant else "%d" % round(value)
    m, x = ("%.*e" % (decimals, value)).split("e")
    return "%s%s%d" % (m, token[len(mant)], int(x))


def prose_agrees(quoted, printed):
    if unit_of_last_digit(quoted) == 0.0:
        return int(float(quoted)) == int(float(printed))
    # the printed number rounded to the digits quoted (a half unit of the last digit)
    return abs(float(quoted) - float(printed)) <= 0.5 * unit_of_last_digit(quoted) * (1 + 1e-9)


def run(commands, work, strict=False):
    """The lines the commands print (stdout and stderr), and their exit status; `strict` stops
    at the first command that fails."""
    script = ("set -e\n" if strict else "") + "\n".join(commands)
    env = dict(os.environ, PATH=os.path.join(work, "bin") + ":" + os.environ["PATH"],
               DOCS=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    p = subprocess.run(["bash", "-c", script], cwd=work, env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    return p.stdout.split("\n"), p.returncode


def unbrace(line):
    """The output line a prose check expects, without the braces, and the indexes (among its
    numbers) of the braced ones: those the prose quotes."""
    plain, starts, pos = "", set(), 0
    for m in BRACED.finditer(line):
        plain += line[pos:m.start()]
        starts.add(len(plain))
        plain += m.group(1)
        pos = m.end()
    plain += line[pos:]
    quoted = {k for k, m in enumerate(NUM.finditer(plain)) if m.start() in starts}
    return plain, quoted


def check_prose(lines, start, end, options, script, expected, work, update):
    """One prose check: its commands print lines like the expected ones (the braced numbers to
    the digits the prose gives, the others as in an output block), and every braced number is
    written in the paragraph before it. Returns the problems; with `update`, rewrites the
    braced numbers that differ, in the check and in the paragraph, with the digits they had."""
    if script is None:
        return ["a prose check needs its commands, a line '=>', then the lines they print"]
    tol = 1e-6
    m = re.search(r"tol=([0-9.eE+-]+)", options)
    if m:
        tol = float(m.group(1))
    first, last = prose_region(lines, start)
    region = [[t.group(0).rstrip(".") for t in NUM.finditer(lines[r])]
              for r in range(first, last + 1)]
    printed, rc = run(script, work)
    problems, k = [], 0
    for e, line in enumerate(expected):
        if not line.strip() or line.strip() == "...":
            continue
        for q in BRACED.finditer(line):
            if not any(q.group(1) in toks for toks in region):
                problems.append("%s is not written in the text above the check" % q.group(1))
        plain, quoted = unbrace(line)
        want = [t.group(0) for t in NUM.finditer(plain.replace("...", " "))]

        def agrees(got):
            return all(prose_agrees(a, b) if n in quoted else same_number(a, b, tol)
                       for n, (a, b) in enumerate(zip(want, got)))

        candidates, good = [], None
        for j in range(k, len(printed)):
            for got in line_matches(plain, printed[j]):
                candidates.append((j, got))
                if agrees(got):
                    good = (j, got)
                    break
            if good:
                break
        if not candidates:
            problems.append("no printed line like: " + plain.strip())
            continue
        def distance(c):  # the alignment closest to what the text says, for the report
            return sum(abs(math.log((abs(float(b)) + 1e-300) / (abs(float(a)) + 1e-300)))
                       for n, (a, b) in enumerate(zip(want, c[1])) if n in quoted)

        j, have = good or min(candidates, key=distance)
        k = j + 1
        if good:
            continue
        problems.append("quoted: %s\n    printed: %s" % (plain.strip(), printed[j].strip()))
        if not update:
            continue
        new_line = line
        for n, old in enumerate(want):
            if n not in quoted or prose_agrees(old, have[n]):
                continue
            new = like(old, float(have[n]))
            new_line = new_line.replace("{%s}" % old, "{%s}" % new, 1)
            for r in range(first, last + 1):
                hit = [x for x in NUM.finditer(lines[r]) if x.group(0).rstrip(".") == old]
                if hit:
                    x = hit[0]
                    lines[r] = lines[r][:x.start()] + new + lines[r][x.start() + len(old):]
                    break
        lines[start + 1 + script_len(lines, start) + 1 + e] = new_line
    m = re.search(r"status=(\d+)", options)
    if rc != (int(m.group(1)) if m else 0):
        problems.append("the commands exited with status %d" % rc)
    return problems


def line_matches(plain, printed):
    """Every way the printed line can be the expected one: its text with any spacing, "..." for
    any text; yields the printed numbers standing where the expected line has numbers."""
    segs = []
    for part in plain.split("..."):
        pat, pos = "", 0
        for t in NUM.finditer(part):
            pat += re.sub(r"(\\\s)+", r"\\s*", re.escape(part[pos:t.start()]))
            pat += r"(?<![\d.])(" + NUM.pattern + ")"
            pos = t.end()
        segs.append(pat + re.sub(r"(\\\s)+", r"\\s*", re.escape(part[pos:])))
    segs = [re.compile(r"\s*" + p + (r"\s*$" if i == len(segs) - 1 else ""))
            for i, p in enumerate(segs)]

    def walk(i, pos):
        starts = [pos] if i == 0 else range(pos, len(printed) + 1)
        for p in starts:
            m = segs[i].match(printed, p)
            if not m:
                continue
            if i == len(segs) - 1:
                yield list(m.groups())
            else:
                for rest in walk(i + 1, m.end()):
                    yield list(m.groups()) + rest

    yield from walk(0, 0)


def script_len(lines, start):
    j = start + 1
    while lines[j].strip() != "=>":
        j += 1
    return j - start - 1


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


SKIP = set()  # first words of commands not to run here (--skip: what this build lacks)


def run_block(body, directive, work):
    """A sh block marked `<!-- check: run [skip=WORD,WORD] (why) -->`: its commands (a line and
    its backslash continuations) run in order and must all succeed, except those whose first
    word is in `skip` (the reason is said in the page). Returns the problems."""
    m = re.search(r"skip=([^ ]+)", directive)
    skip = (set(m.group(1).split(",")) if m else set()) | SKIP
    commands, cur = [], ""
    for line in body:
        cur += line + "\n"
        if not line.rstrip().endswith("\\"):
            commands.append(cur)
            cur = ""
    keep = [c for c in commands if c.split() and c.split()[0] not in skip]
    for c in commands:
        if c.split() and c.split()[0] in SKIP:
            print("  not run (this build has no %s): %s" % (c.split()[0], c.split("\n")[0]))
    printed, rc = run(keep, work, strict=True)
    if rc == 0:
        return []
    return ["a command failed (status %d); its last lines:" % rc] + \
        ["    " + t for t in printed[-6:] if t.strip()]


def check_page(page, work, update, all_blocks):
    """Every check of one page, in the page's order. Returns the number that failed."""
    text = open(page).read()
    lines = text.split("\n")
    events = [(b[1], "block", b) for b in blocks(text)]
    events += [(p[0] + 1, "prose", p) for p in prose_blocks(lines)]
    last_sh, ran, bad = None, {}, 0

    def report(where, problems, what):
        nonlocal bad
        if problems:
            bad += 1
            print("%s: %s" % (where, what))
            for p in problems:
                print("  " + p)
        return not problems

    for _, kind, ev in sorted(events, key=lambda e: e[0]):
        if kind == "prose":
            start, end, options, script, expected = ev
            where = "%s:%d" % (page, start + 1)
            problems = check_prose(lines, start, end, options, script, expected, work, update)
            if report(where, problems, "the text's numbers differ from the program's output"):
                print("%s: ok (prose, %d numbers)" % (where, sum(len(BRACED.findall(x)) for x in expected)))
            continue
        bkind, start, end, body, directive = ev
        where = "%s:%d" % (page, start)
        m = re.match(r"file=(\S+)", directive or "")
        if m:  # the block is also a file the later commands use
            open(os.path.join(work, m.group(1)), "w").write("\n".join(body) + "\n")
        if bkind == "sh":
            last_sh = (start, body)
            if directive and directive.startswith("run"):
                if report(where, run_block(body, directive, work), "a command does not run as written"):
                    print("%s: ok (ran)" % where)
                last_sh = None
            elif directive and directive.startswith("skip"):
                print("%s: not run (%s)" % (where, directive))
                last_sh = None
            elif all_blocks and not (ev is not None and _followed_by_output(text, start)):
                bad += 1
                print("%s: a command block that nothing checks: mark it <!-- check: run --> or "
                      "<!-- check: skip (why) -->" % where)
            continue
        if bkind != "out" or last_sh is None:
            continue
        if directive and directive.startswith("skip"):
            print("%s: skipped (%s)" % (where, directive))
            continue
        if last_sh[0] not in ran:
            ran[last_sh[0]] = run(last_sh[1], work)[0]
        problems, updated = compare(body, ran[last_sh[0]], directive)
        if report(where, problems, "%d line(s) differ from the program's output" % len(problems)):
            print("%s: ok (%d lines)" % (where, sum(1 for b in body if b.strip() and "..." not in b)))
        if update:
            lines[start:end] = updated
    if update:
        open(page, "w").write("\n".join(lines))
    return bad


def _followed_by_output(text, start):
    """Whether the sh block opening on line `start` is followed by an output block."""
    bl = blocks(text)
    for a, b in zip(bl, bl[1:]):
        if a[1] == start:
            return a[0] == "sh" and b[0] == "out"
    return False


def main(argv):
    if argv[1:2] == ["--figures"]:
        bad = check_figures(argv[2], argv[3], argv[4:])
        print("%d figure(s) differ" % bad)
        return 1 if bad else 0
    args = argv[1:]
    while "--skip" in args:
        k = args.index("--skip")
        SKIP.add(args[k + 1])
        del args[k:k + 2]
    update = "--update" in args
    all_blocks = "--all-blocks" in args
    args = [a for a in args if a not in ("--update", "--all-blocks")]
    jounce, pages = os.path.abspath(args[0]), args[1:]
    bad = 0
    with tempfile.TemporaryDirectory() as work:
        for d in ("build", "bin", "jounce-guide", "docs/figures"):
            os.makedirs(os.path.join(work, d), exist_ok=True)
        os.symlink(jounce, os.path.join(work, "build", "jounce"))
        os.symlink(jounce, os.path.join(work, "bin", "jounce"))
        os.symlink(os.path.join(work, "build"), os.path.join(work, "build-mpi"))
        # the pages' own tools (docs/tools/validation_measure.py) and the peers (tests/peer/)
        # from the source tree, the test programs (build/tests/) and the Python package
        # (build/python/) from the build under test
        tools = os.path.dirname(os.path.abspath(__file__))
        os.symlink(tools, os.path.join(work, "docs", "tools"))
        os.symlink(os.path.join(tools, "..", "..", "tests"), os.path.join(work, "tests"))
        for sub in ("tests", "python"):
            built = os.path.join(os.path.dirname(jounce), sub)
            if os.path.isdir(built):
                os.symlink(built, os.path.join(work, "build", sub))
        for page in pages:
            bad += check_page(page, work, update, all_blocks)
    print("%d check(s) differ" % bad)
    return 1 if bad and not update else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
