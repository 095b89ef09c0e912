#!/usr/bin/env bash
# The ride table and figure of docs/semiactive.md: the quarter car (body 592.25 kg, wheel
# 108.5 kg, spring 55000 N/m, tyre 258000 N/m) with a passive damper (2000 N s/m) and with the
# semi-active laws (c_min 300, c_max 3000, c_sky 2500 N s/m) over a 70 mm half-sine bump 0.5 m
# long at 30 km/h (4 s) and over ISO 8608 class C at 20 m/s (400 m, seed 1, 20 s), from static
# equilibrium on the road. Each run goes through the library's jn_ride_run
# (docs/tools/ride_figures.c, built as build/tests/ride_figures beside build/jounce). Prints
# the table; with OUTDIR, also draws OUTDIR/semiactive-bump.png (and keeps its gnuplot script,
# semiactive-bump.gp), the body's acceleration over the bump.
# Usage: docs/tools/semiactive.sh PATH/TO/jounce [OUTDIR]
set -eu
J=$(realpath "$1")
tool=$(dirname "$J")/tests/ride_figures
out=${2:-}
[ -n "$out" ] && out=$(realpath "$out")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
model() { # law lines, road lines
  printf '[model]\ntype = quarter-car\n[body]\nmass = 592.25\n[wheel]\nmass = 108.5\n'
  printf '[tyre]\nstiffness = 258000\n[spring]\nlaw = linear\nk1 = 55000\n[damper]\n%s\n' "$1"
  printf '[road]\n%s\n' "$2"
}
laws=("passive|law = linear
c = 2000" "skyhook|law = skyhook
c_min = 300
c_max = 3000" "groundhook|law = groundhook
c_min = 300
c_max = 3000" "clipped-skyhook|law = clipped-skyhook
c_min = 300
c_max = 3000
c_sky = 2500")
roads=("bump 30 km/h|speed = 30kmh
profile = half-sine:height=70mm,length=0.5,at=1|4" "ISO 8608 C 20 m/s|speed = 20
profile = iso8608:class=C,length=400,seed=1|20")
printf '%-18s %-16s %9s %9s %9s %9s %10s %8s\n' road damper "a_w" "VDV" "travel" "tyre" \
  "min load" switches
printf '%-18s %-16s %9s %9s %9s %9s %10s %8s\n' "" "" "m/s^2" "m/s^1.75" "mm" "rms/st" N ""
for r in "${roads[@]}"; do
  rname=${r%%|*} rest=${r#*|}
  rlines=${rest%|*} tend=${rest##*|}
  for l in "${laws[@]}"; do
    lname=${l%%|*} llines=${l#*|}
    model "$llines" "$rlines" > m.ini
    acc=""
    [ "$rname" = "bump 30 km/h" ] && acc="acc-$lname.csv"
    IFS=, read -r aw vdv crest travel ratio minload off events < <("$tool" m.ini "$tend" $acc)
    awk -v r="$rname" -v l="$lname" -v a="$aw" -v v="$vdv" -v t="$travel" -v q="$ratio" \
      -v n="$minload" -v e="$events" \
      'BEGIN { printf "%-18s %-16s %9.4f %9.4f %9.2f %9.4f %10.0f %8d\n", r, l, a, v, 1000 * t, q, n, e }' 
  done
done
[ -z "$out" ] && exit 0
cat > semiactive-bump.gp <<'GP'
set terminal pngcairo size 900,500 font ",10"
set output "semiactive-bump.png"
set datafile separator ","
set title "Quarter car over a 70 mm half-sine bump 0.5 m long at 30 km/h"
set xlabel "t [s]"
set ylabel "body acceleration [m/s^2]"
set xrange [0:2.5]
set grid
set key top right
plot "acc-passive.csv" using 1:2 with lines lw 1.5 title "passive, c = 2000 N s/m", \
     "acc-skyhook.csv" using 1:2 with lines lw 1.5 title "on-off skyhook, 300 / 3000", \
     "acc-groundhook.csv" using 1:2 with lines lw 1.5 title "on-off groundhook, 300 / 3000", \
     "acc-clipped-skyhook.csv" using 1:2 with lines lw 1.5 dt 2 title "clipped skyhook, c_{sky} = 2500"
GP
gnuplot semiactive-bump.gp
cp semiactive-bump.png semiactive-bump.gp "$out/"
