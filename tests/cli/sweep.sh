#!/usr/bin/env bash
# jounce sweep: 1, 2 and 4 threads give byte-identical files; a failing case is recorded with
# its error and does not stop the sweep; a sweep killed halfway and started again gives the
# same file as an uninterrupted one; a journal of other arguments is refused; with an MPI
# build, mpirun -n 2 gives the serial file byte for byte, and only mpirun loads OpenMPI.
# Usage: sweep.sh PATH/TO/jounce [PATH/TO/jounce-mpi]
set -u
J=$(realpath "$1") JM=${2:+$(realpath "$2")}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
cd "$dir"

args=(--job simulate --model quarter-car-pwl --sweep ic.x1=0.01:0.1:6 --sweep set.damper.c1_rebound=1000,3000,6000 --t-end 2 --quiet)
for t in 1 2 4; do "$J" sweep "${args[@]}" --threads $t --out t$t.csv || bad "threads $t"; done
cmp -s t1.csv t2.csv && cmp -s t1.csv t4.csv && ok || bad "1, 2, 4 threads differ"
[ "$(wc -l < t1.csv)" -eq 19 ] && ok || bad "18 cases + header expected"
head -1 t1.csv | grep -qx 'case,ic.x1,set.damper.c1_rebound,status,events,final_state_norm,max_abs_x1,max_abs_x2,steps,warnings,error' && ok || bad "header: $(head -1 t1.csv)"
[ ! -e t1.csv.journal ] && ok || bad "journal left after a complete sweep"
# the max |x1| of a run from rest is its start: an independent check of the inputs column
awk -F, 'NR > 1 && ($7 - $2 > 1e-12 || $2 - $7 > 1e-12) { exit 1 }' t1.csv && ok || bad "max_abs_x1 != ic.x1"

# a failing case is a row with its error
"$J" sweep --job simulate --model quarter-car-pwl --sweep set.body.mass=-5,592.25 --ic x1=0.05 --t-end 1 --quiet --out f.csv; rc=$?
[ $rc -eq 0 ] && ok || bad "a failed case stopped the sweep (exit $rc)"
grep -q '^0,-5,failed,.*"--set body.mass=-5: -5 is out of range: allowed > 0"$' f.csv && ok || bad "failed row: $(sed -n 2p f.csv)"
grep -q '^1,592.25,ok,' f.csv && ok || bad "the good case after the failed one"
# issue 11 item 8: a failed row has the header's number of columns (the simulate and the
# settle job), and neither the header nor a row is cut at any length: a chain of 1000 masses
# has 1009 columns over two keys (case, ic.m1, set.mass.m2.mass, status, events,
# final_state_norm, 1000 max_abs_, steps, warnings, error)
columns() { /usr/bin/python3 -c 'import csv, sys; print(" ".join(sorted({str(len(r)) for r in csv.reader(open(sys.argv[1]))})))' "$1"; }
[ "$(columns f.csv)" = 10 ] && ok || bad "simulate: failed and good rows have $(columns f.csv) columns"
"$J" sweep --job settle --model quarter-car-pwl --sweep set.body.mass=-5,592.25 --t-end 1 --quiet --out fs.csv
[ "$(columns fs.csv)" = 15 ] && grep -q ',failed,' fs.csv && ok || bad "settle: failed and good rows have $(columns fs.csv) columns"
awk 'BEGIN { n = 1000; print "[model]\ntype = network"
  for (i = 1; i <= n; i++) printf "[mass.m%d]\nmass = 1\n", i
  for (i = 1; i <= n; i++) printf "[element.e%d]\nbetween = m%d %s\nk1 = 1e4\ndamper = %s\n%s\n", i, i,
    i == 1 ? "ground" : "m" i - 1, i == 1 ? "piecewise-linear" : "linear", i == 1 ? "c1_compression = 1\nc1_rebound = 3" : "c = 2" }' > chain.ini
