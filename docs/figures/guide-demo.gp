# Written by jounce; remake the figure with `gnuplot demo.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 1000,840 noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size 1000,840 noenhanced
set encoding utf8
set datafile separator ','
# jounce runs this with to_stdout set and keeps the image only when it succeeds
if (!exists('to_stdout')) set output 'demo.png'
set grid
set lmargin at screen 0.09
set rmargin at screen 0.97
set key outside top center horizontal Left reverse noautotitle
set multiplot layout 3,1 title 'quarter-car-pwl released from x1 = 50 mm'
set ylabel 'displacement [m]'
set ytics autofreq
set format y '%g'
set yrange [*:*]
set key on
unset title
plot 'trajectory.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#1f4e9c' dt 1 title 'body x1', \
     'trajectory.csv' skip 1 using 1:3 with lines lw 2 lc rgb '#2ca02c' dt 1 title 'wheel x2'
set ylabel 'velocity [m/s]'
set ytics autofreq
set format y '%g'
set yrange [*:*]
set key on
unset title
plot 'trajectory.csv' skip 1 using 1:4 with lines lw 2 lc rgb '#1f4e9c' dt 1 title 'body x1_dot', \
     'trajectory.csv' skip 1 using 1:5 with lines lw 2 lc rgb '#2ca02c' dt 1 title 'wheel x2_dot'
set xlabel 't [s]'
set ylabel 'branch [-]'
set ytics 1
set format y '%.0f'
set yrange [-0.5:*]
set key off
set title 'damper branch: 0 compression, 1 rebound' font ',10'
plot 'trajectory.csv' skip 1 using 1:7 with steps lw 2 lc rgb '#1f4e9c' dt 1 title 'damper branch: 0 compression, 1 rebound'
unset multiplot
