# The map of docs/settle.md: mean time-to-settle of quarter-car-pwc (NNM 1, order 7, tol 1e-3)
# over the start amplitude and the rebound coefficient, from
#   jounce settle --model quarter-car-pwc --nnm 1 --amp 0.02 --order 7 \
#     --sweep amp=0.005:0.025:9 --sweep set.damper.c1_rebound=1500:6000:10 --out settle_map.csv
# Remake with `gnuplot settle_map.gp` beside settle_map.csv. Blank cells: no switch settled.
set terminal pngcairo size 900,600 enhanced font 'Sans,11' background rgb 'white'
set output 'settle_map.png'
set datafile separator ','
set datafile missing ''
set xlabel 'start amplitude x1 [m]'
set ylabel 'rebound c1 [N s/m] (compression 1000)'
set cblabel 'mean tau over the settled switches [s]'
set title 'quarter-car-pwc, NNM 1, order 7, tol 1e-3: mean time-to-settle' noenhanced
set palette rgbformulae 33,13,10
set xrange [0.00375:0.02625]
set yrange [1250:6250]
set style fill solid 1.0 noborder
plot 'settle_map.csv' skip 1 using 2:3:(0.00125):(250):($10) with boxxyerror palette notitle, \
     '' skip 1 using 2:3:(strcol(10) eq '' ? '-' : sprintf('%d', $11)) with labels font 'Sans,8' notitle