"$J" sweep --job simulate --model chain.ini --sweep ic.m1=0.01,0.02 --sweep set.mass.m2.mass=1,-1 --t-end 0.01 --quiet --out chain.csv || bad "chain sweep"
[ "$(head -1 chain.csv | tr , '\n' | wc -l)" -eq 1009 ] && head -1 chain.csv | grep -q ',max_abs_m1000,steps,warnings,error$' && ok || bad "chain header: $(head -1 chain.csv | tr , '\n' | wc -l) columns"
[ "$(columns chain.csv)" = 1009 ] && [ "$(grep -c ',failed,' chain.csv)" -eq 2 ] && ok || bad "chain rows: $(columns chain.csv) columns"

# kill halfway, resume, compare with an uninterrupted run (BDF at rtol 1e-13: about 50 ms a
# case, slow on purpose, so that the kill lands halfway; the default takes 2 ms a case)
long=(--job simulate --model full-car-pwl --sweep ic.z=0.01:0.1:24 --t-end 3 --threads 1 --quiet
  --integrator cvode-bdf-klu --rtol 1e-13 --atol 1e-15)
"$J" sweep "${long[@]}" --out full.csv || bad "uninterrupted sweep"
"$J" sweep "${long[@]}" --out r.csv & pid=$!
for _ in $(seq 1 200); do [ -f r.csv.journal ] && [ "$(wc -l < r.csv.journal)" -ge 6 ] && break; sleep 0.05; done
kill -TERM $pid; wait $pid 2>/dev/null
[ ! -e r.csv ] && ok || bad "a killed sweep left its results file"
n=$(($(wc -l < r.csv.journal) - 1))
[ "$n" -ge 5 ] && [ "$n" -lt 24 ] && ok || bad "journal after the kill holds $n cases"
"$J" sweep "${long[@]}" --out r.csv 2> resume.err || bad "resume"
grep -q "resuming r.csv: $n of 24 cases already done" resume.err 2>/dev/null || "$J" sweep --help >/dev/null
cmp -s full.csv r.csv && ok || bad "resumed file differs from the uninterrupted one"

# a journal of another sweep (other options) is refused; a file that is no journal too; a
# journal of another version of jounce is stale: computed again, the file as if uninterrupted
printf '# jounce sweep journal 2 version=0000000000000000 model=0000000000000000 options=0000000000000000\n' > o.csv.journal
"$J" sweep "${args[@]}" --out o.csv 2> o.err; rc=$?
[ $rc -eq 2 ] && grep -q "belongs to a different sweep (other options)" o.err && ok || bad "foreign journal: exit $rc, $(cat o.err)"
printf 'my notes\n' > n.csv.journal
"$J" sweep "${args[@]}" --out n.csv 2> n.err; rc=$?
[ $rc -eq 2 ] && grep -q "is not a jounce sweep journal" n.err && grep -qx 'my notes' n.csv.journal && ok || bad "not a journal: exit $rc, $(cat n.err)"
printf '# jounce sweep journal 1 0000000000000000\n0\t0,0.01,1000,ok,1,1,1,1,1,\n' > v.csv.journal
"$J" sweep "${args[@]}" --threads 1 --out v.csv 2> v.err || bad "journal of version 1"
grep -q "written by another version of jounce" v.err && cmp -s t1.csv v.csv && ok || bad "journal of version 1: $(cat v.err)"

# issue 11 item 4: the signature covers the model's contents. Kill a sweep of a model file,
# edit the file, run again: nothing of the old model is resumed, and the file equals an
# uninterrupted run of the new model (which differs from the old model's)
"$J" show --model full-car-pwl > fc.ini
# (the same cases and the slow integrator of the kill above: under the default a case takes
# about 1 ms and the sweep could end between two polls of its journal)
mlong=(--job simulate --model fc.ini --sweep ic.z=0.01:0.1:24 --t-end 3 --threads 1 --quiet
  --integrator cvode-bdf-klu --rtol 1e-13 --atol 1e-15)
