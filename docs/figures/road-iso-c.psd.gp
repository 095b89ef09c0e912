# Written by jounce; remake the figure with `gnuplot road-iso-c.psd.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 1000,340 noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size 1000,340 noenhanced
set encoding utf8
set datafile separator ','
# jounce runs this with to_stdout set and keeps the image only when it succeeds
if (!exists('to_stdout')) set output 'road-iso-c.psd.png'
set grid
set logscale xy
set format x '%g'
set lmargin at screen 0.09
set rmargin at screen 0.97
set key outside top center horizontal Left reverse noautotitle
set multiplot layout 1,1 title 'jounce ride --model full-car-pwl'
set xlabel 'f [Hz]'
set ylabel 'PSD [(m/s^2)^2/Hz]'
set ytics autofreq
set format y '%g'
set yrange [*:*]
set key on
unset title
plot 'road-iso-c.psd.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#1f4e9c' dt 1 title 'a: vertical acceleration of the body point', \
     'road-iso-c.psd.csv' skip 1 using 1:3 with lines lw 1.5 lc rgb '#d62728' dt 2 title 'a_w: the same weighted by Wk (ISO 2631-1)'
unset multiplot
