# Written by jounce; remake the figure with `gnuplot settle_quarter_pwc.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 1000,1000 noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size 1000,1000 noenhanced
set encoding utf8
set datafile separator ','
# jounce runs this with to_stdout set and keeps the image only when it succeeds
if (!exists('to_stdout')) set output 'settle_quarter_pwc.png'
set grid
set lmargin at screen 0.09
set rmargin at screen 0.97
set key outside top center horizontal Left reverse noautotitle
set multiplot layout 3,1 title 'quarter-car-pwc: NNM 1 (u = x1), start x1 = 0.02 in branch 1, order 7'
set arrow 1 from 0.00986016326308024, graph 0 to 0.00986016326308024, graph 1 nohead lc rgb '#999999' dt 3
set arrow 2 from 0.359341878536466, graph 0 to 0.359341878536466, graph 1 nohead lc rgb '#999999' dt 3
set arrow 3 from 0.727206984790634, graph 0 to 0.727206984790634, graph 1 nohead lc rgb '#999999' dt 3
set arrow 4 from 1.07808635435691, graph 0 to 1.07808635435691, graph 1 nohead lc rgb '#999999' dt 3
set arrow 5 from 1.44735921837294, graph 0 to 1.44735921837294, graph 1 nohead lc rgb '#999999' dt 3
set arrow 6 from 1.79849288909463, graph 0 to 1.79849288909463, graph 1 nohead lc rgb '#999999' dt 3
set arrow 7 from 2.1680337511268, graph 0 to 2.1680337511268, graph 1 nohead lc rgb '#999999' dt 3
set arrow 8 from 2.51921515517956, graph 0 to 2.51921515517956, graph 1 nohead lc rgb '#999999' dt 3
set arrow 9 from 2.88880696685091, graph 0 to 2.88880696685091, graph 1 nohead lc rgb '#999999' dt 3
set arrow 10 from 3.23999741119423, graph 0 to 3.23999741119423, graph 1 nohead lc rgb '#999999' dt 3
set xrange [0:3.6054913412238587]
set logscale y
set format y '1e%L'
set yrange [9.9999999999999995e-07:*]
set ylabel 'deviation delta [-]'
set xlabel ''
plot 'settle_quarter_pwc.csv' skip 1 using 1:($4 > 0 ? $4 : NaN) with lines lw 2 lc rgb '#1f4e9c' title 'delta from NNM 1 of the active branch', \
     0.001 with lines lc rgb '#d62728' dt 2 title 'tol 0.001', \
     'settle_quarter_pwc.csv' skip 1 using 1:(($3 == 1) && $4 > 0 ? $4 : NaN) with points pt 7 ps 0.6 lc rgb '#d62728' title 'just after a switch'
unset logscale y
set format y '%g'
set yrange [*:*]
set ylabel 'x2 [m]'
plot 'settle_quarter_pwc.csv' skip 1 using 1:($7*1) with lines lw 2 lc rgb '#1f4e9c' title 'motion x2', \
     'settle_quarter_pwc.csv' skip 1 using 1:($8*1) with lines lw 1.5 lc rgb '#d62728' dt 2 title 'manifold X(u, v) of the active branch'
set ylabel 'x2_dot [m/s]'
set xlabel 't [s]'
plot 'settle_quarter_pwc.csv' skip 1 using 1:($9*1) with lines lw 2 lc rgb '#1f4e9c' title 'motion x2_dot', \
     'settle_quarter_pwc.csv' skip 1 using 1:($10*1) with lines lw 1.5 lc rgb '#d62728' dt 2 title 'manifold Y(u, v) of the active branch'
unset multiplot
