#!/bin/sh
# jounce settle: the text, JSON, CSV and figure of one analysis agree with each other (switch
# count, delta after each switch in the CSV's kind-1 rows, the start branch said in the text);
# the order warning carries the measured residual; the start rule's failures and bad inputs
# exit 2 with one line; jounce nnm --all-branches writes the whole table.
# Usage: settle.sh JOUNCE
set -u
J=$(realpath "$1")
. "$(dirname "$0")/expect.sh"
scratch
D=$dir

"$J" settle --model quarter-car-pwl --nnm 1 --amp 50mm --json --out d.csv > s.json 2> s.err ||
  die "json run: exit $?"
[ -s s.err ] && die "unexpected stderr: $(cat s.err)"
head -1 d.csv | grep -qx 't,mode,kind,delta,u,v,x2,x2_nnm,x2_dot,x2_dot_nnm' ||
  die "csv header: $(head -1 d.csv)"
# every switch of the JSON is one kind-1 row of the CSV, with the same time, branch and delta
$PY - s.json d.csv << 'EOF' || die "JSON and CSV disagree"
import csv, json, sys
j = json.load(open(sys.argv[1]))
rows = [r for r in csv.DictReader(open(sys.argv[2])) if r["kind"] == "1"]
sw = j["switches"]
assert j["amp"] == 0.05 and j["initial_branch"] == 1 and j["consistent_branches"] == [1], j
assert len(sw) == len(rows) == j["summary"]["n_switches"] == 10, (len(sw), len(rows))
for s, r in zip(sw, rows):
    assert abs(float(r["t"]) - s["t"]) < 1e-12 and int(r["mode"]) == s["to"], (s, r)
    assert abs(float(r["delta"]) - s["delta_after"]) <= 1e-9 * s["delta_after"], (s, r)
taus = [s["tau"] for s in sw]
assert taus[0::2] == [None] * 5 and all(0.3 < t < 0.33 for t in taus[1::2]), taus
assert j["series_check"]["reliable"] and "warning" not in j["series_check"]
EOF
"$J" settle --model quarter-car-pwl --nnm 1 --amp 0.05 > s.txt || die "text run"
grep -q "self-consistent branches: 1; starting in branch 1 (the lowest" s.txt || die "start: $(sed -n 2p s.txt)"
grep -q "^10 switches; first tau null; 5 settled" s.txt || die "summary: $(grep switches s.txt)"

