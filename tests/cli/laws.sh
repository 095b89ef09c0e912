#!/bin/sh
# The laws of issue 15 from the command line: every bad stop, valve, anti-roll and tyre key
# exits 2 with one line naming the key; a model with stops runs and its events name the stop
# guards; `jounce show` prints the keys back and the printed model loads to the same run.
J=$1
. "$(dirname "$0")/expect.sh"
tmpdir
Q="--model quarter-car-pwl --t-end 0.5"
STOP="--set spring.gap_compression=0.03 --set spring.stop_k1=2e5 --set spring.stop_k3=1e9"
VALVE="--set damper.law=valve --set damper.knee1_rebound=0.1 --set damper.slope2_rebound=2500"
refuse_each "$J" "simulate $Q" \
  "--set spring.gap_compression=0.03|spring.gap_compression=0.03: a stop needs a stop spring" \
  "--set spring.stop_k3=1e9|spring.stop_k3=1e9: a stop spring needs gap_compression" \
  "--set spring.gap_rebound=0 --set spring.stop_k1=1|spring.gap_rebound=0: .*allowed > 0" \
  "--set spring.gap_rebound=0.1 --set spring.stop_k1=-5|spring.stop_k1=-5: .*allowed >= 0" \
  "--set spring.stop_k0=5|spring.stop_k0=5: unknown key" \
  "--set damper.law=valve --set damper.knee1_compression=0.05|damper.slope2_compression: missing" \
  "$VALVE --set damper.knee2_rebound=0.05 --set damper.slope3_rebound=1|damper.knee2_rebound=0.05: must lie beyond knee1_rebound \\(0.1\\)" \
  "--set damper.law=valve --set damper.knee2_rebound=0.3|damper.knee2_rebound=0.3: unknown key" \
  "--set damper.knee1_rebound=0.3|damper.knee1_rebound=0.3: unknown key"
# anti-roll bars, combinations, the quarter car tyre
expect 2 "front.antiroll=0: 0 is out of range: allowed > 0" -- \
  "$J" modes --model full-car --set front.antiroll=0
{ cat "$(dirname "$0")/../data/two_masses.ini"; cat <<'INI'; } > "$tmp/net.ini"
[element.ga]
between = a ground
k1 = 100
[element.bar]
combination = 1 a -1 b
k1 = 50
INI
"$J" modes --model "$tmp/net.ini" >/dev/null 2>&1 && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: a combination element does not load"; }
for a in "element.bar.between=a b|element.bar.between=a b: give between or combination, not both" \
         "element.bar.combination=x a|element.bar.combination=x a: .x a.: expected pairs" \
         "element.bar.combination=1 a -1 a|mass 'a' appears twice" \
         "element.bar.combination=1 a 2 c|no mass called 'c'" \
         "element.bar.gap_rebound=0.1|element.bar.gap_rebound=0.1: a stop needs a stop spring .*, or restitution for a rigid stop"; do
  expect 2 "${a#*|}" -- "$J" modes --model "$tmp/net.ini" --set "${a%%|*}"
done
"$J" simulate --model quarter-car-pwl --set tyre.contact=unilateral --ic x2=0.05 --t-end 0.5 \
  --events "$tmp/ev.csv" --out "$tmp/u.csv" >/dev/null && grep -q '^[0-9.e-]*,tyre,falling' "$tmp/ev.csv" &&
  pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: the quarter car tyre does not touch down"; }
"$J" modes --model "$tmp/net.ini" --set element.bar.gap_rebound=0.1 --set element.bar.stop_k1=1e5 \
  --set element.bar.restitution=0.5 >/dev/null 2>"$tmp/err" ; rc=$?
[ "$rc" -eq 2 ] && grep -q "compliant (stop_k1 .. stop_k9) or rigid (restitution), not both" "$tmp/err" &&
  pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a compliant and rigid stop at once"; }
# analyses that do not apply say so: no NNM in a stop branch
# shellcheck disable=SC2086
expect 2 "branch 3 has element suspension in a stop or beyond a valve knee" -- \
  "$J" nnm --model quarter-car-pwl $STOP --branch 3 --nnm 1
# the skeleton across the stop: shooting follows the backbone past it (test_skeleton checks
# it against the closed form), harmonic and nnm end at the gap and say so
# shellcheck disable=SC2086
"$J" skeleton --model quarter-car-pwl $STOP --nnm 1 --amp-max 0.06 --points 10 > "$tmp/sk.txt" &&
  grep -q "^shooting .* reached the end" "$tmp/sk.txt" &&
  [ "$(grep -c "element suspension reaches its compression stop" "$tmp/sk.txt")" -eq 2 ] &&
  pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: the skeleton across a bump stop"; }
