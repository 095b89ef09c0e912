set terminal pngcairo size 900,500 font ",10"
set output "semiactive-bump.png"
set datafile separator ","
set title "Quarter car over a 70 mm half-sine bump 0.5 m long at 30 km/h"
set xlabel "t [s]"
set ylabel "body acceleration [m/s^2]"
set xrange [0:2.5]
set grid
set key top right
plot "acc-passive.csv" using 1:2 with lines lw 1.5 title "passive, c = 2000 N s/m", \
     "acc-skyhook.csv" using 1:2 with lines lw 1.5 title "on-off skyhook, 300 / 3000", \
     "acc-groundhook.csv" using 1:2 with lines lw 1.5 title "on-off groundhook, 300 / 3000", \
     "acc-clipped-skyhook.csv" using 1:2 with lines lw 1.5 dt 2 title "clipped skyhook, c_{sky} = 2500"