# the figure: image, script and data beside it, no temporaries
"$J" settle --model quarter-car-pwc --nnm 1 --amp 0.02 --plot f.png > /dev/null || die "plot: exit $?"
for f in f.png f.gp f.csv; do [ -s "$f" ] || die "no $f"; done
[ "$(head -c 4 f.png | od -An -c | tr -d ' ')" = "211PNG" ] || die "f.png: not a PNG"
grep -q "set logscale y" f.gp || die "f.gp: delta not on a log scale"
[ "$(grep -c '^set arrow' f.gp)" -eq 10 ] || die "f.gp: expected the 10 switches marked"
ls ./*.tmp.* > /dev/null 2>&1 && die "temporary files left"

# the order / radius warning, with the residual, for orders 3 and 5 at 0.05 m; order 7 there
# has no self-consistent start, and says why
for k in 3 5; do
  "$J" settle --model quarter-car-pwc --nnm 1 --amp 0.05 --order $k > w.txt 2> w.err || die "order $k: exit $?"
  grep -q "warning: the NNM series of order $k is unreliable at this amplitude: branch 0: invariance residual" w.err ||
    die "order $k: $(cat w.err)"
  grep -q "?" w.txt || die "order $k: taus not marked"
done
"$J" settle --model quarter-car-pwc --nnm 1 --amp 0.05 --order 7 > /dev/null 2> e.err; rc=$?
[ $rc -eq 2 ] && grep -q "no branch is self-consistent.*unreliable at this amplitude" e.err ||
  die "order 7: exit $rc, $(cat e.err)"
"$J" settle --model quarter-car-pwc --nnm 1 --amp 0.02 --order 7 > /dev/null 2> ok.err || die "0.02"
[ -s ok.err ] && die "0.02 m, order 7 warned: $(cat ok.err)"

# the full car: five self-consistent starts, the lowest taken; --branch chooses, and must be one
"$J" settle --model full-car-pwl --nnm 1 --amp 0.05 --t-end 0.5 2> /dev/null | grep -q "branches: 3, 5, 10, 12, 15; starting in branch 3" ||
  die "full car start"
"$J" settle --model full-car-pwl --nnm 1 --amp 0.05 --t-end 0.5 --branch 4 > /dev/null 2> b.err; rc=$?
[ $rc -eq 2 ] && grep -q "branch 4 is not self-consistent .*self-consistent: 3, 5, 10, 12, 15" b.err ||
  die "--branch 4: exit $rc, $(cat b.err)"

# the table
"$J" nnm --model full-car-pwl --nnm 1 --all-branches --json t.json > /dev/null || die "table"
$PY -c 'import json,sys; d=json.load(open("t.json")); assert d["n_branches"] == 16 and sorted(e["branch"] for e in d["nnms"]) == list(range(16)) and all(e["master"] == "z" and e["nnm"] == 1 for e in d["nnms"])' ||
  die "table contents"
# --branches: those branches only, in the order given, each entry the whole table's
"$J" nnm --model full-car-pwl --nnm 1 --all-branches --branches 0xb,0,3 --json t3.json > /dev/null ||
  die "table --branches"
$PY -c 'import json; d=json.load(open("t.json")); e=json.load(open("t3.json"))
by = {x["branch"]: x for x in d["nnms"]}
assert [x["branch"] for x in e["nnms"]] == [11, 0, 3] and all(x == by[x["branch"]] for x in e["nnms"])' ||
  die "table --branches contents"
for a in "--branches 0,16|--branches 0,16: item 2: branch 16: out of range" "--branches 0,,1|--branches 0,,1: an empty item" \
         "--branches 0x|--branches 0x: item 1: --branch 0x: not a branch"; do
  # shellcheck disable=SC2086
  "$J" nnm --model full-car-pwl --nnm 1 --all-branches ${a%%|*} --json t4.json > /dev/null 2> t.err; rc=$?
  [ $rc -eq 2 ] && [ "$(wc -l < t.err)" -eq 1 ] && grep -q -- "${a#*|}" t.err || die "${a%%|*}: exit $rc, $(cat t.err)"
done
"$J" nnm --model full-car-pwl --nnm 1 --branches 1 --json t4.json > /dev/null 2> t.err; rc=$?
[ $rc -eq 2 ] && grep -q -- "--branches lists the branches of --all-branches" t.err || die "--branches alone: exit $rc"
"$J" nnm --model full-car-pwl --all-branches > /dev/null 2> t.err; rc=$?
[ $rc -eq 2 ] && grep -q "all-branches writes the table with --json" t.err || die "table without --json: exit $rc"

# bad input: one line, exit 2
bad() {
  "$J" settle "$@" > /dev/null 2> x.err; rc=$?
  [ $rc -eq 2 ] || die "settle $*: exit $rc"
  [ "$(wc -l < x.err)" -eq 1 ] || die "settle $*: $(cat x.err)"
}
bad --model quarter-car-pwl --amp 0.05
bad --model quarter-car-pwl --nnm 1
bad --model quarter-car-pwl --nnm 1 --amp 0
bad --model quarter-car-pwl --nnm 0 --amp 0.05
bad --model quarter-car-pwl --nnm 3 --amp 0.05
bad --model quarter-car-pwl --nnm 1 --amp 0.05 --tol 0
bad --model quarter-car-pwl --nnm 1 --amp 0.05 --order 41
bad --model quarter-car-pwl --nnm 1 --amp 0.05 --plot f.jpg
bad --model quarter-car-pwl --nnm 1 --amp 0.05 --master x9
bad --model quarter-car-pwl --nnm 1 --amp 0.05 --plot g.png --show x1
bad --model quarter-car-pwl --nnm 1 --amp 0.05 --sweep amp=0.01:0.02:2
bad --model nonesuch --nnm 1 --amp 0.05
[ -e g.png ] && die "a failed run left its figure"
echo "settle.sh: all passed"
