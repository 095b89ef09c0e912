#!/usr/bin/python3
"""Share of instructions by layer (bench/run builds with -g, for the file names): runs a command under callgrind (collection toggled on
jn_bench's run_once, or on a peer's run function), reads callgrind_annotate's self cost per
function and groups the functions by the file they come from. Prints CSV rows
`what,layer,instructions,share` for bench/summary.py's profile table.
  bench/tools/profile.py WHAT TOGGLE -- CMD ARGS..."""
import os
import re
import subprocess
import sys
import tempfile

LAYERS = [  # (layer, pattern on "file:function"), first match wins; no commas (CSV)
    ("model right-hand side and guards (models/; the peer's f_car)", r"^models/|^bench/peers/fullcar|:f_car\b|:velocities\b"),
    ("DOP853 steps and dense output and location (core/erk.c; the peer's loop)",
     r"^core/erk\.c|^bench/peers/plain_dop853"),
    ("simulator and switching (core/ switching/)", r"^(core|switching)/"),
    ("analysis (analysis/)", r"^analysis/"),
    ("SUNDIALS (CVODE ARKODE vectors)", r"sundials|cvode|arkode|nvector"),
    ("KLU", r"klu|amd|colamd|btf"),
    ("libc and libm (memcpy pow)", r"string/|math/|libc|libm|sysdeps"),
    ("benchmark driver (grid and events)", r"^bench/"),
]


def main():
    what, toggle = sys.argv[1], sys.argv[2]
    cmd = sys.argv[sys.argv.index("--") + 1:]
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "cg.out")
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                        f"--toggle-collect={toggle}"] + cmd,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        ann = subprocess.run(["callgrind_annotate", "--threshold=100", "--auto=no", out],
                             capture_output=True, text=True, check=True).stdout
    totals, total = {}, 0
    for line in ann.splitlines():
        m = re.match(r"\s*([\d,]+)\s+\([\s\d.]+%\)\s+(\S.*)$", line)
        if not m or "PROGRAM TOTALS" in line:
            continue
        ir, where = int(m.group(1).replace(",", "")), m.group(2)
        where = where.replace(os.getcwd() + "/", "")
        layer = next((name for name, pat in LAYERS if re.search(pat, where)), "other")
        totals[layer] = totals.get(layer, 0) + ir
        total += ir
    for name, _ in LAYERS + [("other", "")]:
        if totals.get(name):
            print(f"{what},{name},{totals[name]},{totals[name] / total:.4f}")


if __name__ == "__main__":
    main()
