# Written by jounce; remake the figure with `gnuplot heave.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 1000,590 noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size 1000,590 noenhanced
set encoding utf8
set datafile separator ','
# jounce runs this with to_stdout set and keeps the image only when it succeeds
if (!exists('to_stdout')) set output 'heave.png'
set grid
set lmargin at screen 0.09
set rmargin at screen 0.97
set key outside top center horizontal Left reverse noautotitle
set multiplot layout 2,1 title 'full-car: nonlinear and linearised; z=100mm'
set ylabel 'alpha [deg]'
set ytics autofreq
set format y '%g'
set yrange [*:*]
set key on
unset title
plot 'heave.csv' skip 1 using ($1*1):($4*57.295779513082323) with lines lw 2 lc rgb '#1f4e9c' dt 1 title 'nonlinear', \
     'heave.csv' skip 1 using ($1*1):($5*57.295779513082323) with lines lw 1.5 lc rgb '#d62728' dt 2 title 'linearised'
set xlabel 't [s]'
set ylabel 'x1 [m]'
set ytics autofreq
set format y '%g'
set yrange [*:*]
set key on
unset title
plot 'heave.csv' skip 1 using 1:8 with lines lw 2 lc rgb '#1f4e9c' dt 1 title 'nonlinear', \
     'heave.csv' skip 1 using 1:9 with lines lw 1.5 lc rgb '#d62728' dt 2 title 'linearised'
unset multiplot
