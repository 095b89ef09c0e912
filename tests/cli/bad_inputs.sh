#!/usr/bin/env bash
# Every bad input of a model file or the command line gives exit status 2 and one line
# "jounce: error: ..." that names the place (FILE:LINE or the option) and what is allowed.
# Usage: bad_inputs.sh PATH/TO/jounce
set -u
J=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
pass=0 fail=0

. "$(dirname "$0")/expect.sh"

good="$dir/good.ini"
"$J" show --model quarter-car-pwl > "$good" || { echo "FAIL: show"; exit 1; }
mk() { # mk NAME SED-EXPRESSION: a copy of the good file, edited
  sed "$2" "$good" > "$dir/$1.ini"
  echo "$dir/$1.ini"
}
sim() { "$J" simulate --t-end 0.1 --model "$@"; }

f=$(mk unknown_key 's/^c1_rebound = 3000$/c1_rebound = 3000\ncolour = red/')
expect 2 "unknown_key.ini:[0-9]+: damper.colour: unknown key.*allowed here" -- sim "$f"
f=$(mk missing_value 's/^mass = 592.25$/mass =/')
expect 2 "missing_value.ini:[0-9]+: body.mass: missing value" -- sim "$f"
f=$(mk negative_mass 's/^mass = 592.25$/mass = -592.25/')
expect 2 "negative_mass.ini:[0-9]+: body.mass: -592.25 is out of range: allowed > 0" -- sim "$f"
f=$(mk zero_stiffness 's/^stiffness = 258000$/stiffness = 0/')
expect 2 "zero_stiffness.ini:[0-9]+: tyre.stiffness: 0 is out of range: allowed > 0" -- sim "$f"
f=$(mk nan 's/^k1 = 55000$/k1 = nan/')
expect 2 "nan.ini:[0-9]+: spring.k1: 'nan' is not a finite number" -- sim "$f"
f=$(mk inf 's/^k1 = 55000$/k1 = 1e999/')
expect 2 "inf.ini:[0-9]+: spring.k1: '1e999' is not a finite number" -- sim "$f"
f=$(mk junk_number 's/^k1 = 55000$/k1 = 55000abc/')
expect 2 "junk_number.ini:[0-9]+: spring.k1: '55000abc' is not a finite number" -- sim "$f"
f=$(mk negative_damping 's/^c1_rebound = 3000$/c1_rebound = -1/')
expect 2 "negative_damping.ini:[0-9]+: damper.c1_rebound: -1 is out of range: allowed >= 0" -- sim "$f"
f=$(mk bad_law 's/^law = piecewise-linear$/law = magic/')
expect 2 "bad_law.ini:[0-9]+: damper.law: 'magic' is not allowed; allowed: linear\|piecewise-linear\|piecewise-cubic" -- sim "$f"
f=$(mk duplicate 's/^c1_rebound = 3000$/c1_rebound = 3000\nc1_rebound = 3100/')
expect 2 "duplicate.ini:[0-9]+: damper.c1_rebound: duplicate key \(first set on line [0-9]+\)" -- sim "$f"
f=$(mk unterminated 's/^\[damper\]$/[damper/')
expect 2 "unterminated.ini:[0-9]+: not an INI line" -- sim "$f"
f=$(mk no_section '1s/^/stray = 1\n/')
expect 2 "no_section.ini:1: stray: key outside any \[section\]" -- sim "$f"
f=$(mk unknown_section 's/^\[damper\]$/[dampr]\nx = 1\n[damper]/')
expect 2 "unknown_section.ini:[0-9]+: dampr.x: unknown section" -- sim "$f"
f=$(mk missing_key '/^k1 = 55000$/d')
expect 2 "spring.k1: missing" -- sim "$f"
f=$(mk unused_key 's/^c1_rebound = 3000$/c1_rebound = 3000\nc3_rebound = 5/')
expect 2 "damper.c3_rebound: unknown key, or not used by the laws chosen" -- sim "$f"
printf '[model]\ntype = quarter-car\n\001\002\003\n' > "$dir/binary.ini"
expect 2 "binary.ini:3: binary data \(byte 0x01\)" -- sim "$dir/binary.ini"
printf '[model]\ntype = quarter-car\x00junk\n' > "$dir/nul.ini"
expect 2 "nul.ini:2: binary data \(byte 0x00\)" -- sim "$dir/nul.ini"
{ printf '[model]\ntype = quarter-car\n[body]\nmass = '; head -c 10485760 /dev/zero | tr '\0' '1'; printf '\n'; } > "$dir/long.ini"
expect 2 "long.ini:4: line is 10485767 characters long; at most 199 are allowed" -- sim "$dir/long.ini"
expect 2 "cannot open" -- sim "$dir/absent.ini"
expect 2 "unknown model 'no-such-model': not a preset" -- sim no-such-model
# overrides and options
expect 2 "^jounce: error: --set body.mass=-1: -1 is out of range: allowed > 0" -- sim quarter-car-pwl --set body.mass=-1
expect 2 "--set body.colour=red: unknown key" -- sim quarter-car-pwl --set body.colour=red
expect 2 "--set mass=1: expected section.key=value" -- sim quarter-car-pwl --set mass=1
expect 2 "--ic x9=1: 'x9' names no state; the states are x1, x2, x1_dot, x2_dot" -- sim quarter-car-pwl --ic x9=1
expect 2 "--ic x1=abc: 'abc' is not a finite number" -- sim quarter-car-pwl --ic x1=abc
expect 2 "--ic x1=inf: 'inf' is not a finite number" -- sim quarter-car-pwl --ic x1=inf
expect 2 "--t-end -1 must be after --t0 0" -- "$J" simulate --model quarter-car-pwl --t-end -1
expect 2 "--t-end is required" -- "$J" simulate --model quarter-car-pwl
expect 2 "--rtol 1: out of range" -- sim quarter-car-pwl --rtol 1
expect 2 "--rtol 1e-20: out of range" -- sim quarter-car-pwl --rtol 1e-20
expect 2 "--atol -1: out of range" -- sim quarter-car-pwl --atol -1
expect 2 "--integrator euler: unknown" -- sim quarter-car-pwl --integrator euler
expect 2 "unknown or incomplete option '--frobnicate'" -- sim quarter-car-pwl --frobnicate
expect 2 "unknown command 'simualte'" -- "$J" simualte
# a solver failure: exit 3 with CVODE's flag name and the time, and no output file left
rm -f "$dir/fail.csv"
expect 3 "CVODE failed at t = [0-9.e-]+: CV_TOO_MUCH_WORK" -- sim quarter-car-pwl --ic x1=0.05 --max-steps 5 --integrator cvode-bdf-klu --out "$dir/fail.csv"
expect 3 "DOP853 failed at t = [0-9.e-]+: too much work \(more than 5 steps" -- sim quarter-car-pwl --ic x1=0.05 --max-steps 5 --out "$dir/fail.csv"
if ls "$dir" | grep -q '^fail.csv'; then fail=$((fail + 1)); echo "FAIL: a failed run left $(ls "$dir" | grep fail.csv)"; else pass=$((pass + 1)); fi
# chattering is a solver failure too: a switch at every step of a fixed step that does not
# resolve the motion (a resolved steady oscillation is not chattering: tests/cli/numerics.sh)
expect 3 "chattering: more than 4 switches within 1e\+03 s, at most 2 integrator steps apart" -- sim quarter-car-pwl --ic x1=0.05 --t-end 3 --integrator rk4-fixed --h-fixed 0.1 --zeno-events 4 --zeno-window 1000
# a right-hand side that overflows mid-run: stopped with the time, the component and the state
printf '[model]\ntype = network\n[mass.a]\nmass = 1\n[element.e]\nbetween = a ground\nk1 = -1000\nk9 = -1e10\ndamper = linear\nc = 1\n' > "$dir/blowup.ini"
expect 3 "the right-hand side is not finite at t = 0.11[0-9]+: d/dt a_dot = -?inf in branch 0, at the state a = [-0-9.e+]+, a_dot = " -- "$J" simulate --model "$dir/blowup.ini" --ic a=0.01 --t-end 1 --integrator cvode-bdf-klu
# the explicit default stops on the same blow-up when its step can no longer shrink
expect 3 "DOP853 failed at t = 0.11[0-9]+: the step size fell below" -- "$J" simulate --model "$dir/blowup.ini" --ic a=0.01 --t-end 1
# an error-test failure quotes CVODE's own words instead of printing them
printf '[model]\ntype = network\n[mass.a]\nmass = 1\n[element.e]\nbetween = a ground\nk1 = -1000\nk9 = 1e200\ndamper = linear\nc = 1\n' > "$dir/stiff.ini"
expect 3 "CVODE failed at t = 0: CV_ERR_FAILURE \(At t = 0 and h = .*the error test failed repeatedly" -- "$J" simulate --model "$dir/stiff.ini" --ic a=0.01 --t-end 1 --integrator cvode-bdf-klu
# a network model file loads, runs and round-trips
{ cat "$(dirname "$0")/../data/two_masses.ini"; cat <<'INI'; } > "$dir/chain.ini"
[element.ground_a]
between = a ground
k1 = 1000
k3 = 1e5
damper = piecewise-cubic
c1_compression = 5
c1_rebound = 15
c3_compression = 1
c3_rebound = 3
[element.a_b]
between = a b
k1 = 500
damper = linear
c = 2
INI
"$J" simulate --model "$dir/chain.ini" --ic a=0.01 --t-end 2 --events "$dir/chain-ev.csv" >/dev/null &&
  [ "$(head -1 "$dir/chain-ev.csv")" = "t,guard,direction,from,to" ] && grep -q ground_a "$dir/chain-ev.csv" &&
  "$J" show --model "$dir/chain.ini" > "$dir/chain2.ini" && "$J" show --model "$dir/chain2.ini" | grep -v '^;' | cmp -s - <(grep -v '^;' "$dir/chain2.ini") &&
  pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: network model"; }
f=$(mk x 's/x/x/'); printf '[model]\ntype = network\n[mass.a]\nmass = 1\n[element.e]\nbetween = a nowhere\nk1 = 1\n' > "$dir/badnet.ini"
expect 2 "badnet.ini:6: element.e.between: no mass called 'nowhere'" -- sim "$dir/badnet.ini"
# a good run still works, and round-trips through show
"$J" show --model "$good" > "$dir/again.ini" && cmp -s <(grep -v '^;' "$good") <(grep -v '^;' "$dir/again.ini") &&
  pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: show round trip"; }

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
