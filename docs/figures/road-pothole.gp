# Written by jounce; remake the figure with `gnuplot road-pothole.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 1000,840 noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size 1000,840 noenhanced
set encoding utf8
set datafile separator ','
# jounce runs this with to_stdout set and keeps the image only when it succeeds
if (!exists('to_stdout')) set output 'road-pothole.png'
set grid
set lmargin at screen 0.09
set rmargin at screen 0.97
set key outside top center horizontal Left reverse noautotitle
set multiplot layout 3,1 title 'jounce simulate --model full-car-pwl'
set ylabel 'position [m]'
set ytics autofreq
set format y '%g'
set yrange [*:*]
set key on
unset title
plot 'road-pothole.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#1f4e9c' dt 1 title 'z', \
     'road-pothole.csv' skip 1 using 1:5 with lines lw 2 lc rgb '#2ca02c' dt 1 title 'x1', \
     'road-pothole.csv' skip 1 using 1:6 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'x2', \
     'road-pothole.csv' skip 1 using 1:7 with lines lw 2 lc rgb '#9467bd' dt 1 title 'x3', \
     'road-pothole.csv' skip 1 using 1:8 with lines lw 2 lc rgb '#8c564b' dt 1 title 'x4'
set ylabel 'angle [deg]'
set ytics autofreq
set format y '%g'
set yrange [*:*]
set key on
unset title
plot 'road-pothole.csv' skip 1 using ($1*1):($3*57.295779513082323) with lines lw 2 lc rgb '#1f4e9c' dt 1 title 'alpha', \
     'road-pothole.csv' skip 1 using ($1*1):($4*57.295779513082323) with lines lw 2 lc rgb '#2ca02c' dt 1 title 'beta'
set xlabel 't [s]'
set ylabel 'branch [-]'
set ytics 32
set format y '%.0f'
set yrange [-0.5:*]
set key off
set title 'branch: bit j set while damper j is in rebound' font ',10'
plot 'road-pothole.csv' skip 1 using 1:16 with steps lw 2 lc rgb '#1f4e9c' dt 1 title 'branch: bit j set while damper j is in rebound'
unset multiplot
