#!/usr/bin/env bash
# The sweep size docs/limits.md states: a 100 x 100 grid (10^4 cases) runs to one complete
# file of 10^4 rows in case order, with no failed case.
# Usage: limits.sh PATH/TO/jounce
set -u
J=$(realpath "$1")
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$J" sweep --job simulate --model quarter-car-pwl --sweep ic.x1=0.001:0.1:100 \
  --sweep set.damper.c1_rebound=1000:6000:100 --t-end 0.05 --quiet --out "$dir/big.csv" || { echo "0 passed, 1 failed"; exit 1; }
rows=$(($(wc -l < "$dir/big.csv") - 1))
ordered=$(awk -F, 'NR > 1 && $1 != NR - 2 { bad++ } END { print bad + 0 }' "$dir/big.csv")
failed=$(grep -c ',failed,' "$dir/big.csv")
if [ "$rows" -eq 10000 ] && [ "$ordered" -eq 0 ] && [ "$failed" -eq 0 ]; then
  echo "10000 cases in order, none failed"; echo "1 passed, 0 failed"
else
  echo "rows $rows, out of order $ordered, failed $failed"; echo "0 passed, 1 failed"; exit 1
fi