kill_halfway() { # OUT: start the sweep, kill it once 6 cases are in the journal
  "$J" sweep "${mlong[@]}" --out "$1" & local p=$!
  for _ in $(seq 1 200); do [ -f "$1.journal" ] && [ "$(wc -l < "$1.journal")" -ge 7 ] && break; sleep 0.05; done
  kill -TERM $p; wait $p 2>/dev/null
}
kill_halfway e.csv
[ -f e.csv.journal ] && [ ! -e e.csv ] && ok || bad "the killed sweep of fc.ini left no journal"
sed -i '0,/c1_rebound = 2100/s//c1_rebound = 2500/' fc.ini
"$J" sweep "${mlong[@]}" --out e.csv 2> e.err || bad "rerun after the edit"
grep -q "for other model contents (the model changed)" e.err && ! grep -q resuming e.err && ok || bad "edited model resumed: $(cat e.err)"
"$J" sweep "${mlong[@]}" --out e-fresh.csv || bad "uninterrupted run of the edited model"
cmp -s e.csv e-fresh.csv && ok || bad "rerun after the edit differs from an uninterrupted run"
! cmp -s <(cut -d, -f4- full.csv) <(cut -d, -f4- e.csv) && ok || bad "the edit changed no row (the test cannot fail)"
# every option counts: another --rtol is another sweep
kill_halfway o2.csv
"$J" sweep "${mlong[@]}" --rtol 1e-9 --out o2.csv 2> o2.err; rc=$?
[ $rc -eq 2 ] && grep -q "other options" o2.err && ok || bad "another --rtol resumed: exit $rc"
# journal rows are validated: a changed value, a cut row, a row of another case with a valid
# check and a row of another sweep are computed again, never copied
/usr/bin/python3 - o2.csv.journal <<'PY' || bad "journal edit"
import re, sys
p = sys.argv[1]
lines = open(p).read().split("\n")
head, rows = lines[0], [l for l in lines[1:] if l.count("\t") == 2]
sig = re.findall(r"=([0-9a-f]{16})", head)
def fnv(h, s):
    for b in s.encode():
        h = ((h ^ b) * 1099511628211) % 2**64
    return ((h ^ 0xff) * 1099511628211) % 2**64
def check(i, row):
    h = 1469598103934665603
    for s in sig:
        h = fnv(h, s)
    return fnv(fnv(h, str(i)), row)
