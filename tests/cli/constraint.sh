#!/usr/bin/env bash
# The refusals that stay with the constrained-flow layer (issues 15/12), each exit 2 with one
# line naming the element and saying why: a stop or dry friction on an element on the road,
# and more than 30 branch bits with stops or friction. (On-off dampers beside stops and
# friction run: tests/peer/constraint_mixed.py; a unilateral contact's refusal is the
# library's: tests/test_constraint.c.)
# Usage: constraint.sh PATH/TO/jounce
set -u
J=$(realpath "$1")
. "$(dirname "$0")/expect.sh"
scratch
cat > road.ini <<'INI'
[model]
type = network
[mass.b]
mass = 500
[mass.w]
mass = 50
[element.s]
between = b w
k1 = 50000
c = 2000
[element.t]
between = w road
k1 = 250000
friction = 10
INI
expect 2 "element t: a stop or dry friction on an element on the road is not there yet \(holding it would need the road's acceleration\)" -- \
  "$J" simulate --model road.ini --t-end 0.1 --road bump:height=0.05,length=1 --speed 10
# 29 two-branch dampers and one rigid stop (two bits): 31 branch bits
{
  printf '[model]\ntype = network\n'
  for i in $(seq 0 28); do
    printf '[mass.m%d]\nmass = 1\n[element.e%d]\nbetween = m%d ground\nk1 = 100\n' "$i" "$i" "$i"
    printf 'damper = piecewise-linear\nc1_compression = 1\nc1_rebound = 2\n'
  done
  printf 'gap_compression = 0.1\nrestitution = 0.5\n'
} > wide.ini
expect 2 "29 guards and 1 stops or frictions need 31 branch bits: more than 30 with stops or dry friction is not there yet \(a wider branch runs by the sign rule alone" -- \
  "$J" simulate --model wide.ini --t-end 0.1
# and 28 dampers with the stop (30 bits) run
sed -i '/\[mass.m28\]/,$d' wide.ini
printf 'gap_compression = 0.1\nrestitution = 0.5\n' >> wide.ini
if "$J" simulate --model wide.ini --t-end 0.1 --ic m0_dot=1 > /dev/null 2>&1; then ok; else bad "30 branch bits with a stop did not run"; fi
echo "constraint: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
