# Written by jounce; remake the figure with `gnuplot guide-sweep-map.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 1000,620 noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size 1000,620 noenhanced
set encoding utf8
set datafile separator ','
# jounce runs this with to_stdout set and keeps the image only when it succeeds
if (!exists('to_stdout')) set output 'guide-sweep-map.png'
set xlabel 'x1 at t = 0 [m]'
set ylabel 'damper.c1_rebound [N s/m]'
set cblabel '|state| at the end, positions in m, velocities in m/s [-]'
set title 'jounce sweep --job simulate --model quarter-car-pwc (blank: a failed case or no value)'
set palette defined (0 '#440154', 1 '#3b528b', 2 '#21918c', 3 '#5ec962', 4 '#fde725')
set autoscale fix
set tics out
set key off
plot 'guide-sweep-map.csv' skip 1 using ($2*1):($3*1):((strcol(4) eq 'ok' && strcol(6) ne '') ? real(strcol(6))*1 : NaN) with image notitle
