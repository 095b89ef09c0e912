#!/usr/bin/env bash
# The command layer (issue 12 item 4): one integer parser (1.5 is refused by every integer
# option), `--json [FILE]` the same on every command that has it (stdout without FILE or with
# '-', the file otherwise, the same object either way), the shared options under the same
# names in every command's --help, and the new names (settle --plot-vars) beside the old.
# The JSON of `modes` is checked against the closed-form frequencies of the two-mass chain,
# not against an earlier run; rom's and skeleton's JSON against their own tables (the same
# numbers in both forms).
# Usage: options.sh PATH/TO/jounce
set -u
J=$(realpath "$1")
here=$(dirname "$(realpath "$0")")
. "$here/expect.sh" # expect STATUS PATTERN -- command...: one error line; ok, bad, scratch
scratch

# ---- one integer parser: 1.5 is an error for every integer option ----------------------------
q=(--model quarter-car-pwl)
expect 2 "--max-steps 2.5: not an integer" -- "$J" simulate "${q[@]}" --t-end 1 --max-steps 2.5
expect 2 "--zeno-events 2.5: not an integer" -- "$J" simulate "${q[@]}" --t-end 1 --zeno-events 2.5
expect 2 "--max-rows 1.5: not a whole number" -- "$J" compare "${q[@]}" --t-end 1 --max-rows 1.5
expect 2 "--nnm 1.5: not an integer" -- "$J" nnm "${q[@]}" --nnm 1.5
expect 2 "--order 2.5: not an integer" -- "$J" nnm "${q[@]}" --nnm 1 --order 2.5
expect 2 "--pair 2.5: not an integer" -- "$J" nnm "${q[@]}" --nnm 1 --pair 2.5
expect 2 "--order 2.5: not an integer" -- "$J" settle "${q[@]}" --nnm 1 --amp 0.05 --order 2.5
expect 2 "--nnm 1.5: not an integer" -- "$J" rom "${q[@]}" --nnm 1.5 --amp 0.02 --t-end 1
expect 2 "--order 2.5: not an integer" -- "$J" rom "${q[@]}" --nnm 1 --order 2.5 --amp 0.02 --t-end 1
expect 2 "--points 10.5: not an integer" -- "$J" skeleton --model quarter-car-pwc --nnm 1 --amp 0.02 --points 10.5
expect 2 "--order 3.5: not an integer" -- "$J" skeleton --model quarter-car-pwc --nnm 1 --amp 0.02 --order 3.5
expect 2 "--nnm 1.5: not an integer" -- "$J" skeleton --model quarter-car-pwc --nnm 1.5 --amp 0.02
expect 2 "--nnm 1.5: not an integer" -- "$J" settle "${q[@]}" --nnm 1.5 --amp 0.05
expect 2 "--branch 0.5: not a branch of this model" -- "$J" settle "${q[@]}" --nnm 1 --amp 0.05 --branch 0.5
expect 2 "--branch 0.5: not a branch of this model" -- "$J" modes "${q[@]}" --damped --branch 0.5
expect 2 "--max-steps 2.5: not an integer" -- "$J" compare "${q[@]}" --t-end 1 --max-steps 2.5
expect 2 "--max-steps 2.5: not an integer" -- "$J" rom "${q[@]}" --nnm 1 --amp 0.02 --t-end 1 --max-steps 2.5
expect 2 "--zeno-events 2.5: not an integer" -- "$J" settle "${q[@]}" --nnm 1 --amp 0.05 --zeno-events 2.5
sw=("$J" sweep --job simulate "${q[@]}" --sweep ic.x1=0.01:0.02:2 --t-end 0.1 --out s.csv)
expect 2 "--threads 1.5: not an integer" -- "${sw[@]}" --threads 1.5
expect 2 "--samples 2.5: not an integer" -- "${sw[@]}" --samples 2.5
expect 2 "--seed 1.5: not an integer" -- "${sw[@]}" --seed 1.5
expect 2 "--nnm 1.5: not an integer" -- "${sw[@]}" --nnm 1.5
expect 2 "--order 2.5: not an integer" -- "${sw[@]}" --order 2.5
expect 2 "--branch 0.5: not a branch of this model" -- "$J" sweep --job nnm "${q[@]}" --sweep amp=0.01 --out s.csv --branch 0.5
# 1e3 is a whole number, and is accepted as one
"$J" simulate "${q[@]}" --t-end 0.1 --max-steps 1e3 > /dev/null 2>&1 && ok || bad "--max-steps 1e3 refused"

