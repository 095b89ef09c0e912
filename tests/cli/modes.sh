#!/usr/bin/env bash
# The mode-analysis commands end to end: modes, nnm, rom and skeleton give what their help
# says (the JSON parses and has the design-notes keys, the check improves on the linear mode,
# the files appear), and bad input gives exit status 2 with one error line.
# Usage: modes.sh PATH/TO/jounce
set -u
J=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
. "$(dirname "$0")/expect.sh"

try "$J" modes --model full-car --json > "$dir/m.json"
try python3 -c "import json,sys; d=json.load(open('$dir/m.json')); assert len(d['modes'])==7; \
assert any(p['kind']=='near-degenerate' for p in d['pairs'])"
try "$J" modes --model quarter-car-pwl --damped --branch 1 > "$dir/m.txt"
try grep -q "damping\|zeta" "$dir/m.txt"
try "$J" nnm --model quarter-car-pwc --nnm 1 --branch 1 --order 5 --json "$dir/n.json" > /dev/null
try python3 -c "import json; d=json.load(open('$dir/n.json')); \
assert [k for k in d][:8]==['model','branch','nnm','master','order','frequency_hz','slaves','omega']; \
s=d['slaves'][0]; assert s['name']=='x2' and d['master']=='x1'; \
assert all(len(t)==3 and t[0]+t[1]<=5 for t in s['X']+s['Y'])"
try "$J" nnm --model full-car --nnm 1 --order 9 --check 0.05 > "$dir/c.txt"
try python3 -c "import re; t=open('$dir/c.txt').read(); \
m=re.search(r'residual ([0-9.e+]+) times smaller, drift ([0-9.e+]+) times smaller', t); \
assert m and float(m.group(1))>100 and float(m.group(2))>100, t"
try "$J" nnm --model full-car --nnm 6 --pair 7 --order 3 > /dev/null
try "$J" rom --model quarter-car-pwc --nnm 1 --amp 0.02 --t-end 1 --out "$dir/r.csv" > /dev/null # 0.05: no self-consistent start
try test -s "$dir/r.csv"
try "$J" skeleton --model quarter-car-pwc --nnm 1 --amp-max 0.05 --points 20 --out "$dir/s.csv" > /dev/null
try test "$(grep -c '^shooting,' "$dir/s.csv")" -ge 20
if command -v gnuplot > /dev/null; then
  try "$J" modes --model full-car --plot "$dir/m.svg" > /dev/null
  try test -s "$dir/m.svg"
  try "$J" nnm --model full-car --nnm 1 --order 5 --surface "$dir/f.csv" --plot "$dir/f.png" > /dev/null
  try test -s "$dir/f.png" -a -s "$dir/f.traj.csv" -a -s "$dir/f.gp"
fi

refused "NNM 9: out of range" "$J" nnm --model quarter-car-pwl --nnm 9
refused "branch 4: out of range" "$J" nnm --model quarter-car-pwl --nnm 1 --branch 4
refused "--order 41" "$J" nnm --model quarter-car-pwl --nnm 1 --order 41
refused "--master q: no such coordinate" "$J" nnm --model quarter-car-pwl --nnm 1 --master q
refused "needs --surface" "$J" nnm --model quarter-car-pwl --nnm 1 --plot x.svg
refused "--branch needs --damped" "$J" modes --model quarter-car-pwl --branch 1
refused "--method bogus" "$J" skeleton --model full-car --nnm 1 --amp-max 0.1 --method bogus
refused "required" "$J" rom --model full-car --nnm 1
refused "unknown image format" "$J" modes --model full-car --plot "$dir/m.txt"

echo "modes.sh: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
