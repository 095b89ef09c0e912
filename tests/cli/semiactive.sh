#!/bin/sh
# Semi-active dampers from the command line (issue 15 item 6): every bad key exits 2 with one
# line naming it; a network written with `reference = body` is the quarter car with the same
# law, trajectory and events byte for byte (the same equations written another way); the
# analyses that do not apply to a branch say so with exit 2 (rom through a sliding branch)
# while linear modes (sliding branches included), NNMs (a clipped law between its
# clips included: test_nnm checks them), settle and sweeps run on the branches where they apply.
J=$1
. "$(dirname "$0")/expect.sh"
tmpdir
qc() { # quarter car with the [damper] lines given
  printf '[model]\ntype = quarter-car\n[body]\nmass = 592.25\n[wheel]\nmass = 108.5\n'
  printf '[tyre]\nstiffness = 258000\n[spring]\nlaw = linear\nk1 = 55000\n[damper]\n%s\n' "$1"
}
qc 'law = skyhook
c_min = 300
c_max = 3000' > "$tmp/sky.ini"
qc 'law = clipped-skyhook
c_min = 300
c_max = 3000
c_sky = 2500' > "$tmp/clip.ini"
R="--road iso8608:class=C,length=200,seed=7 --speed 20"
for a in "damper.c_max=100|damper.c_max=100: must be at least c_min" \
         "damper.c_min=-1|damper.c_min" \
         "damper.c_sky=1|damper.c_sky=1: unknown key" \
         "damper.c=1|damper.c=1: unknown key"; do
  set=${a%%|*} pat=${a#*|}
  expect 2 "$pat" -- "$J" simulate --model "$tmp/sky.ini" --set "$set" --t-end 1 --out "$tmp/x.csv"
done
expect 2 "damper.c_sky" -- "$J" simulate --model "$tmp/sky.ini" --set damper.law=clipped-skyhook \
  --t-end 1 --out "$tmp/x.csv"
expect 2 "c_ground" -- "$J" simulate --model "$tmp/clip.ini" --set damper.law=clipped-groundhook \
  --t-end 1 --out "$tmp/x.csv"
# an on-off law beside dry friction runs (issue 15/12: one constrained-flow layer; the
# numbers are checked by tests/peer/constraint_mixed.py): the body's switching and the
# friction's sticking both appear among the events
if "$J" simulate --model "$tmp/sky.ini" --set suspension.friction=50 --ic x1_dot=0.3 --t-end 1 \
  --out "$tmp/x.csv" --events "$tmp/ev.csv" 2>/dev/null &&
  grep -q ',suspension_reference,' "$tmp/ev.csv" && grep -q ',suspension_friction,' "$tmp/ev.csv"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: skyhook with dry friction on the suspension did not run through"
fi
net() { # the quarter car as a network, with the suspension's extra lines given
  printf '[model]\ntype = network\n[mass.body]\nmass = 592.25\n[mass.wheel]\nmass = 108.5\n'
  printf '[element.suspension]\nbetween = body wheel\nk1 = 55000\n%s\n' "$1"
  printf '[element.tyre]\nbetween = wheel road\nk1 = 258000\n'
}
net 'damper = skyhook
c_min = 300
c_max = 3000' > "$tmp/net0.ini"
expect 2 "suspension.*reference" -- "$J" simulate --model "$tmp/net0.ini" --t-end 1
for ref in "frame|no mass called 'frame'" "2|expected a mass name" "body body|twice"; do
  r=${ref%%|*} pat=${ref#*|}
  expect 2 "$pat" -- "$J" simulate --model "$tmp/net0.ini" --set "element.suspension.reference=$r" --t-end 1
done
{ cat "$tmp/net0.ini"; printf '[mass.frame]\nmass = 10\n[element.mount]\nbetween = frame ground\nk1 = 1e5\n'; } > "$tmp/net1.ini"
expect 2 "own coordinates" -- "$J" simulate --model "$tmp/net1.ini" --set element.suspension.reference=frame --t-end 1
# the network is the quarter car (columns body, wheel for x1, x2): skyhook on the body,
# groundhook on the wheel
for law in "skyhook|body" "groundhook|wheel" "clipped-skyhook|body"; do
  l=${law%%|*} ref=${law#*|}
  extra=""; [ "$l" = clipped-skyhook ] && extra="c_sky = 2500"
  net "damper = $l
c_min = 300
c_max = 3000
$extra
reference = $ref" > "$tmp/n.ini"
  qc "law = $l
c_min = 300
c_max = 3000
$extra" > "$tmp/q.ini"
  # shellcheck disable=SC2086
  "$J" simulate --model "$tmp/n.ini" $R --t-end 3 --out "$tmp/n.csv" --events "$tmp/ne.csv" > /dev/null &&
    "$J" simulate --model "$tmp/q.ini" $R --t-end 3 --out "$tmp/q.csv" --events "$tmp/qe.csv" > /dev/null &&
    [ "$(tail -n +2 "$tmp/n.csv" | cksum)" = "$(tail -n +2 "$tmp/q.csv" | cksum)" ] &&
    cmp -s "$tmp/ne.csv" "$tmp/qe.csv" &&
    [ "$(wc -l < "$tmp/qe.csv")" -gt 20 ] && pass=$((pass + 1)) ||
    { fail=$((fail + 1)); echo "FAIL: $l: the network differs from the quarter car"; }
done
# branches of the on-off law: bit 0 rebound, bit 1 W >= 0, bit 2 sliding
# a sliding branch has the modes of its sliding flow (tests/peer/slide_modes.py checks them);
# here: they are there, named as sliding
"$J" modes --model "$tmp/sky.ini" --damped --branch 5 > "$tmp/ms.txt" &&
  grep -q "damper suspension slides on its switching surface" "$tmp/ms.txt" &&
  [ "$(grep -c '^[0-9]' "$tmp/ms.txt")" -eq 1 ] && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: modes of the sliding branch 5"; }
# its NNM is the wheel on its tyre alone, sqrt(258000 / 108.5) rad/s, with the body held (the
# graph has no slave term: x1 stays 0 in V = {R x = 0, R x' = 0}), by both methods; a master
# the sliding holds is refused, and rom and settle through the branch are not yet there
for m in graph parametrisation; do
  "$J" nnm --model "$tmp/sky.ini" --nnm 1 --branch 4 --order 5 --method $m --json "$tmp/n4.json" > /dev/null &&
    awk -v g=$m '/"omega"/ { w = $2 + 0; d = w - sqrt(258000 / 108.5); if (d < 0) d = -d; ok = d < 1e-9 * w }
       g == "graph" && /"X":|"Y":/ && !/\[\]/ { bad = 1 } END { exit !(ok && !bad) }' "$tmp/n4.json" &&
    pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: the $m NNM of the sliding branch 4"; }
done
expect 2 "NNM 1: the master coordinate cannot move while the damper slides" -- \
  "$J" nnm --model "$tmp/sky.ini" --nnm 1 --branch 4 --master x1
expect 2 "slides on its switching surface there, entered with its reference position" -- \
  "$J" rom --model "$tmp/sky.ini" --nnm 1 --amp 0.05 --t-end 1
"$J" modes --model "$tmp/sky.ini" --damped --branch 3 > "$tmp/m.txt" &&
  "$J" nnm --model "$tmp/sky.ini" --nnm 1 --branch 3 > /dev/null &&
  "$J" modes --model "$tmp/clip.ini" --damped --branch 3 > /dev/null &&
  "$J" nnm --model "$tmp/clip.ini" --nnm 1 --branch 3 > /dev/null &&
  "$J" settle --model "$tmp/clip.ini" --nnm 1 --amp 0.05 --t-end 2 > /dev/null &&
  "$J" settle --model "$tmp/sky.ini" --nnm 1 --amp 0.05 --t-end 2 > /dev/null &&
  "$J" sweep --job simulate --model "$tmp/sky.ini" --sweep set.damper.c_max=1000:4000:3 \
    --sweep ic.x1=0.01:0.05:2 --t-end 2 --out "$tmp/sw.csv" > /dev/null 2>&1 &&
  [ "$(grep -c ',ok,' "$tmp/sw.csv")" -eq 6 ] && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: modes, nnm, settle or sweep of a semi-active model"; }
echo "semiactive: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
