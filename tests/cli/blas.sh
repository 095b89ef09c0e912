#!/usr/bin/env bash
# LAPACK and the BLAS from the command line (issues 11 item 14 and 13 item 5): simulate never
# loads them, nor (JOUNCE_STATIC_DEPS=1) the shared SUNDIALS, KLU, inih and libgomp (the
# dynamic loader's own log, LD_DEBUG=files, names every library it opens); the analyses do;
# under `ulimit -v 80000` simulate runs and every command that needs LAPACK fails with one
# clean error (status 1) instead of hanging in OpenBLAS's mmap loop. The timeout only turns a
# hang into a failure; nothing here measures speed.
# Usage: blas.sh PATH/TO/jounce
set -u
J=$(realpath "$1")
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

LD_DEBUG=files "$J" simulate --model full-car-pwl --ic z=0.1 --t-end 1 --out "$dir/s.csv" >/dev/null 2>"$dir/ld.log"
if grep -q 'lapack\|blas' "$dir/ld.log"; then bad "simulate loaded $(grep -o 'file=[^ ]*\(lapack\|blas\)[^ ]*' "$dir/ld.log" | head -1)"; else ok; fi
# start-up (issue 13 item 5), from the log of the simulate above: never OpenMPI (an MPI
# build keeps it in jounce-mpi.so); with the static archives linked in, no SUNDIALS, KLU and
# its SuiteSparse parts, inih, nor libgomp where it is linked static (not in an MPI build)
never='mpi\|open-pal\|open-rte\|hwloc'
[ "${JOUNCE_STATIC_DEPS:-0}" = 1 ] && never="$never\\|sundials\\|klu\\|amd\\|colamd\\|btf\\|suitesparse\\|inih"
[ "${JOUNCE_STATIC_GOMP:-0}" = 1 ] && never="$never\\|gomp"
shared=$(grep -o "file=[^ ]*\\($never\\)[^ ]*" "$dir/ld.log" | sort -u)
if [ -z "$shared" ]; then ok; else bad "simulate loaded" $shared; fi
LD_DEBUG=files "$J" modes --model full-car-pwl >/dev/null 2>"$dir/ld.log"
if grep -q 'file=liblapacke.so.3' "$dir/ld.log"; then ok; else bad "modes did not load liblapacke"; fi

# An address-sanitized build cannot run under `ulimit -v` at all: ASan reserves terabytes of
# shadow address space at start-up and aborts. Its suite says so here and stops; the plain
# build's run of this test covers the limit.
if [ "${JOUNCE_ASAN:-0}" = 1 ]; then
  echo "not run under ASan: the ulimit -v cases (ASan's shadow memory needs the address space)"
  echo "$pass passed, $fail failed"
  [ "$fail" -eq 0 ]
  exit
fi
# the issue's command, and other members of the class (another model, a sweep of simulations)
limited() { (ulimit -v 80000; timeout 60 "$@"); }
for args in "simulate --model full-car-pwl --ic z=0.1 --t-end 1" \
  "simulate --model quarter-car-pwc --ic x1=0.05 --t-end 2 --integrator cvode-bdf-klu" \
  "sweep --job simulate --model quarter-car-pwl --sweep ic.x1=0.01:0.05:3 --t-end 0.5 --quiet"; do
  # shellcheck disable=SC2086
  limited "$J" $args --out "$dir/u.csv" >/dev/null 2>"$dir/err"
  rc=$?
  if [ "$rc" -eq 0 ]; then ok; else bad "under ulimit -v 80000: jounce $args -> $rc: $(cat "$dir/err")"; fi
done
for args in "modes --model full-car-pwl" "nnm --model full-car-pwl --nnm 1" \
  "settle --model quarter-car-pwl --nnm 1 --amp 0.05" \
  "skeleton --model quarter-car-pwl --nnm 1 --amp-max 0.05 --points 3"; do
  # shellcheck disable=SC2086
  limited "$J" $args >/dev/null 2>"$dir/err"
  rc=$?
  lines=$(wc -l <"$dir/err")
  if [ "$rc" -eq 1 ] && [ "$lines" -eq 1 ] &&
    grep -q '^jounce: error: LAPACK not loaded: the address-space limit (ulimit -v) leaves [0-9]* MiB' "$dir/err"; then
    ok
  else
    bad "under ulimit -v 80000: jounce $args -> $rc, stderr: $(cat "$dir/err")"
  fi
done
# --help still answers under the limit
if limited "$J" modes --help >/dev/null 2>&1; then ok; else bad "modes --help under ulimit -v"; fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
