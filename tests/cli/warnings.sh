#!/usr/bin/env bash
# The run warnings (issue 11: jn_sim_warning) in every command that integrates, not only in
# simulate (tests/cli/numerics.sh): compare and rom name the run that warned, settle prints its
# run's, and a sweep counts them per case in a `warnings` column and says which cases warned.
# What must warn is fixed by the documentation, not by an earlier run: tolerances looser than
# rtol 1e-3 warn and rtol 1e-3 itself does not (docs/theory.md, "When a run warns"), and
# rk4-fixed warns when h times the spectral radius of the Jacobian exceeds 2.83, the radius of
# the quarter car's wheel mode being close to its closed form sqrt((k + kt) / m_wheel) =
# sqrt(313000 / 108.5) = 53.7 1/s (h 0.06: 3.2, warns; h 0.04: 2.1, does not); a tyre of
# 2e11 N/m puts it at sqrt(2e11 / 108.5) = 42900 1/s, beyond 2.83 / 1e-4 at the default step.
# Usage: warnings.sh PATH/TO/jounce
set -u
J=$(realpath "$1")
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
PY=/usr/bin/python3

# warned N PATTERN FILE: FILE has exactly N lines 'jounce: warning: ' matching PATTERN and no
# other warning line
warned() {
  local n=$1 p=$2 f=$3
  [ "$(grep -cE "^jounce: warning: $p" "$f")" -eq "$n" ] &&
    [ "$(grep -c '^jounce: warning: ' "$f")" -eq "$n" ]
}
# json_warnings FILE N PREFIX...: the JSON's warnings array has N entries, entry i starting
# with PREFIX i (when given)
json_warnings() {
  $PY - "$@" << 'EOF'
import json, sys
w = json.load(open(sys.argv[1]))["warnings"]
n, prefixes = int(sys.argv[2]), sys.argv[3:]
assert len(w) == n, w
assert all(x.startswith(p) for x, p in zip(w, prefixes)), (w, prefixes)
EOF
}
loose="the tolerances \(rtol 0.002, atol 1e-12\) are looser than the range"

# ---- compare: both runs, each named ---------------------------------------------------------
c=("$J" compare --model quarter-car-pwl --ic x1=0.05 --t-end 1)
"${c[@]}" --rtol 2e-3 > out 2> err && grep -qE "^jounce: warning: nonlinear: $loose" err &&
  grep -qE "^jounce: warning: linearised: $loose" err && [ "$(grep -c warning err)" -eq 2 ] && ok ||
  bad "compare --rtol 2e-3: $(cat err)"
"${c[@]}" --rtol 1e-3 > out 2> err && warned 0 . err && ok || bad "compare --rtol 1e-3 warned: $(cat err)"
"${c[@]}" --rtol 2e-3 --json j.json > /dev/null 2>&1 &&
  json_warnings j.json 2 "nonlinear: the tolerances" "linearised: the tolerances" && ok ||
  bad "compare --json warnings"