# ---- --json [FILE]: stdout, '-', or a file, the same object ----------------------------------
same_json() { # same_json A B KEY...: the two files hold the same JSON but for the keys named
  $PY - "$@" << 'EOF'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
for k in sys.argv[3:]:
    a.pop(k, None), b.pop(k, None)
assert a == b, (a, b)
EOF
}
for c in "simulate --model quarter-car-pwl --ic x1=0.05 --t-end 0.5" \
  "compare --model quarter-car-pwc --ic x1=0.05 --t-end 0.5" \
  "modes --model quarter-car-linear" "nnm --model quarter-car-pwc --nnm 1 --order 3" \
  "settle --model quarter-car-pwl --nnm 1 --amp 0.05 --order 3 --t-end 0.5" \
  "rom --model quarter-car-pwl --nnm 1 --amp 0.05 --order 3 --t-end 0.5" \
  "skeleton --model quarter-car-pwc --nnm 1 --amp 0.02 --points 5"; do
  # shellcheck disable=SC2086
  "$J" $c --json > a.json 2> /dev/null && "$J" $c --json - > b.json 2> /dev/null &&
    "$J" $c --json c.json > /dev/null 2>&1 && same_json a.json b.json wall_time reduced full methods &&
    same_json a.json c.json wall_time reduced full methods && ok || bad "$c --json / - / FILE differ or fail"
done
# the JSON of modes against the closed form: two masses M, m on springs k (between) and kt
# (wheel to ground): w^2 the roots of M m w^4 - (M (k + kt) + m k) w^2 + k kt = 0
"$J" modes --model quarter-car-linear --json m.json > /dev/null 2>&1
$PY - m.json << 'EOF' && ok || bad "modes --json against the closed form"
import json, math, sys
j = json.load(open(sys.argv[1]))
M, m, k, kt = 592.25, 108.5, 55000.0, 258000.0
b = M * (k + kt) + m * k
disc = math.sqrt(b * b - 4 * M * m * k * kt)
w = sorted(math.sqrt((b + s * disc) / (2 * M * m)) for s in (-1, 1))
got = [x["omega"] for x in j["modes"]]
assert all(abs(g - e) <= 1e-9 * e for g, e in zip(got, w)), (got, w)
EOF
# a word after --json that is an option is not taken as its file
"$J" simulate --model quarter-car-pwl --t-end 0.1 --json --out o.csv > j.txt 2> /dev/null &&
  [ -s o.csv ] && $PY -c 'import json,sys; json.load(open(sys.argv[1]))' j.txt && ok ||
  bad "--json followed by --out"

# ---- the same names in every command ----------------------------------------------------------
for c in simulate compare modes nnm settle rom skeleton sweep frc; do
  "$J" $c --help | grep -q -- "--json \[FILE\]" && ok || bad "$c --help lacks --json [FILE]"
done
# the JSON holds what the table prints: rom's per-state errors and skeleton's comparison with
# shooting (the table's %.4e and %.3e of the same numbers)
"$J" rom "${q[@]}" --nnm 1 --amp 0.05 --order 3 --t-end 0.5 > rt.txt 2>&1 &&
  "$J" rom "${q[@]}" --nnm 1 --amp 0.05 --order 3 --t-end 0.5 --json rj.json > /dev/null 2>&1 &&
  $PY - rt.txt rj.json << 'EOF' && ok || bad "rom: the JSON and the table differ"
import json, sys
rows = {l.split()[0]: l.split()[1:] for l in open(sys.argv[1]) if l[:1] == "x" and len(l.split()) == 4}
j = json.load(open(sys.argv[2]))
assert len(j["states"]) == 4 == len(rows), (rows, j["states"])
for s in j["states"]:
    r = rows[s["state"]]
    assert "%.4e" % s["max_error"] == r[0] and "%.4e" % s["max_full"] == r[1], (s, r)
w = [l for l in open(sys.argv[1]) if l.startswith("worst position error")][0]
assert "%.3e" % j["worst_relative_position_error"] in w, (w, j)
sw = [l for l in open(sys.argv[1]) if l.startswith("switches:")][0]
assert sw.startswith("switches: reduced %d, full %d; the first %d agree" % (
    j["switches"]["reduced"], j["switches"]["full"], j["switches"]["agree"])), (sw, j["switches"])
