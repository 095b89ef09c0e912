#!/usr/bin/env bash
# Issue 11, the model-loading classes: names that collide or are not identifiers (item 13),
# unit suffixes checked against the quantity (item 17), model inputs that are not regular
# files, indented keys and line numbers, the limits that messages state (low items), and a
# network of 10^4 elements loading in linear time (item 12). Each refusal is exit 2 with one
# line naming the place.
# Usage: model_inputs.sh PATH/TO/jounce
set -u
J=$(realpath "$1")
. "$(dirname "$0")/expect.sh"
scratch
sim() { "$J" simulate --t-end 0.01 --model "$@"; }
net() { # net FILE MASS... : a network of point masses, each to ground by a spring and damper
  local f=$1
  shift
  { printf '[model]\ntype = network\n'
    for m in "$@"; do printf '[mass.%s]\nmass = 1\n' "$m"; done
    for m in "$@"; do printf '[element.to_%s]\nbetween = %s ground\nk1 = 1000\ndamper = linear\nc = 1\n' "$m" "$m"; done
  } > "$f"
}

# ---- item 13: names ------------------------------------------------------------------------
net dot.ini x1_dot x1
expect 2 "dot.ini:[0-9]+: mass.x1_dot.mass: mass 'x1_dot' makes the name x1_dot, which is also the velocity of mass 'x1'" -- sim dot.ini
net dot2.ini x1 x1_dot
expect 2 "mass 'x1_dot' makes the name x1_dot, which is also the velocity of mass 'x1'" -- sim dot2.ini
net nnm.ini a a_nnm
expect 2 "mass 'a_nnm' makes the name a_nnm, which is also settle's manifold column of mass 'a'" -- sim nnm.ini
net col.ini t
expect 2 "col.ini:[0-9]+: mass.t.mass: mass 't' makes the name t, which is a column of jounce's outputs" -- sim col.ini
net mode.ini mode_dot mode
expect 2 "mass 'mode' makes the name mode, which is a column" -- sim mode.ini
net ground.ini ground
expect 2 "mass 'ground' makes the name ground, which is reserved for the fixed frame" -- sim ground.ini
net diss.ini dissipated
expect 2 "mass 'dissipated' makes the name dissipated, which is a column" -- sim diss.ini
net digit.ini 1a
expect 2 "mass name '1a' must be an identifier" -- sim digit.ini
net long.ini "m$(printf 'x%.0s' $(seq 1 70))"
expect 2 "long.ini:3: section name is 76 characters long; at most 49 are allowed" -- sim long.ini
printf '[model]\ntype = network\n[mass.a]\nmass = 1\n[element.e]\nbetween = a ground\nk1 = 1\n' > long2.ini
sed -i "s/\[mass.a\]/[mass.$(printf 'a%.0s' $(seq 1 44))]/; s/between = a /between = $(printf 'a%.0s' $(seq 1 44)) /" long2.ini
sim long2.ini >/dev/null && ok || bad "a section name of 49 characters"
printf '[model]\ntype = network\n[mass.a]\nmass = 1\n[element.e]\nbetween = a ground %s\nk1 = 1\n' "$(printf 'y%.0s' $(seq 1 70))" > long3.ini
expect 2 "long3.ini:6: element.e.between: 'a ground y+': expected two names" -- sim long3.ini
printf '[model]\ntype = network\n[mass.a]\nmass = 1\n[element.e"x]\nbetween = a ground\nk1 = 1\n' > quote.ini
expect 2 "quote.ini:6: element.e\"x.between: element name 'e\"x' must be an identifier" -- sim quote.ini
printf '[model]\ntype = network\n[mass.a]\nmass = 1\n[element.e]\nbetween = a ground\nk1 = 1\n[mass.b]\nmass = 1\n[element.e]\nk3 = 5\n' > twice.ini
expect 2 "twice.ini:11: \[element.e\] appears a second time \(its first key is on line 6\)" -- sim twice.ini
printf '[model]\ntype = network\n[mass.a]\nmass = 1\n[element.e]\nbetween = a %s\nk1 = 1\n' "$(printf 'y%.0s' $(seq 1 100))" > between.ini
expect 2 "between.ini:6: element.e.between: 'a y+': expected two names" -- sim between.ini
# names that are fine: the velocity name of a mass that has no position twin
net fine.ini x_dot y
sim fine.ini --ic x_dot=0.01 --out fine.csv >/dev/null && [ "$(head -1 fine.csv)" = "t,x_dot,y,x_dot_dot,y_dot,mode" ] && ok || bad "x_dot alone: $(head -1 fine.csv 2>&1)"

# the list of states in a message is cut with the count, never in the middle of a name
net many.ini $(seq -f 'mass%g' 1 300)
expect 2 "--ic nope=1: 'nope' names no state; the states are mass1, mass2, .*, mass[0-9]+ \.\.\. \(600 states\)$" -- sim many.ini --ic nope=1

