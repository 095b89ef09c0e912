# Written by jounce; remake the figure with `gnuplot guide-rom.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 1000,840 noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size 1000,840 noenhanced
set encoding utf8
set datafile separator ','
# jounce runs this with to_stdout set and keeps the image only when it succeeds
if (!exists('to_stdout')) set output 'guide-rom.png'
set grid
set lmargin at screen 0.09
set rmargin at screen 0.97
set key outside top center horizontal Left reverse noautotitle
set multiplot layout 3,1 title 'jounce rom --model quarter-car-pwc --nnm 1 --amp 0.02 (order 7)'
set ylabel 'x1 [m]'
set ytics autofreq
set format y '%g'
set yrange [*:*]
set key on
unset title
plot 'guide-rom.csv' skip 1 using 1:7 with lines lw 2 lc rgb '#1f4e9c' dt 1 title 'full model', \
     'guide-rom.csv' skip 1 using 1:6 with lines lw 1.5 lc rgb '#d62728' dt 2 title 'reduced (on the NNM)'
set ylabel 'x2 [m]'
set ytics autofreq
set format y '%g'
set yrange [*:*]
set key on
unset title
plot 'guide-rom.csv' skip 1 using 1:9 with lines lw 2 lc rgb '#1f4e9c' dt 1 title 'full model', \
     'guide-rom.csv' skip 1 using 1:8 with lines lw 1.5 lc rgb '#d62728' dt 2 title 'reduced (on the NNM)'
set xlabel 't [s]'
set ylabel 'branch [-]'
set ytics 1
set format y '%.0f'
set yrange [-0.5:*]
set key on
unset title
plot 'guide-rom.csv' skip 1 using 1:5 with steps lw 2 lc rgb '#1f4e9c' dt 1 title 'full model', \
     'guide-rom.csv' skip 1 using 1:4 with steps lw 1.5 lc rgb '#d62728' dt 2 title 'reduced'
unset multiplot
