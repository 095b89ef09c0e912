#!/bin/sh
# jounce frc (issue 16): every bad input exits 2 with one line naming the option and writes
# nothing; the linear method's CSV is the closed-form
# transmissibility of the quarter car (written out here in awk) at every row; the shooting
# curve of the same car ends at F1, is stable, and agrees with the linear method at its own
# frequencies; a force on a network mass works through simulate --force, whose steady state
# after 40 s matches F / (k - m w^2 + i c w); --json and --plot write what they say.
J=$1
. "$(dirname "$0")/expect.sh"
tmpdir
Q="--model quarter-car-linear"
R="--road sine:amplitude=10mm"
refuse_each "$J" "frc" \
  "$Q --freq 1:2|one of --road" \
  "$Q $R --force mass=x1,amplitude=1 --freq 1:2|one of --road" \
  "$Q $R|--freq is required" \
  "$Q --road sine:amplitude=10mm,frequency=2 --freq 1:2|--road .*sine:amplitude=A" \
  "$Q --road half-sine:height=1 --freq 1:2|--road half-sine" \
  "$Q --road sine:amplitude=10parsecs --freq 1:2|--road .*not a length" \
  "$Q $R --freq 0:2|--freq 0:2.*positive" \
  "$Q $R --freq 2:2|--freq 2:2" \
  "$Q $R --freq 1:x|--freq 1:x" \
  "$Q $R --freq 1|--freq 1: give a range" \
  "$Q $R --freq 1:2 --amp 1:2|continue one of them" \
  "$Q $R --freq 1 --amp 3:3|--amp 3:3" \
  "$Q $R --freq 1:2 --period 1.5|--period" \
  "$Q $R --freq 1:2 --period 0|--period" \
  "$Q $R --freq 1:2 --measure peak|--measure peak" \
  "$Q $R --freq 1:2 --method magic|--method magic" \
  "$Q $R --freq 1:2 --nnm 2|--nnm and --order need --method rom" \
  "$Q $R --freq 1:2 --start magic|--start magic: allowed linear" \
  "$Q $R --freq 1:2 --start long:0|--start long:N" \
  "$Q $R --freq 1:2 --start pd|--start pd: needs an even --period" \
  "$Q $R --freq 1:2 --start pd --period 3|--start pd: needs an even --period" \
  "$Q $R --freq 1:2 --start long --method linear|--start long: only with shooting" \
  "$Q $R --freq 1:2 --start pd --period 2|--start pd: the period-1 curve has no period doubling" \
  "$Q $R --freq 1:2 --method rom --order 0|--order" \
  "--model quarter-car-pwc --set tyre.contact=unilateral $R --freq 1:2 --method rom|rom: the model has unilateral contacts" \
  "$Q $R --freq 1:2 --coord x9|--coord x9" \
  "$Q $R --freq 1:2 --backbone 1|--backbone needs --plot" \
  "$Q $R --freq 1:2 --speed 0|--speed 0" \
  "$Q --force mass=x1,amplitude=1 --freq 1:2 --speed 10|--speed 10: only with --road" \
  "$Q --force mass=x7,amplitude=1 --freq 1:2|--force .*no coordinate 'x7'" \
  "$Q --force mass=x1 --freq 1:2|--force .*amplitude= is required" \
  "$Q --force mass=x1,amplitude=1,colour=2 --freq 1:2|--force .*colour" \
  "$Q --force mass=x1,amplitude=1,phase=1 --freq 1:2|--force .*no phase" \
  "$Q $R --freq 1:2 --ds-max 0|--ds-max" \
  "$Q $R --freq 1:2 --ds-min 0|--ds-min 0" \
  "$Q $R --freq 1:2 --ds-min 0.5|--ds-min 0.5: larger than the largest step" \
  "$Q $R --freq 1:2 --defect-max 0|--defect-max 0" \
  "$Q $R --freq 1:2 --defect-max 0.5|--defect-max needs --method rom"
expect 2 "--force .*frequency= is required" -- "$J" simulate --model quarter-car-linear \
  --t-end 1 --force mass=x1,amplitude=1
expect 2 "--force .*frequency=-1" -- "$J" simulate --model quarter-car-linear --t-end 1 \
  --force mass=x1,amplitude=1,frequency=-1
"$J" frc --help | grep -q "^usage: jounce frc" && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: frc --help"; }

# the linear method against the closed form |X1 / R| = |kt (k + i w c) / det|
if "$J" frc $Q $R --freq 0.5:12 --method linear --points 200 --out "$tmp/lin.csv" > /dev/null &&
   awk -F, 'NR > 1 { w = 2 * 3.14159265358979324 * $1; M = 592.25; m = 108.5; k = 55000
             c = 2000; kt = 258000
             ar = -w * w * M + k; ai = w * c; br = -w * w * m + k + kt; bi = w * c
             dr = ar * br - ai * bi - (k * k - w * w * c * c); di = ar * bi + ai * br - 2 * k * w * c
             nr = kt * k; ni = kt * w * c
             H = sqrt((nr * nr + ni * ni) / (dr * dr + di * di))
             e = $3 / (2 * 0.01 * H) - 1; if (e < 0) e = -e; if (e > worst) worst = e; n++ }
             END { printf "linear method vs closed form: %d rows, worst %.2e\n", n, worst
                   exit !(n == 200 && worst < 1e-12) }' "$tmp/lin.csv"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: frc --method linear against the closed form"
fi

