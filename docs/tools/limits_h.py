#!/usr/bin/python3
"""The sizes include/jounce/limits.h defines, evaluated (`#define JN_X (64L << 20)` -> 67108864),
for the pages that quote them: docs_check binds docs/limits.md's numbers to this output, so
that a changed limit shows up as a stale page.
Usage: limits_h.py PATH/TO/limits.h NAME...   prints NAME = value, MiB where it is a size
"""
import re
import sys


def main():
    text = open(sys.argv[1]).read()
    values = {}
    for name, expr in re.findall(r"#define (JN_\w+) (.+)", text):
        expr = re.sub(r"/\*.*", "", expr)
        expr = re.sub(r"(\d+)L\b", r"\1", expr)
        try:
            values[name] = eval(expr, {}, dict(values))
        except (NameError, SyntaxError):
            pass
    for name in sys.argv[2:]:
        v = values[name]
        extra = " (%g MiB)" % (v / 2 ** 20) if name.endswith("BYTES") else ""
        print("%s = %s%s" % (name, v, extra))
    return 0


if __name__ == "__main__":
    sys.exit(main())
