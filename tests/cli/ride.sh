#!/bin/sh
# jounce ride (issue 14): bad input exits 2 with one line naming the option and writes
# nothing; the figures against what does not come from the ride code: the static tyre load
# (M + m) g, the JSON's a_w equal to the RMS of the a_w column, the full car's body point
# (x, y) accelerating as z'' - x alpha'' + y beta'' composed from simulate --outputs, and the
# sample count; --plot writes both figures with their scripts and data; the ride sweep job
# against jounce ride, and --road on sweep.
J=$1
. "$(dirname "$0")/expect.sh"
tmpdir
B="half-sine:height=70mm,length=0.5,at=1"
P="pothole:depth=40mm,length=0.6,at=1,track=left"
refuse_each "$J" "ride --model quarter-car-pwl --t-end 1 --json $tmp/x.json" \
  "|ride: no road: give --road" \
  "--road $B --speed 10kmh --at 1,0|--at 1,0: .*needs a body that pitches and rolls" \
  "--road $B --speed 10kmh --at 1|--at 1: expected X,Y" \
  "--road $B --speed 10kmh --at 1,y|--at y" \
  "--road bump:height=1 --speed 3|--road bump" \
  "--road $B|--speed" \
  "--road $B --speed 10kmh --plot $tmp/p.txt|--plot"
"$J" ride --help | grep -q -- "--at X,Y" && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: --help"; }

"$J" ride --model quarter-car-pwl --t-end 2 --road "$B" --speed 10kmh --json "$tmp/q.json" \
  --out "$tmp/q.csv" --plot "$tmp/q.svg" > /dev/null || { fail=$((fail + 1)); echo "FAIL: ride quarter car"; }
