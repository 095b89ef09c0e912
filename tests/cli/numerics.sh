#!/usr/bin/env bash
# The event core from the command line (issue 11 items 10, 11, 16 and two low items), each
# with the issue's exact command and other members of its class:
#  - poor answers warn: tolerances beyond the documented range, RK4 beyond its stability limit,
#    energy rising in a model that only dissipates; a good run warns nothing;
#  - a guard that stays at zero by symmetry does not stop a run (SciPy checks the answer:
#    tests/peer/symmetric_duffing.py);
#  - a steady fast oscillation is not chattering, and switches stop once the motion is below
#    what the tolerances resolve;
#  - ARKODE's failures carry ARKODE's flag names; rk4-fixed's its own words.
# Usage: numerics.sh PATH/TO/jounce
set -u
J=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
pass=0 fail=0
PY=/usr/bin/python3
ok() { pass=$((pass + 1)); }
bad() {
  fail=$((fail + 1))
  echo "FAIL: $*"
}

# run WANT_RC -- command...: leaves stdout in $dir/out, stderr in $dir/err
run() {
  local want=$1
  shift 2
  "$@" > "$dir/out" 2> "$dir/err"
  local rc=$?
  [ "$rc" -eq "$want" ] || { bad "$* -> exit $rc (want $want): $(cat "$dir/err")"; return 1; }
  return 0
}
# warns PATTERN...: every pattern is one 'jounce: warning: ' line of $dir/err, and nothing else
warns() {
  local n=0 p
  for p in "$@"; do
    grep -qE "^jounce: warning: .*$p" "$dir/err" || { bad "no warning /$p/ in: $(cat "$dir/err")"; return 1; }
    n=$((n + 1))
  done
  [ "$(grep -c . "$dir/err")" -eq "$n" ] || { bad "stderr has other lines: $(cat "$dir/err")"; return 1; }
  ok
}
# last_switch_before FILE T: the events file ends before T (and has at least one switch)
last_switch_before() {
  $PY - "$1" "$2" << 'EOF'
import csv, sys
t = [float(r["t"]) for r in csv.DictReader(open(sys.argv[1]))]
sys.exit(0 if t and max(t) < float(sys.argv[2]) else 1)
EOF
}

Q="simulate --model quarter-car-pwl --ic x1=0.05 --t-end 1"

# --- item 10: poor answers with exit 0 warn -------------------------------------------------
# the issue's three commands (the first as it ran then, on CVODE; on today's default, the
# explicit pair, the same tolerances also make the energy of a damped car grow)
run 0 -- "$J" $Q --rtol 0.1 --atol 1 --integrator cvode-bdf-klu && warns "tolerances \(rtol 0.1, atol 1\) are looser than the range"
run 0 -- "$J" $Q --rtol 0.1 --atol 1 && warns "tolerances" "energy rose"
run 0 -- "$J" $Q --rtol 0.1 --atol 1 --integrator arkode-erk &&
  warns "tolerances" "energy rose from 68.75 to [0-9.e+]+ J \([0-9.e+]+ times its start\)"
run 0 -- "$J" $Q --integrator rk4-fixed --h-fixed 0.5 &&
  warns "step 0.5 s is beyond RK4's stability limit: h times the spectral radius .* is 27 > 2.83" "energy rose"
# --json carries them as an array, and still prints them once on stderr
run 0 -- "$J" $Q --integrator rk4-fixed --h-fixed 0.5 --json &&
  $PY -c 'import json,sys; w=json.load(open(sys.argv[1]))["warnings"]; sys.exit(not (len(w) == 2 and "stability limit" in w[0] and "energy rose" in w[1]))' "$dir/out" &&
  warns "stability" "energy" || bad "rk4-fixed --json warnings: $(cat "$dir/out")"
# other members: the full car at a large heave with RK4's default step (h rho about 3: the
# 7th-degree springs at 1 m) blows up, exit 3 with its one error line, and --json says why;
# the native explicit pair at loose tolerances; CVODE at rtol 1e-2
run 3 -- "$J" simulate --model full-car-pwl --ic z=1 --t-end 1e-3 --integrator rk4-fixed --json &&
  [ "$(grep -c . "$dir/err")" -eq 1 ] && grep -q "^jounce: error: the right-hand side is not finite" "$dir/err" &&
  $PY -c 'import json,sys; j=json.load(open(sys.argv[1])); sys.exit(not (j["status"] == "failed" and "beyond RK4" in j["warnings"][0]))' "$dir/out" &&
  ok || bad "full car rk4 blow-up: $(cat "$dir/out" "$dir/err")"