EOF
"$J" skeleton --model quarter-car-pwc --nnm 1 --amp 0.02 --points 5 > st.txt 2>&1 &&
  "$J" skeleton --model quarter-car-pwc --nnm 1 --amp 0.02 --points 5 --json sj.json > /dev/null 2>&1 &&
  $PY - st.txt sj.json << 'EOF' && ok || bad "skeleton: the JSON and the table differ"
import json, sys
text = open(sys.argv[1]).read()
m = json.load(open(sys.argv[2]))["methods"]
assert set(m) == {"harmonic", "shooting", "nnm"}, m
for k in ("harmonic", "nnm"):
    d = m[k]["against_shooting"]
    assert "%s against shooting: max relative frequency difference %.3e" % (k, d["max_relative_difference"]) in text, (k, d)
    assert "%d points compared" % d["compared"] in text
assert "shooting: %d of %d orbits" % (m["shooting"]["unstable"], m["shooting"]["points"]) in text
EOF
# skeleton: --amp is the name, --amp-max the old spelling (the same curves, the messages name
# the one given); --plot-vars names the second panel's coordinate, as in the other commands
"$J" skeleton --model quarter-car-pwc --nnm 1 --amp 0.02 --points 5 --out a1.csv > /dev/null 2>&1 &&
  "$J" skeleton --model quarter-car-pwc --nnm 1 --amp-max 0.02 --points 5 --out a2.csv > /dev/null 2>&1 &&
  cmp -s a1.csv a2.csv && ok || bad "skeleton --amp and --amp-max differ"
expect 2 "--amp-max 5deg: '5deg' is an angle" -- "$J" skeleton --model quarter-car-pwc --nnm 1 --amp-max 5deg
expect 2 "--amp 5deg: '5deg' is an angle" -- "$J" skeleton --model quarter-car-pwc --nnm 1 --amp 5deg
expect 2 "--model, --nnm and --amp are required" -- "$J" skeleton --model quarter-car-pwc --nnm 1
expect 2 "--plot-vars needs --plot FILE" -- "$J" skeleton --model quarter-car-pwc --nnm 1 --amp 0.02 --plot-vars x2
expect 2 "--plot-vars x9: no such coordinate" -- "$J" skeleton --model quarter-car-pwc --nnm 1 --amp 0.02 --plot-vars x9 --plot s.png
# skeleton integrates with the shared options: its defaults given explicitly change nothing,
# other tolerances and another integrator reach shooting and the nnm method
k=("$J" skeleton --model quarter-car-pwc --nnm 1 --amp 0.05 --points 10 --method shooting)
"${k[@]}" --out k1.csv > /dev/null 2>&1 &&
  "${k[@]}" --rtol 1e-11 --atol 1e-13 --integrator auto --out k2.csv > /dev/null 2>&1 &&
  "${k[@]}" --rtol 1e-8 --atol 1e-10 --integrator cvode-bdf-klu --out k3.csv > /dev/null 2>&1 &&
  cmp -s k1.csv k2.csv && ! cmp -s k1.csv k3.csv && ok || bad "skeleton --rtol/--atol/--integrator"
expect 2 "--rtol 1: out of range" -- "${k[@]}" --rtol 1
expect 2 "--integrator euler: unknown" -- "${k[@]}" --integrator euler
# rom: --plot-vars names the slave drawn beside the master
expect 2 "--plot-vars needs --plot FILE" -- "$J" rom "${q[@]}" --nnm 1 --amp 0.02 --t-end 1 --plot-vars x2
expect 2 "--plot-vars x1 is the master" -- "$J" rom "${q[@]}" --nnm 1 --amp 0.02 --t-end 1 --plot-vars x1 --plot r.png
expect 2 "--dt-out 0: the comparison grid needs a spacing > 0" -- "$J" rom "${q[@]}" --nnm 1 --amp 0.02 --t-end 1 --dt-out 0
# sweep: --plot-vars is the name of the column drawn (--plot-value the old spelling)
expect 2 "--out - and --json - are the same file" -- "${sw[@]/s.csv/-}" --json
"$J" sweep --help | grep -q -- "--plot-vars COL" && ok || bad "sweep --help lacks --plot-vars"
for c in simulate compare modes nnm settle skeleton sweep; do
  "$J" $c --help | grep -q -- "--plot FILE" && ok || bad "$c --help lacks --plot FILE"
