# Written by jounce; remake the figure with `gnuplot guide-settle-map.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 1000,620 noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size 1000,620 noenhanced
set encoding utf8
set datafile separator ','
# jounce runs this with to_stdout set and keeps the image only when it succeeds
if (!exists('to_stdout')) set output 'guide-settle-map.png'
set xlabel 'start amplitude of x1 [m]'
set ylabel 'damper.c1_rebound [N s/m]'
set cblabel 'mean tau [s]'
set title 'jounce sweep --job settle --model quarter-car-pwc (blank: a failed case or no value)'
set palette defined (0 '#440154', 1 '#3b528b', 2 '#21918c', 3 '#5ec962', 4 '#fde725')
set autoscale fix
set tics out
set key outside center bottom horizontal noautotitle
plot 'guide-settle-map.csv' skip 1 using ($2*1):($3*1):((strcol(4) eq 'ok' && strcol(10) ne '') ? real(strcol(10))*1 : NaN) with image notitle, \
     'guide-settle-map.csv' skip 1 using ($2*1):(strcol(14) eq '0' ? $3*1 : NaN) with points pt 6 ps 1.4 lw 3.5 lc rgb 'black' title 'series not reliable at the tolerance (reliable = 0)', \
     'guide-settle-map.csv' skip 1 using ($2*1):(strcol(14) eq '0' ? $3*1 : NaN) with points pt 6 ps 1.4 lw 1.2 lc rgb 'white' notitle
