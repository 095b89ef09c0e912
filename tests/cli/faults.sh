#!/usr/bin/env bash
# Faults: a full disk, a read-only directory, a failing run over an existing file, SIGINT and
# SIGTERM mid-run. Each gives a clear error and its documented exit status, leaves a previous
# file untouched and never leaves a truncated file under the final name (docs/errors.md).
# Usage: faults.sh PATH/TO/jounce
set -u
J=$(realpath "$1")
dir=$(mktemp -d)
ro="$dir/ro"
mkdir -p "$ro"
cleanup() { mountpoint -q "$ro" && umount "$ro"; chmod -R u+w "$dir"; rm -rf "$dir"; }
trap cleanup EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
cd "$dir"
sim=("$J" simulate --model quarter-car-pwl --ic x1=0.05 --t-end 3)

# a full disk
"${sim[@]}" --out /dev/full > /dev/null 2> e; rc=$?
[ $rc -eq 1 ] && grep -qx "jounce: error: /dev/full: write failed: No space left on device" e && ok || bad "/dev/full: exit $rc, $(cat e)"
[ -c /dev/full ] && ok || bad "/dev/full is no longer a device"

# a read-only directory: a read-only mount as root, a mode-555 directory otherwise
if [ "$(id -u)" -eq 0 ]; then mount -t tmpfs -o ro,size=1m tmpfs "$ro" || chmod 555 "$ro"; else chmod 555 "$ro"; fi
"${sim[@]}" --out "$ro/t.csv" > /dev/null 2> e; rc=$?
[ $rc -eq 1 ] && grep -qE "^jounce: error: .*ro/t.csv: cannot create a file here: (Read-only file system|Permission denied)$" e && ok || bad "read-only: exit $rc, $(cat e)"

# a failing run leaves the previous file as it was, and no temporary
echo "previous" > prev.csv
"${sim[@]}" --max-steps 5 --out prev.csv --events prev-ev.csv > /dev/null 2> e; rc=$?
[ $rc -eq 3 ] && [ "$(cat prev.csv)" = "previous" ] && [ ! -e prev-ev.csv ] && ok || bad "failed run: exit $rc, prev.csv: $(head -c 40 prev.csv)"
ls | grep -q '\.tmp\.' && bad "a temporary was left: $(ls)" || ok

# SIGINT and SIGTERM mid-run: killed by the signal (128 + n), nothing under the final name
for sig in INT TERM; do
  echo "previous" > sig.csv
  "$J" simulate --model full-car-pwl --ic z=100mm --t-end 100000 --dt-out 1e-4 --max-rows 2e9 --out sig.csv > /dev/null 2>&1 & pid=$!
  for _ in $(seq 1 100); do ls | grep -q 'sig.csv.tmp' && break; sleep 0.05; done
  sleep 0.3
  kill -$sig $pid; wait $pid; rc=$?
  want=$((128 + $(kill -l $sig)))
  [ $rc -eq $want ] && [ "$(cat sig.csv)" = "previous" ] && ! ls | grep -q '\.tmp\.' && ok || bad "SIG$sig: exit $rc (want $want), $(ls)"
done

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