done
for c in simulate compare settle sweep rom; do
  h=$("$J" $c --help)
  for o in --rtol --atol --integrator --dt-out --max-rows --t-end; do
    printf '%s' "$h" | grep -q -- "$o" && ok || bad "$c --help lacks $o"
  done
done
for c in skeleton frc; do
  h=$("$J" $c --help)
  for o in --rtol --atol --integrator; do
    printf '%s' "$h" | grep -q -- "$o" && ok || bad "$c --help lacks $o"
  done
done
# the solver group (rk4-fixed's step, the step and chattering limits) wherever one run is
# integrated from the command line (a sweep's cases take the integrator and tolerances only)
for c in simulate compare settle rom; do
  h=$("$J" $c --help)
  for o in --h-fixed --max-steps --zeno-events --zeno-window; do
    printf '%s' "$h" | grep -q -- "$o" && ok || bad "$c --help lacks $o"
  done
done
# rom integrates both models with the tolerances given
r=("$J" rom "${q[@]}" --nnm 1 --amp 0.02 --t-end 1 --order 3)
expect 2 "--rtol 1: out of range" -- "${r[@]}" --rtol 1
expect 2 "--integrator euler: unknown" -- "${r[@]}" --integrator euler
"${r[@]}" > r1.txt 2>&1 && "${r[@]}" --rtol 1e-5 --atol 1e-8 --integrator cvode-bdf-klu > r2.txt 2>&1 &&
  ! cmp -s <(grep '^x' r1.txt) <(grep '^x' r2.txt) && ok || bad "rom --rtol: no effect or failure"
# an option the command does not take is refused by name, in every command
for c in simulate compare modes nnm settle rom skeleton sweep show models demo; do
  expect 2 "unknown or incomplete option '--frobnicate'" -- "$J" $c --frobnicate
done
# settle: --plot-vars is the name, --show the old spelling; both need --plot
expect 2 "--plot-vars chooses what --plot draws" -- "$J" settle "${q[@]}" --nnm 1 --amp 0.05 --plot-vars x2
expect 2 "--plot-vars chooses what --plot draws" -- "$J" settle "${q[@]}" --nnm 1 --amp 0.05 --show x2
expect 2 "--plot-vars x1 is the master" -- "$J" settle "${q[@]}" --nnm 1 --amp 0.05 --plot p.png --plot-vars x1
# one --plot check for every command that draws
for c in "simulate ${q[*]} --t-end 1" "compare ${q[*]} --t-end 1" "modes ${q[*]}" "settle ${q[*]} --nnm 1 --amp 0.05" \
  "rom ${q[*]} --nnm 1 --amp 0.05 --t-end 1" "skeleton ${q[*]} --nnm 1 --amp 0.05" \
  "nnm ${q[*]} --nnm 1 --surface s.csv" "sweep --job simulate ${q[*]} --sweep ic.x1=0.01,0.02 --t-end 1 --out s.csv"; do
  # shellcheck disable=SC2086
  expect 2 "--plot f.txt: unknown image format; use .svg, .png or .pdf" -- "$J" $c --plot f.txt
done

# the mode options are one table entry each (cli/command.c): the same range and the same error in
# every command that takes them (1 .. 40 as the --help texts say), refused by name elsewhere
for c in "nnm ${q[*]}" "settle ${q[*]} --amp 0.05" "skeleton ${q[*]} --amp 0.05" \
  "rom ${q[*]} --amp 0.05 --t-end 1" "frc ${q[*]} --force mass=x1,amplitude=1 --freq 1:2 --method rom" \
  "sweep --job settle ${q[*]} --sweep amp=0.01,0.02 --t-end 1 --out s.csv"; do
  # shellcheck disable=SC2086
  expect 2 "--order 41: out of range, allowed 1 .. 40" -- "$J" $c --nnm 1 --order 41
  # shellcheck disable=SC2086
  expect 2 "--nnm 1001: out of range, allowed 1 .. 1000" -- "$J" $c --nnm 1001
done
expect 2 "unknown or incomplete option '--master'" -- "$J" frc "${q[@]}" --force mass=x1,amplitude=1 --freq 1:2 --master x1
expect 2 "--threads 0: out of range, allowed 1 .. 1024" -- "$J" settle "${q[@]}" --nnm 1 --amp 0.05 --sweep amp=0.01,0.02 --out m.csv --threads 0
expect 2 "--threads 0: out of range, allowed 1 .. 1024" -- "${sw[@]}" --threads 0

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
