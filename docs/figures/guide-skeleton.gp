# Written by jounce; remake the figure with `gnuplot guide-skeleton.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 1200,560 noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size 1200,560 noenhanced
set encoding utf8
set datafile separator ','
# jounce runs this with to_stdout set and keeps the image only when it succeeds
if (!exists('to_stdout')) set output 'guide-skeleton.png'
set grid
set bmargin at screen 0.16
set key at screen 0.5, screen 0.02 center bottom horizontal
set multiplot layout 1,2 title 'full-car NNM 1: skeleton curves (conservative: dampers removed)'
set ylabel 'frequency [Hz]'
set xlabel 'amplitude of z [m]'
plot 'guide-skeleton.csv' skip 1 using (strcol(1) eq 'harmonic' ? $6 * 1 : NaN):3 with lines lw 2 dt 2 lc rgb '#d62728' title 'harmonic', \
     'guide-skeleton.csv' skip 1 using (strcol(1) eq 'shooting' ? $6 * 1 : NaN):3 with lines lw 2 lc rgb '#1f4e9c' title 'shooting', \
     'guide-skeleton.csv' skip 1 using (strcol(1) eq 'nnm' ? $6 * 1 : NaN):3 with lines lw 2 dt 3 lc rgb '#2ca02c' title 'nnm'
unset key
set xlabel 'amplitude of x2 [m]'
plot 'guide-skeleton.csv' skip 1 using (strcol(1) eq 'harmonic' ? $10 * 1 : NaN):3 with lines lw 2 dt 2 lc rgb '#d62728' title 'harmonic', \
     'guide-skeleton.csv' skip 1 using (strcol(1) eq 'shooting' ? $10 * 1 : NaN):3 with lines lw 2 lc rgb '#1f4e9c' title 'shooting', \
     'guide-skeleton.csv' skip 1 using (strcol(1) eq 'nnm' ? $10 * 1 : NaN):3 with lines lw 2 dt 3 lc rgb '#2ca02c' title 'nnm'
unset key
unset multiplot