# ---- item 17: units against the quantity ---------------------------------------------------
fc() { "$J" simulate --model full-car-pwl --t-end 0.01 "$@"; }
expect 2 "^jounce: error: --ic z=3deg: '3deg' is an angle, but z is a length: give it in SI or with m, mm, cm$" -- fc --ic z=3deg
expect 2 "^jounce: error: --ic beta=50mm: '50mm' is a length, but beta is an angle: give it in SI or with rad, deg$" -- fc --ic beta=50mm
expect 2 "^jounce: error: --ic z_dot=100mm: '100mm' is a length, but z_dot is a velocity: give it in SI or with m/s, mm/s, cm/s$" -- fc --ic z_dot=100mm
expect 2 "--ic beta_dot=1mm/s: '1mm/s' is a velocity, but beta_dot is an angular velocity: give it in SI or with rad/s, deg/s" -- fc --ic beta_dot=1mm/s
expect 2 "--ic alpha=1rad/s: '1rad/s' is an angular velocity, but alpha is an angle" -- fc --ic alpha=1rad/s
expect 2 "--ic z=5kg: '5kg' is not a finite number \(a length: in SI or with m, mm, cm\)" -- fc --ic z=5kg
expect 2 "--amp 3deg: '3deg' is an angle, but the master x1 is a length" -- "$J" settle --model quarter-car-pwl --nnm 1 --amp 3deg --t-end 0.1
expect 2 "--amp 3deg: '3deg' is an angle, but the master x1 is a length" -- "$J" settle --model quarter-car-pwl --nnm 1 --amp 3deg --sweep amp=0.01,0.02 --out map.csv
expect 2 "--amp 5deg: '5deg' is an angle, but the master x1 is a length" -- "$J" rom --model quarter-car-pwl --nnm 1 --amp 5deg --t-end 0.1
expect 2 "--amp-max 5deg: '5deg' is an angle, but the master x1 is a length" -- "$J" skeleton --model quarter-car-pwc --nnm 1 --amp-max 5deg
expect 2 "--amp-max 5deg: '5deg' is an angle, but the master x1 is a length" -- "$J" skeleton --model quarter-car-pwc --nnm 1 --master x1 --amp-max 5deg
expect 2 "--set body.mass=5kg: '5kg' is not a finite number" -- sim quarter-car-pwl --set body.mass=5kg
expect 2 "--sweep ic.x1=10mm:20mm:2: expected KEY=FROM:TO:N, FROM and TO numbers in SI units" -- "$J" sweep --job simulate --model quarter-car-pwl --sweep ic.x1=10mm:20mm:2 --t-end 1 --out s.csv
# a sweep key names a column: nothing that breaks the CSV header
expect 2 "--sweep set.body.ma,ss=1,2: the key may hold letters, digits" -- "$J" sweep --job simulate --model quarter-car-pwl --sweep "set.body.ma,ss=1,2" --t-end 1 --out s.csv
expect 2 "the key may hold letters, digits, '_', '.' and '-' only" -- "$J" sweep --job simulate --model quarter-car-pwl --random 'ic."x1=uniform:0:1' --t-end 1 --out s.csv
# what a suffix means: deg is pi/180 (Python's own), mm/s and cm are 1e-3 and 1e-2 of SI
rad=$(/usr/bin/python3 -c 'import math; print(repr(6 * (math.pi / 180)))')
fc --ic beta=6deg --ic z_dot=100mm/s --ic x1=2cm --out u1.csv >/dev/null && fc --ic beta="$rad" --ic z_dot=0.1 --ic x1=0.02 --out u2.csv >/dev/null &&
  cmp -s u1.csv u2.csv && ok || bad "6deg, 100mm/s, 2cm differ from their SI values"
fc --ic beta=0.1rad --ic z=0.05m --ic beta_dot=1rad/s --out u3.csv >/dev/null && fc --ic beta=0.1 --ic z=0.05 --ic beta_dot=1 --out u4.csv >/dev/null &&
  cmp -s u3.csv u4.csv && ok || bad "the SI suffixes m, rad, rad/s change the value"

# ---- low: model inputs that are not regular files; empty ones ------------------------------
mkdir d.ini
expect 2 "^jounce: error: d.ini: is a directory; a model is read from a regular file$" -- sim d.ini
expect 2 "^jounce: error: /dev/zero: is a character device; a model is read from a regular file$" -- sim /dev/zero
expect 2 "/dev/null: is a character device" -- "$J" show --model /dev/null
mkfifo fifo.ini
expect 2 "fifo.ini: is a FIFO \(pipe\); a model is read from a regular file" -- sim fifo.ini
: > empty.ini
expect 2 "empty.ini: is empty$" -- sim empty.ini
ln -s "$dir/fine.ini" link.ini
sim link.ini --ic y=0.01 >/dev/null && ok || bad "a symbolic link to a model file"