run 0 -- "$J" $Q --rtol 0.1 --atol 1e-3 --integrator dop853 && warns "looser than the range" "energy rose"
run 0 -- "$J" $Q --rtol 1e-2 && warns "rtol 0.01"
# and the edge of the range, a step inside RK4's region, the defaults: no warning at all
run 0 -- "$J" $Q --rtol 1e-3 --atol 1e-6 --integrator cvode-bdf-klu && warns
run 0 -- "$J" $Q --integrator rk4-fixed --h-fixed 0.04 && warns
for m in quarter-car-linear quarter-car-pwl quarter-car-pwc full-car full-car-pwl full-car-pwc; do
  ic="--ic x1=0.05"
  case $m in full*) ic="--ic z=0.1 --ic beta=3deg" ;; esac
  run 0 -- "$J" simulate --model $m $ic --t-end 5 && warns
  run 0 -- "$J" simulate --model $m $ic --t-end 5 --integrator cvode-bdf-klu --json &&
    $PY -c 'import json,sys; sys.exit(json.load(open(sys.argv[1]))["warnings"] != [])' "$dir/out" && warns
done

# --- item 11: a guard at zero by symmetry --------------------------------------------------
pair() { # pair FILE DAMPER...: the issue's network, the joint's damper given
  {
    printf '[model]\ntype = network\n[mass.a]\nmass = 1\n[mass.b]\nmass = 1\n'
    printf '[element.ga]\nbetween = a ground\nk1 = 1000\nk3 = 1e6\n'
    printf '[element.gb]\nbetween = b ground\nk1 = 1000\nk3 = 1e6\n'
    printf '[element.ab]\nbetween = a b\nk1 = 10\n'
    printf '%s\n' "${@:2}"
  } > "$1"
}
pair "$dir/sym.ini" "damper = piecewise-linear" "c1_compression = 1" "c1_rebound = 50"
pair "$dir/lin.ini" "damper = linear" "c = 1"
# the exact command (CVODE stopped at t = 0.0439 with CV_ILL_INPUT), every integrator
for i in cvode-bdf-klu cvode-bdf-dense cvode-adams arkode-erk arkode-erk8 cvode-bdf-noroot rk4-fixed dop853 auto; do
  run 0 -- "$J" simulate --model "$dir/sym.ini" --ic a=0.1 --ic b=0.1 --t-end 10 --integrator $i &&
    grep -q " 0 switches" "$dir/out" && warns || bad "symmetric pair, $i: $(cat "$dir/out")"
done
# arkode-dirk takes 2e4 steps a second here, with or without the guard: the step budget stops it
# at the same time on the model whose joint has no piecewise damper at all, and a larger budget
# runs it (the low item: ARKODE's name for the failure)
run 3 -- "$J" simulate --model "$dir/sym.ini" --ic a=0.1 --ic b=0.1 --t-end 10 --integrator arkode-dirk &&
  grep -qE "^jounce: error: ARKODE failed at t = 4\.[0-9]+: ARK_TOO_MUCH_WORK \(more than 100000 steps" "$dir/err" &&
  ! grep -q "CV_" "$dir/err" && ok || bad "arkode-dirk step budget: $(cat "$dir/err")"
run 3 -- "$J" simulate --model "$dir/lin.ini" --ic a=0.1 --ic b=0.1 --t-end 10 --integrator arkode-dirk &&
  grep -q "ARK_TOO_MUCH_WORK" "$dir/err" && ok || bad "arkode-dirk, no guard: $(cat "$dir/err")"
run 0 -- "$J" simulate --model "$dir/sym.ini" --ic a=0.1 --ic b=0.1 --t-end 10 --integrator arkode-dirk --max-steps 400000 &&
  grep -q " 0 switches" "$dir/out" && ok || bad "arkode-dirk with the budget"
# other members: equal velocities (V, V', V'' all zero at t0), and a third mass between the two
# that moves while the joint's guard stays at zero
run 0 -- "$J" simulate --model "$dir/sym.ini" --ic a_dot=1 --ic b_dot=1 --t-end 10 --integrator cvode-bdf-klu &&
  grep -q " 0 switches" "$dir/out" && warns || bad "equal velocities"
{
  cat "$dir/sym.ini"
  printf '[mass.c]\nmass = 2\n[element.ca]\nbetween = c a\nk1 = 300\n[element.cb]\nbetween = c b\nk1 = 300\n'
} > "$dir/tri.ini"
run 0 -- "$J" simulate --model "$dir/tri.ini" --ic a=0.1 --ic b=0.1 --ic c=-0.05 --t-end 10 --integrator cvode-bdf-klu &&
  grep -q " 0 switches" "$dir/out" && warns || bad "three masses: $(cat "$dir/out" "$dir/err")"

# --- item 16: a fast steady oscillation is not chattering; no switches below atol ----------
# the issue's command: 3 us half-cycles of the 7th-degree springs at 5 m, resolved by about 200
# BDF steps each (CVODE stopped it as chattering at t = 1.1e-4 s)
run 0 -- "$J" simulate --model full-car-pwl --ic z=5 --t-end 1e-3 --integrator cvode-bdf-klu &&
  $PY -c 'import re,sys; n=int(re.search(r" (\d+) switches", open(sys.argv[1]).read()).group(1)); sys.exit(n < 500)' "$dir/out" &&
  ok || bad "full car at z = 5: $(cat "$dir/out")"
