#!/usr/bin/env bash
# `jounce nnm --method parametrisation` end to end: the JSON parses, has the "method" key and
# W, R and the degrees, and its W evaluated at z reproduces what the summary says (u = Re z at
# degree 1, R's linear term lambda); the check improves on the linear mode more than 100
# times at 0.05 m on the full car; the graph method's JSON is unchanged (no "method" key); bad
# input gives exit status 2 with one error line.
# Usage: nnm_param.sh PATH/TO/jounce
set -u
J=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
. "$(dirname "$0")/expect.sh"

try "$J" nnm --model full-car --nnm 1 --method parametrisation --order 7 --json "$dir/p.json" \
  > "$dir/p.txt"
try python3 -c "import json; d=json.load(open('$dir/p.json')); \
assert d['method']=='parametrisation' and d['style']=='normal-form' and d['master']=='z'; \
assert [w['name'] for w in d['W']]==['z','alpha','beta','x1','x2','x3','x4']; \
z=d['W'][0]; lin=[t for t in z['X'] if t[0]+t[1]==1]; \
assert len(lin)==2 and all(abs(t[2]-0.5)<1e-15 and abs(t[3])<1e-15 for t in lin), lin; \
r=[t for t in d['R'] if t[:2]==[1,0]][0]; assert abs(r[2]-d['lambda_re'])<1e-9 and abs(r[3]-d['lambda_im'])<1e-9; \
assert all(t[0]==t[1]+1 for t in d['R']); \
assert len(d['degrees'])==6 and all(t[0]+t[1]<=7 for w in d['W'] for t in w['X']+w['Y'])"
try grep -q "backbone of the normal form" "$dir/p.txt"
try "$J" nnm --model full-car --nnm 1 --method parametrisation --style graph --order 3 --json - \
  > "$dir/g.json" 2> /dev/null
try python3 -c "import json; d=json.load(open('$dir/g.json')); assert d['style']=='graph'; \
assert any(t[0]!=t[1]+1 for t in d['R'])"
try "$J" nnm --model full-car --nnm 1 --order 3 --json "$dir/s.json" > /dev/null
try python3 -c "import json; d=json.load(open('$dir/s.json')); assert 'method' not in d and 'slaves' in d"
try "$J" nnm --model full-car --nnm 1 --method parametrisation --order 9 --check 0.05 > "$dir/c.txt"
try python3 -c "import re; t=open('$dir/c.txt').read(); \
m=re.search(r'residual ([0-9.e+]+) times smaller, drift ([0-9.e+]+) times smaller', t); \
assert m and float(m.group(1))>100 and float(m.group(2))>100, t"

refused "--method bogus: allowed graph, parametrisation" "$J" nnm --model full-car --nnm 1 --method bogus
refused "--style needs --method parametrisation" "$J" nnm --model full-car --nnm 1 --style graph
refused "--style fancy: allowed normal-form, graph" "$J" nnm --model full-car --nnm 1 \
  --method parametrisation --style fancy
refused "takes no --pair" "$J" nnm --model full-car --nnm 6 --pair 7 --method parametrisation
refused "NNM 9: out of range" "$J" nnm --model quarter-car-pwl --nnm 9 --method parametrisation
refused "master" "$J" nnm --model full-car --nnm 1 --master beta --method parametrisation

echo "nnm_param.sh: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