"${c[@]}" --json j.json > /dev/null 2>&1 && json_warnings j.json 0 && ok || bad "compare --json: warnings not []"
"${c[@]}" --integrator rk4-fixed --h-fixed 0.06 > out 2> err &&
  [ "$(grep -c "beyond RK4's stability limit" err)" -eq 2 ] && ok || bad "compare rk4 h 0.06: $(cat err)"
"${c[@]}" --integrator rk4-fixed --h-fixed 0.04 > out 2> err && ! grep -q "stability limit" err && ok ||
  bad "compare rk4 h 0.04 warned: $(cat err)"

# ---- rom: the reduced and the full run --------------------------------------------------------
r=("$J" rom --model quarter-car-pwl --nnm 1 --amp 0.05 --t-end 1 --order 3)
"${r[@]}" --rtol 2e-3 > out 2> err && grep -qE "^jounce: warning: reduced model: $loose" err &&
  grep -qE "^jounce: warning: full model: $loose" err && [ "$(grep -c warning err)" -eq 2 ] && ok ||
  bad "rom --rtol 2e-3: $(cat err)"
"${r[@]}" --rtol 1e-3 > out 2> err && warned 0 . err && ok || bad "rom --rtol 1e-3 warned: $(cat err)"
"${r[@]}" --rtol 2e-3 --json j.json > /dev/null 2>&1 &&
  json_warnings j.json 2 "reduced model: the tolerances" "full model: the tolerances" && ok ||
  bad "rom --json warnings"
"${r[@]}" --integrator rk4-fixed --h-fixed 0.06 > out 2> err &&
  grep -q "^jounce: warning: full model: rk4-fixed: the step 0.06 s is beyond RK4's stability" err &&
  ok || bad "rom rk4 h 0.06: $(cat err)"

# ---- settle -----------------------------------------------------------------------------------
s=("$J" settle --model quarter-car-pwl --nnm 1 --amp 0.05 --order 3 --t-end 1)
"${s[@]}" --rtol 2e-3 > out 2> err && warned 1 "$loose" err && ok || bad "settle --rtol 2e-3: $(cat err)"
"${s[@]}" --rtol 1e-3 > out 2> err && warned 0 . err && ok || bad "settle --rtol 1e-3 warned: $(cat err)"
"${s[@]}" --rtol 2e-3 --json j.json > /dev/null 2>&1 && json_warnings j.json 1 "the tolerances" && ok ||
  bad "settle --json warnings"
"${s[@]}" --integrator rk4-fixed --h-fixed 0.06 > out 2> err && grep -q "stability limit" err && ok ||
  bad "settle rk4 h 0.06: $(cat err)"

# ---- sweep: a warnings column per case, and which cases warned --------------------------------
col() { # col FILE NAME: the column NAME, one value a line
  $PY -c 'import csv, sys; print("\n".join(r[sys.argv[2]] for r in csv.DictReader(open(sys.argv[1]))))' "$1" "$2"
}
"$J" sweep --job simulate --model quarter-car-pwl --ic x1=0.05 --t-end 0.01 --integrator rk4-fixed \
  --sweep set.tyre.stiffness=258000,2e11,300000 --quiet --out w.csv 2> err || bad "sweep rk4"
[ "$(col w.csv warnings | tr '\n' ' ')" = "0 2 0 " ] && ok || bad "sweep warnings column: $(col w.csv warnings)"
warned 1 "w.csv: 1 of 3 cases ran with warnings \(case 1\)" err && ok || bad "sweep summary: $(cat err)"
"$J" sweep --job settle --model quarter-car-pwl --t-end 1 --sweep amp=0.02,0.05 --rtol 2e-3 \
  --quiet --out s.csv 2> err || bad "sweep settle"
[ "$(col s.csv warnings | tr '\n' ' ')" = "1 1 " ] && warned 1 "s.csv: 2 of 2 cases ran with warnings \(cases 0, 1\)" err &&
  ok || bad "sweep settle warnings: $(col s.csv warnings) $(cat err)"
"$J" sweep --job simulate --model quarter-car-pwl --ic x1=0.05 --t-end 0.1 \
  --sweep set.damper.c1_rebound=1000,3000 --quiet --out d.csv 2> err &&
  [ "$(col d.csv warnings | tr '\n' ' ')" = "0 0 " ] && warned 0 . err && ok || bad "sweep at the defaults: $(cat err)"
# a failed case has no count (its warnings field is empty) and does not count as warned
"$J" sweep --job simulate --model quarter-car-pwl --ic x1=0.05 --t-end 0.01 --integrator rk4-fixed \
  --sweep set.tyre.stiffness=-1,2e11 --quiet --out f.csv 2> err &&
  [ "$(col f.csv warnings | tr '\n' ' ')" = " 2 " ] && warned 1 "f.csv: 1 of 2 cases ran with warnings \(case 1\)" err &&
  ok || bad "sweep with a failed case: $(col f.csv warnings) $(cat err)"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
