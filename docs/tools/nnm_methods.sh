#!/usr/bin/env bash
# Regenerates docs/nnm-methods.md's numbers and figure: the full car's NNM 1 checked by the
# graph method and by the parametrisation method (both styles) at master amplitudes
# 0.01 .. 0.1 m, orders 5, 9 and 15, every number read from `jounce nnm ... --check A`; and the
# backbone frequency of the conservative twin (dampers set to zero) against shooting.
# The tables and ratios of the page are printed from the two CSV files by
# docs/tools/nnm_methods_tables.py. docs_check reruns some amplitudes: NNM_METHODS_AMPS and
# NNM_METHODS_BACKBONE_AMPS choose them, NNM_METHODS_NO_FIGURE=1 leaves out the figure.
# Usage: docs/tools/nnm_methods.sh PATH/TO/jounce [OUTDIR]   (OUTDIR default docs/figures)
set -eu
J=$1
out=${2:-$(dirname "$0")/../figures}
csv=$out/nnm-methods.csv
echo "amp,method,order,residual,drift" > "$csv"
for A in ${NNM_METHODS_AMPS:-0.01 0.02 0.03 0.04 0.05 0.06 0.07 0.075 0.08 0.09 0.1}; do
  for method in graph param-nf param-graph; do
    case $method in
      graph) args=() ;;
      param-nf) args=(--method parametrisation) ;;
      param-graph) args=(--method parametrisation --style graph) ;;
    esac
    # graph rows: order residual residual/A drift ...; parametrisation rows: order residual
    # residual/A with-R drift ...
    "$J" nnm --model full-car --nnm 1 --order 15 --check "$A" "${args[@]}" |
      awk -v A="$A" -v m="$method" '
        /^order / { table = 1; next }
        table && ($1 == 5 || $1 == 9 || $1 == 15) {
          d = (m == "graph") ? $4 : $5
          printf "%s,%s,%d,%s,%s\n", A, m, $1, $2, d
        }' >> "$csv"
  done
done
# backbone of the conservative twin: normal form (f(A) column) against shooting (last row)
bb=$out/nnm-methods-backbone.csv
echo "amp,shooting_hz,nf5_hz,nf9_hz,nf15_hz" > "$bb"
for A in ${NNM_METHODS_BACKBONE_AMPS:-0.05 0.075 0.1}; do
  s=$("$J" skeleton --model full-car --nnm 1 --amp "$A" --method shooting |
      awk '$1 == "shooting" { print $5 }')
  nf=$("$J" nnm --model full-car --set front.c=0 --set rear.c=0 --nnm 1 --order 15 \
         --check "$A" --periods 1 --method parametrisation |
       awk '/^order / { t = 1; next } t && ($1 == 5 || $1 == 9 || $1 == 15) { printf ",%s", $NF }')
  echo "$A,$s$nf" >> "$bb"
done
if [ "${NNM_METHODS_NO_FIGURE:-0}" = 1 ]; then
  echo "wrote $csv, $bb"
  exit 0
fi
# the plot of the three methods at orders 5, 9, 15 against the amplitude: column $1 of the CSV
curves() {
  local k='for [k in "5 9 15"]' u="using 1:$1 with linespoints" lc='lc (k == 5 ? 1 : k == 9 ? 2 : 7)'
  echo "plot $k f('graph', k+0) $u lw 2 pt 7 $lc title 'graph, K = '.k," \
    "     $k f('param-nf', k+0) $u lw 2 pt 4 dt 2 $lc title 'normal form, K = '.k," \
    "     $k f('param-graph', k+0) $u lw 1 pt 2 dt 3 $lc title 'param., graph style, K = '.k"
}
gnuplot <<GP
set terminal pngcairo size 1200,600 noenhanced font 'Sans,10' background rgb 'white'
set output '$out/nnm-methods.png'
set datafile separator ','
set multiplot layout 1,2 title 'full car, NNM 1: Shaw-Pierre graph vs parametrisation (normal-form and graph styles), orders 5, 9, 15'
set logscale y
set format y '1e%L'
set xlabel 'master amplitude A of z [m]'
set grid
set bmargin at screen 0.24
set key at screen 0.5, screen 0.01 center bottom horizontal maxcols 3 width 1
set yrange [1e-16:2]
f(m, k) = sprintf('< awk -F, ''\$2 == "%s" && \$3 == %d'' $csv', m, k)
set title 'invariance residual over the disc |(u, v/w)| <= A'
set ylabel 'residual [m]'
$(curves 4)
unset key
set title 'drift off the manifold over ten periods from u = A'
set ylabel 'drift [m]'
$(curves 5)
unset multiplot
GP
echo "wrote $csv, $bb, $out/nnm-methods.png"