# a resolved oscillation under a window that holds many switches: runs (it used to stop)
run 0 -- "$J" simulate --model quarter-car-pwl --ic x1=0.05 --t-end 3 --zeno-events 2 --zeno-window 1000 && ok
# the issue's long run: the motion decays by e every 0.1 s or so; by 1000 s it is 1e-40 m, far
# below atol, and no crossing is a switch there (before: switches at 5e8 s, and at 1e12 s)
run 0 -- "$J" simulate --model full-car-pwl --ic z=0.1 --t-end 1e12 --dt-out 0 --events "$dir/e.csv" --integrator cvode-bdf-klu &&
  last_switch_before "$dir/e.csv" 1000 && ok || bad "full car to 1e12 s: $(tail -2 "$dir/e.csv")"
run 0 -- "$J" simulate --model full-car-pwl --ic z=0.1 --t-end 1e12 --dt-out 0 --events "$dir/e.csv" &&
  last_switch_before "$dir/e.csv" 1000 && ok || bad "full car to 1e12 s, auto: $(tail -2 "$dir/e.csv")"
run 0 -- "$J" simulate --model quarter-car-pwl --ic x1=0.05 --t-end 1e9 --dt-out 0 --events "$dir/e.csv" --integrator cvode-bdf-klu &&
  last_switch_before "$dir/e.csv" 1000 && ok || bad "quarter car to 1e9 s: $(tail -2 "$dir/e.csv")"

# --- low: failures in each integrator's own words ------------------------------------------
printf '[model]\ntype = network\n[mass.a]\nmass = 1\n[element.e]\nbetween = a ground\nk1 = -1000\nk9 = 1e200\ndamper = linear\nc = 1\n' > "$dir/stiff.ini"
run 3 -- "$J" simulate --model "$dir/stiff.ini" --ic a=0.01 --t-end 1 --integrator arkode-erk8 &&
  grep -qE "^jounce: error: ARKODE failed at t = [-0-9.e]+: ARK_TOO_MUCH_WORK" "$dir/err" && ok ||
  bad "arkode-erk8 step limit: $(cat "$dir/err")"
run 3 -- "$J" simulate --model quarter-car-pwl --ic x1=0.05 --t-end 1 --integrator rk4-fixed --max-steps 10 &&
  grep -qE "^jounce: error: rk4-fixed failed at t = 0.0011: too much work \(more than 10 steps since the last switch; raise --max-steps or take a longer --h-fixed\)" "$dir/err" &&
  ok || bad "rk4-fixed step limit: $(cat "$dir/err")"
# a state that turns non-finite inside a step is named where it began, at a finite state: a
# Jacobian that overflows (9 k9 = inf) at t = 0 from a = 0.9 (was: "the right-hand side is not
# finite at t = 0 ... at the state a = -nan"), the same after a first step, and a fixed-point
# iteration that diverges in its first step (was: "at t = nan")
printf '[model]\ntype = network\n[mass.a]\nmass = 1\n[element.e]\nbetween = a ground\nk1 = 1000\nk9 = 1e308\ndamper = linear\nc = 1\n' > "$dir/jinf.ini"
run 3 -- "$J" simulate --model "$dir/jinf.ini" --ic a=0.9 --t-end 1 --integrator cvode-bdf-klu &&
  grep -qxE "jounce: error: the Jacobian is not finite at t = 0: d\(d/dt a_dot\)/d a = -inf in branch 0, at the state a = 0.9, a_dot = 0" "$dir/err" &&
  ok || bad "non-finite Jacobian at t0: $(cat "$dir/err")"
run 3 -- "$J" simulate --model "$dir/jinf.ini" --ic a_dot=30 --t-end 1 --integrator arkode-dirk &&
  grep -qE "^jounce: error: the Jacobian is not finite at t = [0-9.e-]+: .* at the state a = [-0-9.e]+, a_dot = 30$" "$dir/err" &&
  ok || bad "non-finite Jacobian after a step: $(cat "$dir/err")"
run 3 -- "$J" simulate --model "$dir/jinf.ini" --ic a=0.9 --t-end 1 --integrator cvode-adams &&
  grep -qE "^jounce: error: the integrator's trial state is not finite in the step from t = 0: a = -?nan, reached from a finite state" "$dir/err" &&
  ok || bad "diverged trial state: $(cat "$dir/err")"
# and 1e5 steps of 1e-4 s end at 10 s, with no sliver of a step beyond the budget
run 0 -- "$J" simulate --model quarter-car-linear --ic x1=0.05 --t-end 10 --integrator rk4-fixed &&
  grep -q " 100000 steps" "$dir/out" && ok || bad "rk4-fixed over 1e5 steps: $(cat "$dir/out")"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