# the stops' branch is an int mask: more than 30 stop guards are refused, not shifted past it
i=0
{ printf '[model]\ntype = network\n'
  while [ $i -lt 16 ]; do
    printf '[mass.m%d]\nmass = 1\n[element.g%d]\nbetween = m%d ground\nk1 = %d\n' $i $i $i $((100 + i))
    printf 'gap_compression = 0.01\ngap_rebound = 0.01\nstop_k1 = 100\n'
    i=$((i + 1))
  done; } > "$tmp/many.ini"
expect 2 "skeleton: the model has 32 bump and rebound stops, at most 30 are followed" -- \
  "$J" skeleton --model "$tmp/many.ini" --nnm 1 --amp 0.02 --method shooting
# shellcheck disable=SC2086
"$J" nnm --model quarter-car-pwl $STOP --branch 1 --nnm 1 >/dev/null && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: the NNM of a branch clear of the stops"; }
# a run into the bump stop: the stop's guard fires both ways
# shellcheck disable=SC2086
if "$J" simulate $Q $STOP --ic x1=0.1 --events "$tmp/ev.csv" --out "$tmp/a.csv" >/dev/null &&
   grep -q 'suspension_stop_compression,rising' "$tmp/ev.csv" &&
   grep -q 'suspension_stop_compression,falling' "$tmp/ev.csv"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: a run into the bump stop does not enter and leave it"
fi
# a valve run crosses its rebound knee both ways
# shellcheck disable=SC2086
if "$J" simulate --model quarter-car-pwl --t-end 1 $VALVE --ic x1=0.05 --events "$tmp/ev.csv" --out "$tmp/v.csv" >/dev/null &&
   grep -q 'suspension_knee1_rebound,rising' "$tmp/ev.csv" &&
   grep -q 'suspension_knee1_rebound,falling' "$tmp/ev.csv"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: a valve run does not cross its knee"
fi
# show prints the stop keys, and the printed model gives the same run
# shellcheck disable=SC2086
"$J" show --model quarter-car-pwl $STOP > "$tmp/m.ini"
if grep -q '^gap_compression = 0.03' "$tmp/m.ini" && grep -q '^stop_k3 = 1e9' "$tmp/m.ini" &&
   "$J" simulate --model "$tmp/m.ini" --t-end 0.5 --ic x1=0.1 --out "$tmp/b.csv" >/dev/null &&
   cmp -s "$tmp/a.csv" "$tmp/b.csv"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: show does not round-trip the stops"
fi
# the law table's keys (jounce models --laws) are all in docs/models.md, line for line
docs="$(dirname "$0")/../../docs/models.md"
"$J" models --laws > "$tmp/laws.txt"
missing=0
while IFS= read -r line; do
  grep -qxF -- "$line" "$docs" || { missing=$((missing + 1)); echo "not in docs/models.md: $line"; }
done < "$tmp/laws.txt"
if [ "$missing" -eq 0 ] && [ "$(wc -l < "$tmp/laws.txt")" -ge 30 ]; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: jounce models --laws and docs/models.md differ"
fi
expect 2 "unknown key, or not used by the laws chosen; allowed here: law \\(linear\\|.*\\|valve\\), and for law = valve: c1_compression, knee1_compression" -- \
  "$J" simulate $Q --set damper.law=valve --set damper.c1_compression=1 --set damper.c1_rebound=1 --set damper.colour=1
expect 2 "damper.stiffening_k3=-1: -1 is out of range: allowed >= 0" -- \
  "$J" simulate $Q --set damper.law=stiffening --set damper.stiffening_k3=-1
# a law in model files through the table alone: the stiffening damper is the cubic spring k3
# beside a piecewise-linear damper, the same motion by another path
"$J" simulate --model quarter-car-pwl --set spring.law=cubic --set spring.k3=5.5e6 --ic x1=0.08 \
  --t-end 1 --out "$tmp/cubic.csv" > /dev/null
"$J" simulate --model quarter-car-pwl --set damper.law=stiffening --set damper.stiffening_k3=5.5e6 \
  --ic x1=0.08 --t-end 1 --out "$tmp/stiff.csv" > /dev/null
if awk -F, 'NR == FNR { a[FNR] = $0; next }
  { split(a[FNR], b, ","); if (FNR == 1) next
    for (i = 2; i <= 5; i++) { d = $i - b[i]; if (d < 0) d = -d; if (d > 1e-12) bad = 1 } }
  END { exit (bad || FNR < 100) }' "$tmp/cubic.csv" "$tmp/stiff.csv"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: damper law stiffening differs from the cubic spring"
fi
echo "laws: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
