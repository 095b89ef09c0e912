#!/usr/bin/python3
"""The shared library's interface is exactly what the public headers declare.

Reads every include/jounce/*.h, takes each function declared at file scope (comments,
preprocessor lines, struct/enum bodies and typedefs stripped), requires JN_API on each, and
compares the set of names with the symbols that `nm -D --defined-only` finds in libjounce.so.
Fails on a declaration without JN_API, on a declared function the library does not export
(declared but never defined, or defined static) and on an exported symbol no header declares
(a helper that lost its hidden visibility), and on a header the umbrella jounce.h does not
include. Nothing here comes from jounce's own output: the headers are the specification, nm
reads the ELF dynamic symbol table.

usage: public_symbols.py INCLUDE_DIR LIBJOUNCE_SO
"""
import glob
import os
import re
import subprocess
import sys


def strip(text):
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    text = re.sub(r"^\s*#.*?(?<!\\)$", " ", text, flags=re.M)  # preprocessor lines
    text = text.replace('extern "C" {', " ")
    # Remove brace blocks (struct and enum bodies) innermost first; the lone '}' closing
    # extern "C" has no opening brace left and is dropped below.
    while True:
        new = re.sub(r"\{[^{}]*\}", " ", text)
        if new == text:
            break
        text = new
    return text.replace("}", " ")


def declarations(path):
    """(name, has_jn_api) for every function declared at file scope in `path`."""
    out = []
    with open(path, encoding="utf-8") as f:
        text = strip(f.read())
    for stmt in text.split(";"):
        stmt = " ".join(stmt.split())
        if not stmt or "(" not in stmt:
            continue
        words = stmt.split()
        if words[0] == "typedef" or "static" in words:
            continue
        m = re.search(r"([A-Za-z_][A-Za-z0-9_]*)\s*\(", stmt)
        if not m:
            continue
        out.append((m.group(1), bool(re.match(r"JN_API\b", stmt))))
    return out


def exported(lib):
    res = subprocess.run(["nm", "-D", "--defined-only", lib], capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit("public_symbols: nm failed on %s: %s" % (lib, res.stderr.strip()))
    names = set()
    for line in res.stdout.splitlines():
        parts = line.split()
        if len(parts) >= 2:
            names.add(parts[-1].split("@")[0])
    return names


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    inc, lib = sys.argv[1], sys.argv[2]
    headers = sorted(glob.glob(os.path.join(inc, "jounce", "*.h")))
    if not headers:
        sys.exit("public_symbols: no headers in %s/jounce" % inc)
    declared, bad = {}, []
    for h in headers:
        for name, api in declarations(h):
            declared[name] = os.path.basename(h)
            if not api:
                bad.append("%s: %s is declared without JN_API" % (os.path.basename(h), name))
    if not declared:
        sys.exit("public_symbols: found no declarations (parser broken?)")
    with open(os.path.join(inc, "jounce", "jounce.h"), encoding="utf-8") as f:
        umbrella = set(re.findall(r'^\s*#\s*include\s+"jounce/([^"]+)"', f.read(), re.M))
    for h in headers:
        b = os.path.basename(h)
        if b != "jounce.h" and b not in umbrella:
            bad.append("jounce.h does not include jounce/%s" % b)
    syms = exported(lib)
    missing = sorted(set(declared) - syms)
    extra = sorted(syms - set(declared))
    for n in missing:
        bad.append("%s: %s is declared but not exported by %s" % (declared[n], n, lib))
    for n in extra:
        bad.append("%s exports %s, which no public header declares" % (lib, n))
    if bad:
        print("\n".join(bad))
        print("public_symbols: %d problems (%d declared, %d exported)"
              % (len(bad), len(declared), len(syms)))
        return 1
    print("public_symbols: %d functions declared in %d headers, exactly the %d symbols exported"
          % (len(declared), len(headers), len(syms)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
