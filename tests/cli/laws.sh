#!/bin/sh
# The laws of issue 15 from the command line: every bad stop, valve, anti-roll and tyre key
# exits 2 with one line naming the key; a model with stops runs and its events name the stop
# guards; `jounce show` prints the keys back and the printed model loads to the same run.
J=$1
. "$(dirname "$0")/expect.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
Q="--model quarter-car-pwl --t-end 0.5"
STOP="--set spring.gap_compression=0.03 --set spring.stop_k1=2e5 --set spring.stop_k3=1e9"
for a in "--set spring.gap_compression=0.03|spring.gap_compression=0.03: a stop needs a stop spring" \
         "--set spring.stop_k3=1e9|spring.stop_k3=1e9: a stop spring needs gap_compression" \
         "--set spring.gap_rebound=0 --set spring.stop_k1=1|spring.gap_rebound=0: .*allowed > 0" \
         "--set spring.gap_rebound=0.1 --set spring.stop_k1=-5|spring.stop_k1=-5: .*allowed >= 0" \
         "--set spring.stop_k0=5|spring.stop_k0=5: unknown key"; do
  args=${a%%|*} pat=${a#*|}
  # shellcheck disable=SC2086
  expect 2 "$pat" -- "$J" simulate $Q $args --out "$tmp/x.csv"
done
# a run into the bump stop: the stop's guard fires both ways
# shellcheck disable=SC2086
if "$J" simulate $Q $STOP --ic x1=0.1 --events "$tmp/ev.csv" --out "$tmp/a.csv" >/dev/null &&
   grep -q 'suspension_stop_compression,rising' "$tmp/ev.csv" &&
   grep -q 'suspension_stop_compression,falling' "$tmp/ev.csv"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: a run into the bump stop does not enter and leave it"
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
echo "laws: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