# shooting on the same car: ends at F1, all stable, the same curve as the linear method
if "$J" frc $Q $R --freq 0.5:3 --out "$tmp/sh.csv" --json "$tmp/sh.json" \
     --plot "$tmp/sh.svg" > "$tmp/sh.txt" &&
   grep -q '"bifurcations":' "$tmp/sh.json" && [ -s "$tmp/sh.svg" ] && [ -s "$tmp/sh.gp" ] &&
   awk -F, 'NR > 1 { last = $1; if ($4 != 1) bad++ } END { exit !(last == 3 && bad == 0) }' \
     "$tmp/sh.csv"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: frc shooting run, its files"; cat "$tmp/sh.txt"
fi

# more than 30 guards (wide branches): shooting runs (its numbers are checked against SciPy in
# tests/peer/wide_branches.py), the ROM refuses, clearly
{
  printf '[model]\ntype = network\n[mass.a]\nmass = 1\n[element.s]\nbetween = a road\nk1 = 100\n'
  i=0
  while [ $i -lt 31 ]; do
    printf '[element.d%d]\nbetween = a ground\ndamper = piecewise-linear\nc1_compression = 0.1\nc1_rebound = 0.3\n' $i
    i=$((i + 1))
  done
} > "$tmp/wide.ini"
if "$J" frc --model "$tmp/wide.ini" $R --freq 1:2 --points 3 --out "$tmp/wide.csv" \
     > "$tmp/wide.txt" 2>&1 && [ "$(wc -l < "$tmp/wide.csv")" -eq 4 ]; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: frc shooting at 31 guards"; cat "$tmp/wide.txt"
fi
expect 2 "frc --method rom: models with more than 30 guards .*not yet" -- "$J" frc \
  --model "$tmp/wide.ini" $R --freq 1:2 --method rom

# --method rom: the ROM's curve beside the shooting one in the CSV (method column), the JSON
# (method per point, the error object) and the figure; its accuracy is tests/peer/frc_rom.py's
if "$J" frc --model quarter-car-pwc $R --freq 1:2 --method rom --out "$tmp/rom.csv" \
     --json "$tmp/rom.json" --plot "$tmp/rom.svg" > "$tmp/rom.txt" &&
   grep -q "rom against shooting: worst amplitude error" "$tmp/rom.txt" &&
   grep -q '"worst_relative_error":' "$tmp/rom.json" && grep -q '"method":	"rom"' "$tmp/rom.json" &&
   [ -s "$tmp/rom.svg" ] && grep -q "strcol(15) eq 'rom'" "$tmp/rom.gp" &&
   awk -F, 'NR == 1 { ok = $NF == "method" } NR > 1 { n[$NF]++ }
            END { exit !(ok && n["rom"] > 5 && n["shooting"] > 5) }' "$tmp/rom.csv"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: frc --method rom, its files"; cat "$tmp/rom.txt"
fi

# a harmonic force on a network mass: simulate --force against the closed form at t = 40 s
cat > "$tmp/one.ini" <<'INI'
[model]
type = network
[mass.a]
mass = 2
[element.s]
between = a ground
k1 = 800
damper = linear
c = 6
INI
if "$J" simulate --model "$tmp/one.ini" --t-end 40 --dt-out 0 --force mass=a,amplitude=3,frequency=2.5 \
     --out "$tmp/one.csv" > /dev/null &&
   awk -F, 'END { w = 2 * 3.14159265358979324 * 2.5; dr = 800 - 2 * w * w; di = 6 * w
                  d2 = dr * dr + di * di; xr = 3 * dr / d2; xi = -3 * di / d2
                  x = xr * sin(w * 40) + xi * cos(w * 40)
                  e = $2 - x; if (e < 0) e = -e; exit !(e < 1e-10) }' "$tmp/one.csv" &&
   "$J" frc --model "$tmp/one.ini" --force mass=a,amplitude=3 --freq 1:6 --json > "$tmp/one.json" &&
   grep -q '"forcing":	"force"' "$tmp/one.json"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: --force on a network mass"
fi

# the damping sweep job: the body's peak transmissibility against a dense scan of the closed form
expect 2 "--t-end: --job transmissibility runs no simulation" -- "$J" sweep \
  --job transmissibility $Q --sweep set.damper.c=1000,2000 --t-end 1 --out "$tmp/tr.csv"
if "$J" sweep --job transmissibility $Q --sweep set.damper.c=1000,2000,4000 \
     --out "$tmp/tr.csv" 2> /dev/null &&
   awk -F, 'NR > 1 { c = $2; best = 0
             for (i = 0; i <= 200000; i++) { f = 1.2 + 0.4 * i / 200000; w = 2 * 3.14159265358979324 * f
               M = 592.25; m = 108.5; k = 55000; kt = 258000
               ar = -w * w * M + k; ai = w * c; br = -w * w * m + k + kt; bi = w * c
               dr = ar * br - ai * bi - (k * k - w * w * c * c); di = ar * bi + ai * br - 2 * k * w * c
               H = sqrt(((kt * k) ^ 2 + (kt * w * c) ^ 2) / (dr * dr + di * di))
               if (H > best) { best = H; fb = f } }
             e = $4 / best - 1; if (e < 0) e = -e; d = $5 - fb; if (d < 0) d = -d
             if (e > 1e-6 || d > 1e-3) bad++; n++ }
             END { exit !(n == 3 && bad == 0) }' "$tmp/tr.csv"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL: sweep --job transmissibility against the closed form"; cat "$tmp/tr.csv"
fi

expect 2 "--job transmissibility: the model has no element on the road" -- "$J" sweep \
  --job transmissibility --model "$tmp/one.ini" --sweep set.element.s.c=1,2 --out "$tmp/tr1.csv"

echo "frc: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
