#!/bin/sh
# simulate --road/--speed (issue 14): every bad road input exits 2 with one line naming the
# option and writes nothing; a network with `between = wheel road` over the bump gives the
# quarter-car preset's trajectory (the same equations written another way) and its wheel
# rises over the 70 mm bump; a model without road elements is refused; a [road] section in
# the model file is the same as --road, and --road/--speed replace it.
J=$1
. "$(dirname "$0")/expect.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
B="half-sine:height=70mm,length=0.5,at=1"
for a in "--road bogus:height=1 --speed 3|--road bogus" \
         "--road half-sine:height=70mm,length=-1,at=1 --speed 3|--road half-sine.*length" \
         "--road $B,colour=red --speed 3|--road half-sine.*colour" \
         "--road $B --speed 0|--speed 0" \
         "--road $B|--speed" \
         "--road $B --speed fast|--speed fast" \
         "--speed 3|--speed without --road"; do
  args=${a%%|*} pat=${a#*|}
  # shellcheck disable=SC2086
  expect 2 "$pat" -- "$J" simulate --model quarter-car-pwc --t-end 1 $args --out "$tmp/x.csv"
  if [ -e "$tmp/x.csv" ]; then fail=$((fail + 1)); echo "FAIL: $args wrote --out"; fi
done
cat > "$tmp/ground.ini" <<'INI'
[model]
type = network
[mass.body]
mass = 592.25
[mass.wheel]
mass = 108.5
[element.suspension]
between = body wheel
k1 = 55000
damper = linear
c = 2000
[element.tyre]
between = wheel ground
k1 = 258000
INI
expect 2 "--road.*no element on the road" -- "$J" simulate --model "$tmp/ground.ini" --t-end 1 \
  --road "$B" --speed 10kmh --out "$tmp/x.csv"
sed 's/between = wheel ground/between = wheel road/' "$tmp/ground.ini" > "$tmp/road.ini"
"$J" simulate --model "$tmp/road.ini" --t-end 2 --road "$B" --speed 10kmh --dt-out 0.01 \
  --out "$tmp/net.csv" > /dev/null &&
  "$J" simulate --model quarter-car-linear --t-end 2 --road "$B" --speed 10kmh --dt-out 0.01 \
    --out "$tmp/qc.csv" > /dev/null || { fail=$((fail + 1)); echo "FAIL: road runs"; }
if awk -F, 'NR == FNR { if (FNR > 1) { a[FNR] = $2; b[FNR] = $3 } next }
            FNR > 1 { d = $2 - a[FNR]; if (d < 0) d = -d; e = $3 - b[FNR]; if (e < 0) e = -e
                      if (d > m) m = d; if (e > m) m = e; if ($3 > p) p = $3 }
            END { exit !(m < 1e-9 && p > 0.02) }' "$tmp/qc.csv" "$tmp/net.csv"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: network on the road differs from the quarter car"
fi
# [road] in the model file drives simulate without --road, bit for bit the same run; --speed
# replaces its speed; --road replaces its profiles; a bad [road] entry names file and line.
{ cat "$tmp/road.ini"; printf '[road]\nspeed = 10kmh\nprofile = %s\n' "$B"; } > "$tmp/file.ini"
"$J" simulate --model "$tmp/file.ini" --t-end 2 --dt-out 0.01 --out "$tmp/file.csv" > /dev/null &&
  cmp -s "$tmp/file.csv" "$tmp/net.csv" && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: [road] differs from --road"; }
"$J" simulate --model "$tmp/file.ini" --t-end 2 --dt-out 0.01 --speed 10kmh --out "$tmp/f2.csv" \
  > /dev/null && cmp -s "$tmp/f2.csv" "$tmp/net.csv" && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: [road] with --speed 10kmh"; }
"$J" simulate --model "$tmp/file.ini" --t-end 2 --dt-out 0.01 --speed 20kmh --out "$tmp/f3.csv" \
  > /dev/null && ! cmp -s "$tmp/f3.csv" "$tmp/net.csv" && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: --speed does not replace road.speed"; }
"$J" simulate --model "$tmp/file.ini" --t-end 2 --dt-out 0.01 --road "step:height=0,at=1" \
  --out "$tmp/f4.csv" > /dev/null &&
  awk -F, 'NR > 1 && ($2 != 0 || $3 != 0) { exit 1 }' "$tmp/f4.csv" && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: --road does not replace [road]'s profiles"; }
sed 's/^profile = .*/profile = bump:height=1/' "$tmp/file.ini" > "$tmp/bad.ini"
expect 2 "bad.ini:[0-9]*: road.profile: road: 'bump' is not a profile" -- "$J" simulate \
  --model "$tmp/bad.ini" --t-end 1 --out "$tmp/x.csv"
sed 's/^speed = .*/speed = 0/' "$tmp/file.ini" > "$tmp/bad.ini"
expect 2 "bad.ini:[0-9]*: road.speed: .*needs a speed > 0" -- "$J" simulate --model "$tmp/bad.ini" --t-end 1 \
  --out "$tmp/x.csv"
{ cat "$tmp/ground.ini"; printf '[road]\nspeed = 10kmh\nprofile = %s\n' "$B"; } > "$tmp/bad.ini"
expect 2 "bad.ini:[0-9]*: .*no element on the road" -- "$J" simulate --model "$tmp/bad.ini" \
  --t-end 1 --out "$tmp/x.csv"
[ -e "$tmp/x.csv" ] && { fail=$((fail + 1)); echo "FAIL: a bad [road] wrote --out"; }
"$J" show --model "$tmp/file.ini" | grep -q "^profile = $B" && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: show does not write [road]"; }
echo "road.sh: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