for f in q.svg q.gp q.psd.svg q.psd.gp q.psd.csv; do
  [ -s "$tmp/$f" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: --plot did not write $f"; }
done
if /usr/bin/python3 - "$tmp/q.json" "$tmp/q.csv" <<'PY'
import csv, json, math, sys
j = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
aw = math.sqrt(sum(float(r["a_w"]) ** 2 for r in rows) / len(rows))
rms = math.sqrt(sum(float(r["a"]) ** 2 for r in rows) / len(rows))
ok = (abs(j["tyres"][0]["static_load"] - (592.25 + 108.5) * 9.81) < 1e-8
      and abs(j["comfort"]["aw"] - aw) < 1e-9 * aw and abs(j["comfort"]["rms"] - rms) < 1e-9 * rms
      and j["samples"] == len(rows) == 2001 and j["suspensions"][0]["name"] == "suspension"
      and j["comfort"]["aw"] < j["comfort"]["rms"] and j["tyres"][0]["off_fraction"] == 0)
sys.exit(0 if ok else 1)
PY
then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: quarter-car ride figures"; fi

# the full car's body point (1.2, 0.5): its acceleration is z'' - 1.2 alpha'' + 0.5 beta''
"$J" ride --model full-car-pwl --t-end 1.5 --road "$P" --speed 10 --at 1.2,0.5 \
  --out "$tmp/fc.csv" > /dev/null &&
  "$J" simulate --model full-car-pwl --t-end 1.5 --road "$P" --speed 10 \
    --outputs z_ddot,alpha_ddot,beta_ddot,kind --out "$tmp/fs.csv" > /dev/null ||
  { fail=$((fail + 1)); echo "FAIL: full-car ride and simulate"; }
if /usr/bin/python3 - "$tmp/fc.csv" "$tmp/fs.csv" <<'PY'
import csv, sys
a = {round(float(r["t"]), 9): float(r["a"]) for r in csv.DictReader(open(sys.argv[1]))}
err, peak, n = 0.0, 0.0, 0
for r in csv.DictReader(open(sys.argv[2])):
    t = round(float(r["t"]), 9)
    if r["kind"] != "grid" or t not in a:
        continue
    v = float(r["z_ddot"]) - 1.2 * float(r["alpha_ddot"]) + 0.5 * float(r["beta_ddot"])
    err, peak, n = max(err, abs(v - a[t])), max(peak, abs(v)), n + 1
sys.exit(0 if n == len(a) and peak > 0.1 and err <= 1e-12 * peak else 1)
PY
then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: body point (1.2, 0.5)"; fi
# sweep --job ride: over a swept speed, every row equals jounce ride --json at that speed; a
# sweep without a road, or with a bad --road, exits 2 and writes nothing; --road on the
# simulate job gives simulate's own event count.
"$J" sweep --job ride --model quarter-car-pwl --road "$B" --sweep speed=2.5,7.5 --t-end 1.5 \
  --out "$tmp/sw.csv" --quiet || { fail=$((fail + 1)); echo "FAIL: sweep --job ride"; }
for v in 2.5 7.5; do
  "$J" ride --model quarter-car-pwl --road "$B" --speed $v --t-end 1.5 --json "$tmp/r$v.json" ||
    { fail=$((fail + 1)); echo "FAIL: ride at $v"; }
done
if /usr/bin/python3 - "$tmp/sw.csv" "$tmp/r2.5.json" "$tmp/r7.5.json" <<'PY'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ok = len(rows) == 2
for r, path in zip(rows, sys.argv[2:]):
    j = json.load(open(path))
    ok = ok and r["status"] == "ok"
    for col, want in (("aw", j["comfort"]["aw"]), ("vdv", j["comfort"]["vdv"]),
                      ("max_working_space", j["suspensions"][0]["working_space"]),
                      ("max_load_ratio", j["tyres"][0]["rms_ratio"])):
        ok = ok and abs(float(r[col]) - want) <= 1e-10 * abs(want)
sys.exit(0 if ok else 1)
PY
then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: sweep ride rows against jounce ride"; fi
expect 2 "ride: no road" -- "$J" sweep --job ride --model quarter-car-pwl --t-end 1 \
  --sweep set.damper.c1_rebound=1000,2000 --out "$tmp/nr.csv"
expect 2 "--road bump" -- "$J" sweep --job ride --model quarter-car-pwl --t-end 1 --speed 2 \
  --road bump:height=1 --sweep set.damper.c1_rebound=1000,2000 --out "$tmp/nr.csv"
expect 2 "unknown key 'velocity'" -- "$J" sweep --job ride --model quarter-car-pwl --t-end 1 \
  --road "$B" --sweep velocity=1,2 --out "$tmp/nr.csv"
[ -e "$tmp/nr.csv" ] && { fail=$((fail + 1)); echo "FAIL: a bad sweep wrote --out"; }
"$J" sweep --job simulate --model quarter-car-pwl --road "$B" --speed 10kmh --t-end 3 \
  --sweep set.damper.c1_rebound=3000 --out "$tmp/ss.csv" --quiet &&
  n=$("$J" simulate --model quarter-car-pwl --road "$B" --speed 10kmh --t-end 3 --json |
      /usr/bin/python3 -c 'import json, sys; print(json.load(sys.stdin)["events"])') &&
  [ "$(awk -F, 'NR == 2 { print $4 }' "$tmp/ss.csv")" = "$n" ] && [ "$n" -gt 0 ] &&
  pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: sweep --job simulate --road"; }
# the run's warnings: loose tolerances give one warning line, the JSON's warnings, and the
# ride job's warnings column
"$J" ride --model quarter-car-pwl --road "$B" --speed 10kmh --t-end 1 --rtol 1e-2 \
  2> "$tmp/w.err" > /dev/null && grep -c '^jounce: warning: the tolerances' "$tmp/w.err" | grep -qx 1 &&
  "$J" ride --model quarter-car-pwl --road "$B" --speed 10kmh --t-end 1 --rtol 1e-2 --json |
  /usr/bin/python3 -c 'import json, sys; sys.exit(len(json.load(sys.stdin)["warnings"]) != 1)' &&
  "$J" sweep --job ride --model quarter-car-pwl --road "$B" --speed 10kmh --t-end 1 --rtol 1e-2 \
    --sweep set.damper.c1_rebound=3000 --out "$tmp/ws.csv" --quiet 2> /dev/null &&
  [ "$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "warnings") c = i } NR == 2 { print $c }' "$tmp/ws.csv")" = 1 ] &&
  pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: ride warnings"; }
echo "ride.sh: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