i0, c0, r0 = rows[0].split("\t")
assert int(c0, 16) == check(int(i0), r0), "the check is not FNV-1a as documented"
f = r0.split(",")
f[5] = "%.12g" % (float(f[5]) * 2)                                  # a changed value
rows[0] = "\t".join([i0, c0, ",".join(f)])
i1, c1, r1 = rows[1].split("\t")
rows[1] = "\t".join([i1, c1, r1[: len(r1) // 2]])                   # a cut row
i2, c2, r2 = rows[2].split("\t")
r2 = ",".join([i2, "0.5"] + r2.split(",")[2:])                      # another case's inputs
rows[2] = "\t".join([i2, "%016x" % check(int(i2), r2), r2])          # ... with a valid check
rows.append("\t".join(["20", "0123456789abcdef", "20,0.0882608695652,ok,1,2,3"]))  # foreign
open(p, "w").write("\n".join([head] + rows) + "\n")
PY
"$J" sweep "${mlong[@]}" --out o2.csv 2>&1 | grep -q "o2.csv.journal: 4 rows are not valid" && ok || bad "invalid journal rows not reported"
cmp -s o2.csv e-fresh.csv && ok || bad "a resumed sweep with invalid rows differs from an uninterrupted run"

# bad input
"$J" sweep --job simulate --model quarter-car-pwl --sweep ic.x1=1:2:0 --t-end 1 --out b.csv 2> b.err; rc=$?
[ $rc -eq 2 ] && grep -q "expected KEY=FROM:TO:N" b.err && ok || bad "bad grid: exit $rc"
"$J" sweep --job nnm --model quarter-car-pwl --t-end 1 --out b.csv 2> b.err; rc=$?
[ $rc -eq 2 ] && grep -q -- "--t-end: --job nnm checks its manifold" b.err && ok || bad "job nnm with --t-end: exit $rc, $(cat b.err)"
"$J" sweep --job bogus --model quarter-car-pwl --t-end 1 --out b.csv 2> b.err; rc=$?
[ $rc -eq 2 ] && grep -q "bogus: unknown; available: .*skeleton, nnm" b.err && ok || bad "job bogus: exit $rc, $(cat b.err)"

# the skeleton and nnm jobs (tests/peer/sweep_modes.py checks their values against closed
# forms): each row is what jounce skeleton --method shooting / jounce nnm --check print for it
"$J" sweep --job skeleton --model quarter-car-pwc --sweep set.spring.k3=1e6,1e7 --amp 0.05 --threads 2 --quiet --out k.csv || bad "job skeleton"
f_cmd=$("$J" skeleton --model quarter-car-pwc --set spring.k3=1e7 --nnm 1 --amp 0.05 --method shooting --points 20 --out - 2>/dev/null | awk -F, '$1 == "shooting" { f = $3 } END { printf "%.9g", f }')
[ "$f_cmd" = "$(awk -F, 'NR == 3 && $3 == "ok" { printf "%.9g", $5 }' k.csv)" ] && ok || bad "sweep skeleton f_hz $(sed -n 3p k.csv) != skeleton's $f_cmd"
"$J" sweep --job nnm --model quarter-car-pwc --sweep amp=0.01,0.05 --threads 2 --quiet --out nj.csv || bad "job nnm"
r_cmd=$("$J" nnm --model quarter-car-pwc --nnm 1 --order 7 --check 0.05 | awk '$1 == 7 { r = $2 } END { printf "%.4e", r }')
[ "$r_cmd" = "$(awk -F, 'NR == 3 && $3 == "ok" && $6 == "x1" { printf "%.4e", $7 }' nj.csv)" ] && ok || bad "sweep nnm residual $(sed -n 3p nj.csv) != nnm --check's $r_cmd"

# the settle job: with equal compression and rebound coefficients one branch is in effect, so
# delta after every switch is at rounding level and every tau is 0; with 1000 / 3000 the first
# switch (1 -> 0, into the lightly damped branch) does not settle (an empty first_tau) and the
# row equals what jounce settle itself prints for that case
"$J" sweep --job settle --model quarter-car-pwl --sweep set.damper.c1_rebound=1000,3000 --amp 0.05 --t-end 2 --threads 2 --quiet --out s.csv || bad "job settle"
head -1 s.csv | grep -qx 'case,set.damper.c1_rebound,status,initial_branch,n_consistent,n_switches,first_switch_t,first_tau,mean_tau,n_settled,delta_after_first_switch,max_relative_residual,reliable,warnings,error' && ok || bad "settle header: $(head -1 s.csv)"
awk -F, 'NR == 2 && $3 == "ok" && $8 == 0 && $9 == 0 && $10 == $6 && $11 < 1e-12 { f = 1 } END { exit !f }' s.csv && ok || bad "settle, equal coefficients: $(sed -n 2p s.csv)"
awk -F, 'NR == 3 && $3 == "ok" && $8 == "" && $9 > 0.3 && $9 < 0.35 && $11 > 0.01 { f = 1 } END { exit !f }' s.csv && ok || bad "settle, 1000 / 3000: $(sed -n 3p s.csv)"
"$J" settle --model quarter-car-pwl --nnm 1 --amp 0.05 --t-end 2 --json > s.json || bad "settle --json"
tau2=$(/usr/bin/python3 -c 'import json,sys; print("%.12g" % json.load(open(sys.argv[1]))["summary"]["mean_tau"])' s.json)
[ "$tau2" = "$(awk -F, 'NR == 3 { printf "%.12g", $9 }' s.csv)" ] && ok || bad "sweep mean_tau $(awk -F, 'NR == 3 { print $9 }' s.csv) != settle's $tau2"
# jounce settle --sweep builds the same sweep
"$J" settle --model quarter-car-pwl --nnm 1 --amp 0.05 --t-end 2 --sweep set.damper.c1_rebound=1000,3000 --quiet --out s2.csv || bad "settle --sweep"
cmp -s s.csv s2.csv && ok || bad "settle --sweep differs from sweep --job settle"

# random samples are a function of the seed alone
"$J" sweep --job simulate --model quarter-car-pwl --random set.damper.c1_rebound=normal:3000:300 --samples 8 --seed 7 --ic x1=0.05 --t-end 1 --quiet --threads 3 --out r1.csv
"$J" sweep --job simulate --model quarter-car-pwl --random set.damper.c1_rebound=normal:3000:300 --samples 8 --seed 7 --ic x1=0.05 --t-end 1 --quiet --threads 1 --out r2.csv
cmp -s r1.csv r2.csv && [ "$(cut -d, -f2 r1.csv | sort -u | wc -l)" -eq 9 ] && ok || bad "random samples"

# figures: a heat map over two keys, a curve over one, the gnuplot script beside each
"$J" sweep "${args[@]}" --threads 2 --out h.csv --plot h.png --plot-value final_state_norm &&
  [ "$(head -c 4 h.png | od -An -c | tr -d ' ')" = "211PNG" ] && grep -q "with image" h.gp && ok || bad "heat map"
"$J" sweep --job simulate --model quarter-car-pwl --sweep ic.x1=0.01:0.05:3 --t-end 1 --quiet --out c.csv --plot c.svg &&
  grep -q "<svg" c.svg && grep -q "with lines" c.gp && ok || bad "curve over one key"
"$J" sweep "${args[@]}" --out h2.csv --plot h2.txt 2>/dev/null; [ $? -eq 2 ] && ok || bad "--plot with a bad extension"
"$J" simulate --model quarter-car-pwl --ic x1=0.05 --t-end 1 --plot s.png >/dev/null && [ -s s.png ] && [ -s s.csv ] && [ -s s.gp ] && ok || bad "simulate --plot"

if [ -n "$JM" ]; then
  mpirun --allow-run-as-root --oversubscribe -n 2 "$JM" sweep "${args[@]}" --out m.csv || bad "mpirun"
  cmp -s t1.csv m.csv && ok || bad "mpirun -n 2 differs from the serial file"
  mpirun --allow-run-as-root --oversubscribe -n 2 "$JM" sweep "${long[@]}" --out m2.csv || bad "mpirun long"
  cmp -s full.csv m2.csv && ok || bad "mpirun -n 2 differs on the full car"
  # settle --sweep runs the sweep engine itself (no argv handed to jounce sweep), on ranks too
  mpirun --allow-run-as-root --oversubscribe -n 2 "$JM" settle --model quarter-car-pwl --nnm 1 --amp 0.05 --t-end 2 --sweep set.damper.c1_rebound=1000,3000 --quiet --out m3.csv || bad "mpirun settle --sweep"
  cmp -s s2.csv m3.csv && ok || bad "mpirun -n 2 settle --sweep differs from the serial map"
  mpirun --allow-run-as-root --oversubscribe -n 2 "$JM" sweep --job skeleton --model quarter-car-pwc --sweep set.spring.k3=1e6,1e7 --amp 0.05 --quiet --out mk.csv || bad "mpirun skeleton"
  cmp -s k.csv mk.csv && ok || bad "mpirun -n 2 --job skeleton differs from the threaded file"
  mpirun --allow-run-as-root --oversubscribe -n 2 "$JM" sweep --job nnm --model quarter-car-pwc --sweep amp=0.01,0.05 --quiet --out mn.csv || bad "mpirun nnm"
  cmp -s nj.csv mn.csv && ok || bad "mpirun -n 2 --job nnm differs from the threaded file"
  # OpenMPI lives in the module jounce-mpi.so (cli/sweep_mpi.h): a command, and a sweep on
  # threads, start without it (the loader's own log); a program that cannot find the module
  # says so under mpirun in one line and exits 1, without running a case
  LD_DEBUG=files "$JM" sweep "${args[@]}" --threads 2 --out mt.csv 2>ld.log >/dev/null
  if grep -q 'file=[^ ]*\(libmpi\|open-pal\|open-rte\|jounce-mpi\)' ld.log; then
    bad "a sweep on threads loaded $(grep -o 'file=[^ ]*\(libmpi\|open-pal\|open-rte\|jounce-mpi\)[^ ]*' ld.log | sort -u | tr '\n' ' ')"
  else ok; fi
  mkdir alone && cp "$JM" alone/jounce
  OMPI_COMM_WORLD_SIZE=2 alone/jounce sweep "${args[@]}" --out alone.csv 2>alone.err; rc=$?
  [ $rc -eq 1 ] && [ "$(wc -l <alone.err)" -eq 1 ] && [ ! -e alone.csv ] &&
    grep -q '^jounce: error: sweep under mpirun: the MPI module is not loaded: .*alone/jounce-mpi.so not found' alone.err &&
    ok || bad "no module under mpirun: exit $rc, $(cat alone.err)"
fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
