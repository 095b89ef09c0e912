#!/usr/bin/env bash
# The mode-analysis commands end to end: modes, nnm, rom and skeleton give what their help
# says (the JSON parses and has the design-notes keys, the check improves on the linear mode,
# the files appear), and bad input gives exit status 2 with one error line.
# Usage: modes.sh PATH/TO/jounce
set -u
J=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
pass=0 fail=0
ok() { if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $*"; fi; }
bad() { # bad PATTERN command...
  local pattern=$1; shift
  local err rc
  err=$("$@" 2>&1 >/dev/null); rc=$?
  if [ "$rc" -eq 2 ] && printf '%s' "$err" | grep -qE -- "$pattern" &&
     [ "$(printf '%s\n' "$err" | grep -c .)" -eq 1 ]; then pass=$((pass + 1))
  else fail=$((fail + 1)); echo "FAIL: $* -> $rc: $err (want 2, /$pattern/)"; fi
}

ok "$J" modes --model full-car --json > "$dir/m.json"
ok python3 -c "import json,sys; d=json.load(open('$dir/m.json')); assert len(d['modes'])==7; \
assert any(p['kind']=='near-degenerate' for p in d['pairs'])"
ok "$J" modes --model quarter-car-pwl --damped --branch 1 > "$dir/m.txt"
ok grep -q "damping\|zeta" "$dir/m.txt"
ok "$J" nnm --model quarter-car-pwc --nnm 1 --branch 1 --order 5 --json "$dir/n.json" > /dev/null
ok python3 -c "import json; d=json.load(open('$dir/n.json')); \
assert [k for k in d][:8]==['model','branch','nnm','master','order','frequency_hz','slaves','omega']; \
s=d['slaves'][0]; assert s['name']=='x2' and d['master']=='x1'; \
assert all(len(t)==3 and t[0]+t[1]<=5 for t in s['X']+s['Y'])"
ok "$J" nnm --model full-car --nnm 1 --order 9 --check 0.05 > "$dir/c.txt"
ok python3 -c "import re; t=open('$dir/c.txt').read(); \
m=re.search(r'residual ([0-9.e+]+) times smaller, drift ([0-9.e+]+) times smaller', t); \
assert m and float(m.group(1))>100 and float(m.group(2))>100, t"
ok "$J" nnm --model full-car --nnm 6 --pair 7 --order 3 > /dev/null
ok "$J" rom --model quarter-car-pwc --nnm 1 --amp 0.02 --t-end 1 --out "$dir/r.csv" > /dev/null # 0.05: no self-consistent start
ok test -s "$dir/r.csv"
ok "$J" skeleton --model quarter-car-pwc --nnm 1 --amp-max 0.05 --points 20 --out "$dir/s.csv" > /dev/null
ok test "$(grep -c '^shooting,' "$dir/s.csv")" -ge 20
if command -v gnuplot > /dev/null; then
  ok "$J" modes --model full-car --plot "$dir/m.svg" > /dev/null
  ok test -s "$dir/m.svg"
  ok "$J" nnm --model full-car --nnm 1 --order 5 --surface "$dir/f.csv" --plot "$dir/f.png" > /dev/null
  ok test -s "$dir/f.png" -a -s "$dir/f.traj.csv" -a -s "$dir/f.gp"
fi

bad "NNM 9: out of range" "$J" nnm --model quarter-car-pwl --nnm 9
bad "branch 4: out of range" "$J" nnm --model quarter-car-pwl --nnm 1 --branch 4
bad "--order 41" "$J" nnm --model quarter-car-pwl --nnm 1 --order 41
bad "--master q: no such coordinate" "$J" nnm --model quarter-car-pwl --nnm 1 --master q
bad "needs --surface" "$J" nnm --model quarter-car-pwl --nnm 1 --plot x.svg
bad "--branch needs --damped" "$J" modes --model quarter-car-pwl --branch 1
bad "--method bogus" "$J" skeleton --model full-car --nnm 1 --amp-max 0.1 --method bogus
bad "required" "$J" rom --model full-car --nnm 1
bad "unknown image format" "$J" modes --model full-car --plot "$dir/m.txt"

echo "modes.sh: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
