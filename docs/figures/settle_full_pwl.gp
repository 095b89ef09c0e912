# Written by jounce; remake the figure with `gnuplot settle_full_pwl.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 1000,1000 noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size 1000,1000 noenhanced
set encoding utf8
set datafile separator ','
# jounce runs this with to_stdout set and keeps the image only when it succeeds
if (!exists('to_stdout')) set output 'settle_full_pwl.png'
set grid
set lmargin at screen 0.09
set rmargin at screen 0.97
set key outside top center horizontal Left reverse noautotitle
set multiplot layout 3,1 title 'full-car-pwl: NNM 1 (u = z), start z = 0.05 in branch 3, order 7'
set arrow 1 from 0.0468959956142884, graph 0 to 0.0468959956142884, graph 1 nohead lc rgb '#999999' dt 3
set arrow 2 from 0.286654117909132, graph 0 to 0.286654117909132, graph 1 nohead lc rgb '#999999' dt 3
set arrow 3 from 0.385640260517945, graph 0 to 0.385640260517945, graph 1 nohead lc rgb '#999999' dt 3
set arrow 4 from 0.662250240516079, graph 0 to 0.662250240516079, graph 1 nohead lc rgb '#999999' dt 3
set arrow 5 from 0.731385133160204, graph 0 to 0.731385133160204, graph 1 nohead lc rgb '#999999' dt 3
set arrow 6 from 1.0552017928667, graph 0 to 1.0552017928667, graph 1 nohead lc rgb '#999999' dt 3
set arrow 7 from 1.07227866672386, graph 0 to 1.07227866672386, graph 1 nohead lc rgb '#999999' dt 3
set arrow 8 from 1.42206071848912, graph 0 to 1.42206071848912, graph 1 nohead lc rgb '#999999' dt 3
set arrow 9 from 1.46384538344008, graph 0 to 1.46384538344008, graph 1 nohead lc rgb '#999999' dt 3
set arrow 10 from 1.76545635879093, graph 0 to 1.76545635879093, graph 1 nohead lc rgb '#999999' dt 3
set arrow 11 from 1.83251311963946, graph 0 to 1.83251311963946, graph 1 nohead lc rgb '#999999' dt 3
set arrow 12 from 2.11963408028543, graph 0 to 2.11963408028543, graph 1 nohead lc rgb '#999999' dt 3
set arrow 13 from 2.19182368855955, graph 0 to 2.19182368855955, graph 1 nohead lc rgb '#999999' dt 3
set arrow 14 from 2.46704739472929, graph 0 to 2.46704739472929, graph 1 nohead lc rgb '#999999' dt 3
set arrow 15 from 2.5356075925872, graph 0 to 2.5356075925872, graph 1 nohead lc rgb '#999999' dt 3
set arrow 16 from 2.82642374040601, graph 0 to 2.82642374040601, graph 1 nohead lc rgb '#999999' dt 3
set arrow 17 from 2.88784270950325, graph 0 to 2.88784270950325, graph 1 nohead lc rgb '#999999' dt 3
set arrow 18 from 3.17865810449037, graph 0 to 3.17865810449037, graph 1 nohead lc rgb '#999999' dt 3
set arrow 19 from 3.22708486852974, graph 0 to 3.22708486852974, graph 1 nohead lc rgb '#999999' dt 3
set xrange [0:3.4895344012029779]
set logscale y
set format y '1e%L'
set yrange [9.9999999999999995e-07:*]
set ylabel 'deviation delta [-]'
set xlabel ''
plot 'settle_full_pwl.csv' skip 1 using 1:($4 > 0 ? $4 : NaN) with lines lw 2 lc rgb '#1f4e9c' title 'delta from NNM 1 of the active branch', \
     0.001 with lines lc rgb '#d62728' dt 2 title 'tol 0.001', \
     'settle_full_pwl.csv' skip 1 using 1:(($3 == 1) && $4 > 0 ? $4 : NaN) with points pt 7 ps 0.6 lc rgb '#d62728' title 'just after a switch'
unset logscale y
set format y '%g'
set yrange [*:*]
set ylabel 'x1 [m]'
plot 'settle_full_pwl.csv' skip 1 using 1:($15*1) with lines lw 2 lc rgb '#1f4e9c' title 'motion x1', \
     'settle_full_pwl.csv' skip 1 using 1:($16*1) with lines lw 1.5 lc rgb '#d62728' dt 2 title 'manifold X(u, v) of the active branch'
set ylabel 'x1_dot [m/s]'
set xlabel 't [s]'
plot 'settle_full_pwl.csv' skip 1 using 1:($17*1) with lines lw 2 lc rgb '#1f4e9c' title 'motion x1_dot', \
     'settle_full_pwl.csv' skip 1 using 1:($18*1) with lines lw 1.5 lc rgb '#d62728' dt 2 title 'manifold Y(u, v) of the active branch'
unset multiplot
