#!/usr/bin/env bash
# The refusals that stay with the constrained-flow layer (issues 15/12), each exit 2 with one
# line naming the element and saying why: a stop or dry friction on an element on the road;
# and beyond 30 branch bits with stops or friction, the analyses of one branch that do not
# apply say so as they do below 30 bits. (On-off dampers beside stops and
# friction run: tests/peer/constraint_mixed.py; a unilateral contact's refusal is the
# library's: tests/test_hybrid.c.)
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
# runs as a wide branch (tests/peer/wide_hybrid.py checks stops, friction and on-off dampers
# beyond 30 bits against closed forms)
if "$J" simulate --model wide.ini --t-end 0.1 --ic m0_dot=1 > /dev/null 2>&1; then ok; else bad "31 branch bits with a stop did not run"; fi
# and the analyses of one branch take its branches: with the stop held (code 3 at bits 29-30)
# the modes are the 28 free copies' at sqrt(k/m) = 10 rad/s, m28 still; nnm and settle say why
# they do not apply (tests/cli/hybrid.sh checks 31, 64, 200 and 201 bits against closed forms)
"$J" modes --model wide.ini --branch 0x60000000 --json | $PY -c '
import json, sys
d = json.load(sys.stdin)
assert d["branch"] == "0x60000000" and len(d["modes"]) == 28, (d["branch"], len(d["modes"]))
assert all(abs(m["omega"] - 10) < 1e-12 and m["shape"]["m28"] == 0 for m in d["modes"]), d' &&
  ok || bad "31 branch bits, the stop held: 28 modes at 10 rad/s without m28"
expect 2 "NNM does not apply to a model with a rigid stop \(element e28\)" -- "$J" nnm --model wide.ini --nnm 1
expect 2 "NNM settling does not apply to a model with a rigid stop \(element e28\)" -- "$J" settle --model wide.ini --nnm 1 --amp 0.01
# and 28 dampers with the stop (30 bits) run
sed -i '/\[mass.m28\]/,$d' wide.ini
printf 'gap_compression = 0.1\nrestitution = 0.5\n' >> wide.ini
if "$J" simulate --model wide.ini --t-end 0.1 --ic m0_dot=1 > /dev/null 2>&1; then ok; else bad "30 branch bits with a stop did not run"; fi
# a payload on a friction mount above a skyhook suspension: branch 20 = the skyhook sliding
# (bit 2) and the mount stuck (code 2 at bits 3-4); held-branch modes do not take the slide
cat > pay.ini <<'INI'
[model]
type = network
[mass.s]
mass = 300
[mass.b]
mass = 592.25
[mass.w]
mass = 108.5
[element.mount]
between = s b
k1 = 20000
friction = 100
friction_static = 1000
[element.suspension]
between = b w
k1 = 55000
damper = skyhook
c_min = 300
c_max = 3000
reference = b
[element.tyre]
between = w ground
k1 = 258000
INI
for d in "" "--damped"; do
  expect 2 "branch 20: damper suspension slides on its switching surface while a stop or dry friction is held there: modes of such a branch are not yet there; take the branch without bit 2" -- \
    "$J" modes $d --branch 20 --model pay.ini
done
# the mount stuck alone (branch 16): the payload rides on the body, two masses left, whose
# frequencies are the roots of det(K - w^2 M) = 0 (written out here)
"$J" modes --branch 16 --model pay.ini > m16.txt
awk 'BEGIN { m1 = 892.25; m2 = 108.5; k11 = 55000; k22 = 313000; k12 = -55000
             a = m1 * m2; b = -(k11 * m2 + k22 * m1); c = k11 * k22 - k12 * k12
             d = sqrt(b * b - 4 * a * c); w1 = sqrt((-b - d) / (2 * a)); w2 = sqrt((-b + d) / (2 * a)) }
     /^[0-9]/ { n++; w[n] = $3 }
     END { ok = n == 2 && (w[1] - w1) ^ 2 < 1e-8 && (w[2] - w2) ^ 2 < 1e-8
           if (!ok) printf "modes of branch 16: %s %s, want %.6f %.6f\n", w[1], w[2], w1, w2
           exit !ok }' m16.txt && ok || bad "modes --branch 16 of the payload model"
echo "constraint: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
