# Written by jounce; remake the figure with `gnuplot road-bump30.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 1000,590 noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size 1000,590 noenhanced
set encoding utf8
set datafile separator ','
# jounce runs this with to_stdout set and keeps the image only when it succeeds
if (!exists('to_stdout')) set output 'road-bump30.png'
set grid
set lmargin at screen 0.09
set rmargin at screen 0.97
set key outside top center horizontal Left reverse noautotitle
set multiplot layout 2,1 title 'jounce simulate --model quarter-car-pwl'
set ylabel 'position [m]'
set ytics autofreq
set format y '%g'
set yrange [*:*]
set key on
unset title
plot 'bump30.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#1f4e9c' dt 1 title 'x1', \
     'bump30.csv' skip 1 using 1:3 with lines lw 2 lc rgb '#2ca02c' dt 1 title 'x2'
set xlabel 't [s]'
set ylabel 'branch [-]'
set ytics 1
set format y '%.0f'
set yrange [-0.5:*]
set key off
set title 'branch: bit j set while damper j is in rebound' font ',10'
plot 'bump30.csv' skip 1 using 1:6 with steps lw 2 lc rgb '#1f4e9c' dt 1 title 'branch: bit j set while damper j is in rebound'
unset multiplot
