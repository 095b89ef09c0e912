#!/bin/sh
# jounce compare: each of the paper's three cases (Figs. 6-8) is one command that leaves the
# figure, its gnuplot script and its data, with the panels the paper shows; the data holds,
# on one grid, exactly what `jounce simulate` and `jounce simulate --linearized` give at the
# same settings; a failing gnuplot leaves no figure; bad inputs exit 2 with one line.
# Usage: compare.sh JOUNCE
set -u
J=$1
. "$(dirname "$0")/expect.sh"
scratch
D=$dir

for c in "z=100mm heave alpha x1" "alpha=3.5deg pitch x1 x3" "beta=6deg roll x1"; do
  # shellcheck disable=SC2086
  set -- $c
  ic=$1 name=$2
  shift 2
  "$J" compare --model full-car --ic "$ic" --t-end 5 --plot "$name.png" > out.txt ||
    die "$name: exit $?"
  for f in "$name.png" "$name.gp" "$name.csv"; do [ -s "$f" ] || die "$name: no $f"; done
  [ "$(head -c 4 "$name.png" | od -An -c | tr -d ' ')" = "211PNG" ] || die "$name.png: not a PNG"
  [ "$(wc -l < "$name.csv")" -eq 5002 ] || die "$name.csv: expected a header and 5001 rows"
  [ "$(grep -c '^set ylabel' "$name.gp")" -eq $# ] || die "$name.gp: expected $# panels"
  for v in "$@"; do grep -q "^set ylabel '$v \[" "$name.gp" || die "$name.gp: no panel $v"; done
  ls ./*.tmp.* > /dev/null 2>&1 && die "$name: temporary files left"
done
head -1 heave.csv | grep -q '^t,z,z_lin,alpha,alpha_lin,beta,beta_lin,x1,x1_lin,' ||
  die "heave.csv: header"

# the same runs as simulate's, nonlinear and linearised, side by side
opts="--model full-car-pwl --ic beta=6deg --ic z_dot=0.2 --t-end 1 --dt-out 0.01"
# shellcheck disable=SC2086
"$J" compare $opts --out both.csv > /dev/null || die "compare exit $?"
# shellcheck disable=SC2086
"$J" simulate $opts --out nl.csv > /dev/null || die "simulate exit $?"
# shellcheck disable=SC2086
"$J" simulate $opts --linearized --out lin.csv > /dev/null || die "simulate --linearized"
awk -F, 'FILENAME == "nl.csv" && FNR > 1 { nl[$1] = $0; next }
         FILENAME == "lin.csv" && FNR > 1 { lin[$1] = $0; next }
         FNR == 1 { next }
         {
           rows++
           if (!($1 in nl) || !($1 in lin)) { print "no row t = " $1; bad = 1; exit }
           split(nl[$1], a, ","); split(lin[$1], b, ",")
           for (i = 2; i <= 15; i++)
             if ($(2 * i - 2) != a[i] || $(2 * i - 1) != b[i]) {
               print "t = " $1 ", state " i - 1 ": " $(2 * i - 2) " / " $(2 * i - 1) \
                     " vs " a[i] " / " b[i]; bad = 1; exit
             }
           if ($30 != a[16]) { print "t = " $1 ": mode " $30 " vs " a[16]; bad = 1; exit }
         }
         END { if (bad || rows != 101) { print "rows " rows; exit 1 } }' nl.csv lin.csv both.csv ||
  die "compare's columns differ from simulate's"

# gnuplot missing: exit 1 with one line, no figure
PATH=/nonexistent "$J" compare --model full-car --t-end 0.1 --plot nogp.svg > /dev/null 2> err.txt
rc=$?
[ $rc -eq 1 ] || die "without gnuplot: exit $rc"
[ "$(wc -l < err.txt)" -eq 1 ] || die "without gnuplot: $(cat err.txt)"
[ -e nogp.svg ] && die "without gnuplot: a figure was left"

# bad inputs
bad() {
  "$J" compare "$@" > /dev/null 2> err.txt
  rc=$?
  [ $rc -eq 2 ] || die "compare $*: exit $rc, expected 2"
  [ "$(wc -l < err.txt)" -eq 1 ] || die "compare $*: expected one line, got $(cat err.txt)"
  grep -q '^jounce: error: ' err.txt || die "compare $*: $(cat err.txt)"
}
bad --t-end 1
bad --model full-car
bad --model full-car --t-end 0
bad --model full-car --t-end 1 --plot fig.txt
bad --model full-car --t-end 1 --plot fig.png --plot-vars x1,gamma
bad --model full-car --t-end 1 --plot-vars x1
bad --model full-car --t-end 1 --ic zeta=1
bad --model full-car --t-end 1 --ic z=1furlong
bad --model full-car --t-end 1 --set tyre.contact=sometimes
bad --model full-car --t-end 1 --dt-out -1
bad --model nowhere --t-end 1
echo "compare: all checks passed"
