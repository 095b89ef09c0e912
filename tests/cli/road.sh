#!/bin/sh
# simulate --road/--speed (issue 14): every bad road input exits 2 with one line naming the
# option and writes nothing; a network with `between = wheel road` over the bump gives the
# quarter-car preset's trajectory (the same equations written another way) and its wheel
# rises over the 70 mm bump; a model without road elements is refused; a [road] section in
# the model file is the same as --road, and --road/--speed replace it.
J=$1
. "$(dirname "$0")/expect.sh"
tmpdir
B="half-sine:height=70mm,length=0.5,at=1"
refuse_each "$J" "simulate --model quarter-car-pwc --t-end 1" \
  "--road bogus:height=1 --speed 3|--road bogus" \
  "--road half-sine:height=70mm,length=-1,at=1 --speed 3|--road half-sine.*length" \
  "--road $B,colour=red --speed 3|--road half-sine.*colour" \
  "--road $B --speed 0|--speed 0" \
  "--road $B|--speed" \
  "--road $B --speed fast|--speed fast" \
  "--speed 3|--speed without --road"
cp "$(dirname "$0")/../data/ground_network.ini" "$tmp/ground.ini"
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
# --outputs: a bad name exits 2 naming the option and writes nothing; the columns against
# closed forms: at rest the tyre carries (M + m) g = 6874.3575 N, r_tyre is the half-sine's
# H sin(pi (v t - X) / L), U_tyre = x2 - r, kind is switch exactly on the --events rows, and
# x1_ddot is the 2nd-order central difference of x1_dot on a 1e-4 s grid away from switches.
expect 2 "--outputs x1_ddot,zeta: outputs: 'zeta' is not an output" -- "$J" simulate --model \
  quarter-car-pwl --t-end 1 --outputs x1_ddot,zeta --out "$tmp/x.csv"
expect 2 "--outputs load_suspension: .*not a tyre" -- "$J" simulate --model quarter-car-pwl \
  --t-end 1 --outputs load_suspension --out "$tmp/x.csv"
[ -e "$tmp/x.csv" ] && { fail=$((fail + 1)); echo "FAIL: a bad --outputs wrote --out"; }
"$J" simulate --model quarter-car-pwl --t-end 1 --dt-out 1e-4 --road "$B" --speed 10kmh \
  --outputs all --out "$tmp/o.csv" --events "$tmp/oe.csv" > /dev/null || {
  fail=$((fail + 1)); echo "FAIL: --outputs all"; }
head -1 "$tmp/o.csv" | grep -q '^t,x1,x2,x1_dot,x2_dot,mode,x1_ddot,x2_ddot,U_suspension,U_tyre,V_suspension,V_tyre,F_suspension,F_tyre,load_tyre,r_tyre,kind$' &&
  pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: --outputs all header"; head -1 "$tmp/o.csv"; }
if awk -F, -v n_ev="$(($(wc -l < "$tmp/oe.csv") - 1))" '
  NR == 1 { next }
  { t = $1; r = (t * 10 / 3.6 >= 1 && t * 10 / 3.6 <= 1.5) ? 0.07 * sin(3.141592653589793 * (t * 10 / 3.6 - 1) / 0.5) : 0
    d = $16 - r; if (d < 0) d = -d; if (d > er) er = d
    d = $10 - ($3 - $16); if (d < 0) d = -d; if (d > eu) eu = d
    if (t < 0.3) { d = $15 - 6874.3575; if (d < 0) d = -d; if (d > el) el = d }
    if ($17 == "switch") sw++; else if ($17 != "grid") bad++
    if ($17 == "switch") last_sw = NR
    T[NR] = t; A[NR] = $7; Vv[NR] = $4; K[NR] = $17 }
  END {
    for (i = 3; i < NR; i++) {
      if (K[i - 1] != "grid" || K[i] != "grid" || K[i + 1] != "grid") continue
      if (T[i] < 0.37 && T[i] > 0.35) continue
      fd = (Vv[i + 1] - Vv[i - 1]) / (T[i + 1] - T[i - 1]); d = fd - A[i]; if (d < 0) d = -d
      if (d > ea) ea = d
    }
    ok = er < 1e-12 && eu < 1e-12 && el < 1e-9 && sw == n_ev && sw > 0 && !bad && ea < 1e-3
    if (!ok) printf "r %g U %g load %g switches %d/%d bad %d accel %g\n", er, eu, el, sw, n_ev, bad, ea
    exit !ok }' "$tmp/o.csv"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: --outputs columns against their closed forms"
fi
# compare --road: both runs drive over the road: the nonlinear columns are simulate --road's,
# the _lin columns simulate --linearized --road's, bit for bit; a bad road exits 2.
P="pothole:depth=40mm,length=0.6,at=2,track=left"
"$J" compare --model full-car-pwl --road "$P" --speed 10 --t-end 1.5 --dt-out 0.01 \
  --out "$tmp/cmp.csv" > /dev/null &&
  "$J" simulate --model full-car-pwl --road "$P" --speed 10 --t-end 1.5 --dt-out 0.01 \
    --out "$tmp/cnl.csv" > /dev/null &&
  "$J" simulate --model full-car-pwl --linearized --road "$P" --speed 10 --t-end 1.5 \
    --dt-out 0.01 --out "$tmp/clin.csv" > /dev/null || { fail=$((fail + 1)); echo "FAIL: compare --road runs"; }
if /usr/bin/python3 - "$tmp/cmp.csv" "$tmp/cnl.csv" "$tmp/clin.csv" <<'PY'
import csv, sys
c = list(csv.DictReader(open(sys.argv[1])))
nl = {r["t"]: r for r in csv.DictReader(open(sys.argv[2]))}
lin = {r["t"]: r for r in csv.DictReader(open(sys.argv[3]))}
names = ["z", "alpha", "beta", "x1", "x2", "x3", "x4"]
ok = len(c) == 151 and max(abs(float(r["x1"])) for r in c) > 0.01
for r in c:
    ok = ok and all(r[k] == nl[r["t"]][k] and r[k + "_lin"] == lin[r["t"]][k] for k in names)
sys.exit(0 if ok else 1)
PY
then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: compare --road columns"; fi
expect 2 "--road bump" -- "$J" compare --model full-car-pwl --road bump:height=1 --speed 3 \
  --t-end 1 --out "$tmp/x.csv"
expect 2 "--speed without --road" -- "$J" compare --model full-car-pwl --speed 3 --t-end 1 \
  --out "$tmp/x.csv"
[ -e "$tmp/x.csv" ] && { fail=$((fail + 1)); echo "FAIL: a bad compare --road wrote --out"; }
echo "road.sh: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
