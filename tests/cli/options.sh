#!/usr/bin/env bash
# The command layer (issue 12 item 4): one integer parser (1.5 is refused by every integer
# option), `--json [FILE]` the same on every command that has it (stdout without FILE or with
# '-', the file otherwise, the same object either way), the shared options under the same
# names in every command's --help, and the new names (settle --plot-vars) beside the old.
# The JSON of `modes` is checked against the closed-form frequencies of the two-mass chain,
# not against an earlier run. Not covered because not built yet: rom and skeleton on the
# shared tables (they take no --rtol/--atol/--integrator/--json).
# Usage: options.sh PATH/TO/jounce
set -u
J=$(realpath "$1")
here=$(dirname "$(realpath "$0")")
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
PY=/usr/bin/python3
. "$here/expect.sh" # expect STATUS PATTERN -- command...: one error line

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
expect 2 "--points 10.5: not an integer" -- "$J" skeleton --model quarter-car-pwc --nnm 1 --amp-max 0.02 --points 10.5
expect 2 "--order 3.5: not an integer" -- "$J" skeleton --model quarter-car-pwc --nnm 1 --amp-max 0.02 --order 3.5
sw=("$J" sweep --job simulate "${q[@]}" --sweep ic.x1=0.01:0.02:2 --t-end 0.1 --out s.csv)
expect 2 "--threads 1.5: not an integer" -- "${sw[@]}" --threads 1.5
expect 2 "--samples 2.5: not an integer" -- "${sw[@]}" --samples 2.5
expect 2 "--seed 1.5: not an integer" -- "${sw[@]}" --seed 1.5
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
  "settle --model quarter-car-pwl --nnm 1 --amp 0.05 --order 3 --t-end 0.5"; do
  # shellcheck disable=SC2086
  "$J" $c --json > a.json 2> /dev/null && "$J" $c --json - > b.json 2> /dev/null &&
    "$J" $c --json c.json > /dev/null 2>&1 && same_json a.json b.json wall_time &&
    same_json a.json c.json wall_time && ok || bad "$c --json / - / FILE differ or fail"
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
for c in simulate compare modes nnm settle; do
  "$J" $c --help | grep -q -- "--json \[FILE\]" && ok || bad "$c --help lacks --json [FILE]"
done
for c in simulate compare modes nnm settle skeleton sweep; do
  "$J" $c --help | grep -q -- "--plot FILE" && ok || bad "$c --help lacks --plot FILE"
done
for c in simulate compare settle sweep rom; do
  h=$("$J" $c --help)
  for o in --rtol --atol --integrator --dt-out --max-rows --t-end; do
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
for c in "simulate ${q[*]} --t-end 1" "compare ${q[*]} --t-end 1" "modes ${q[*]}" "settle ${q[*]} --nnm 1 --amp 0.05"; do
  # shellcheck disable=SC2086
  expect 2 "--plot f.txt: unknown image format; use .svg, .png or .pdf" -- "$J" $c --plot f.txt
done

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