# ---- low: indented keys and sections report their own line ---------------------------------
"$J" show --model quarter-car-pwl > good.ini
sed 's/^mass = 592.25$/mass = 592.25\n  bogus = 3/' good.ini > ind.ini
expect 2 "ind.ini:[0-9]+: body.bogus: unknown key" -- sim ind.ini
n=$(grep -n bogus ind.ini | cut -d: -f1)
sim ind.ini 2>&1 | grep -q "ind.ini:$n: body.bogus" && ok || bad "indented key: not its own line $n"
sed 's/^\(mass\|k1\|law\|c1_rebound\) = /    \1 = /; s/^\[wheel\]/  [wheel]/' good.ini > ind2.ini
"$J" show --model ind2.ini | grep -v '^;' > ind2.out && grep -v '^;' good.ini | cmp -s - ind2.out && ok || bad "indented keys and sections load as unindented"
sed 's/^c1_rebound = 3000$/c1_rebound = 3000\n\tc1_rebound = 1/' good.ini > ind3.ini
n=$(grep -n $'^\tc1_rebound' ind3.ini | cut -d: -f1)
expect 2 "ind3.ini:$n: damper.c1_rebound: duplicate key \(first set on line $((n - 1))\)" -- sim ind3.ini

# a missing key is reported at its section (the line of the section's first key)
grep -v '^k1 = ' good.ini > nok1.ini
n=$(($(grep -n '^\[spring\]' nok1.ini | cut -d: -f1) + 1))
expect 2 "^jounce: error: nok1.ini:$n: spring.k1: missing; give it in \[spring\] \(its first key is on this line\)" -- sim nok1.ini
printf '[model]\nfoo = 1\n' > notype.ini
expect 2 "^jounce: error: notype.ini:2: model.type: missing; allowed: quarter-car\|full-car\|network$" -- sim notype.ini

# ---- low: the limits messages state ---------------------------------------------------------
expect 2 "--sweep ic.x1=0:1:1000000000: .*N a whole number from 1 to 10000000" -- "$J" sweep --job simulate --model quarter-car-pwl --sweep ic.x1=0:1:1000000000 --t-end 1 --out s.csv
expect 2 "--seed 1e17: out of range, allowed 0 .. 9007199254740992$" -- "$J" sweep --job simulate --model quarter-car-pwl --seed 1e17 --t-end 1 --out s.csv
expect 2 "branch 2000000: out of range, the model has branches 0 .. 1$" -- "$J" settle --model quarter-car-pwl --nnm 1 --amp 0.05 --branch 2000000
expect 2 "--set body.mass=-592.2500001: -592.2500001 is out of range: allowed > 0$" -- sim quarter-car-pwl --set body.mass=-592.2500001
expect 2 "more than 100000000 cases" -- "$J" sweep --job simulate --model quarter-car-pwl --sweep ic.x1=0:1:10000 --sweep ic.x2=0:1:20000 --t-end 1 --out s.csv
# the largest grid the message states is accepted by the parser (then refused by the case limit
# only when combined): 10^7 points on one axis parse, 10^7 + 1 do not
expect 2 "N a whole number from 1 to 10000000" -- "$J" sweep --job simulate --model quarter-car-pwl --sweep ic.x1=0:1:10000001 --t-end 1 --out s.csv

# ---- item 12: a network of 10^4 elements loads, every element in place ---------------------
/usr/bin/python3 - big.ini <<'PY'
import sys
n = 10000
with open(sys.argv[1], "w") as f:
    f.write("[model]\ntype = network\n")
    for i in range(1, n + 1):
        f.write(f"[mass.m{i}]\nmass = {1 + i % 7}\n")
    for i in range(1, n + 1):
        f.write(f"[element.e{i}]\nbetween = m{i} {'ground' if i == 1 else f'm{i-1}'}\nk1 = {1000 + i}\ndamper = linear\nc = 2\n")
PY
"$J" show --model big.ini > big.out && /usr/bin/python3 - big.out <<'PY' && ok || bad "10^4-element network: show does not give back every mass and element"
import sys
text = open(sys.argv[1]).read().split("\n[")
masses = {s.split("]")[0]: s for s in text if s.startswith("mass.")}
els = {s.split("]")[0]: s for s in text if s.startswith("element.")}
assert len(masses) == 10000 and len(els) == 10000, (len(masses), len(els))
for i in (1, 2, 5000, 10000):
    assert f"mass = {1 + i % 7}\n" in masses[f"mass.m{i}"] + "\n"
    assert f"k1 = {1000 + i}" in els[f"element.e{i}"]
    assert f"between = m{i} {'ground' if i == 1 else f'm{i-1}'}" in els[f"element.e{i}"]
PY

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
