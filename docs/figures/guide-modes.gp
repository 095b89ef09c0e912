# Written by jounce; remake the figure with `gnuplot guide-modes.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 960,750 noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size 960,750 noenhanced
set encoding utf8
set datafile separator ','
# jounce runs this with to_stdout set and keeps the image only when it succeeds
if (!exists('to_stdout')) set output 'guide-modes.png'
$shapes << EOD
0,0.9282363605,0.2082804373,-6.844712051e-15,-2.343142553e-15,-0.01260046251,3.59204713e-15,-0.008209461034
1,-0.1320626925,0.8499456844,-8.805448977e-15,-1.991880173e-15,-0.01082843972,-3.047775781e-15,0.006974405384
2,1.163005773e-14,3.772270112e-14,0.9512246562,-0.02676817522,4.963972173e-15,-0.01864156523,-8.201372002e-15
3,0.2008308958,-0.185847254,0.1504167051,-0.01486418327,0.002055068171,0.7069441222,0.707064999
4,0.2008308958,-0.185847254,-0.1504167051,0.01486418327,0.002055068171,-0.7069441222,0.707064999
5,0.1418989199,0.2873440354,0.1579893715,0.7066970981,0.7070061975,0.007500276927,-0.001033661365
6,0.1418989199,0.2873440354,-0.1579893715,-0.7066970981,0.7070061975,-0.007500276927,-0.001033661365
EOD
set xtics ('z' 0, 'alpha' 1, 'beta' 2, 'x1' 3, 'x2' 4, 'x3' 5, 'x4' 6) font ',8'
set style fill solid 0.8 border -1
set boxwidth 0.6
set grid ytics
set yrange [-1.05:1.05]
set xrange [-0.6:6.6]
set xzeroaxis lt -1
set key off
set ylabel 'component [-]'
set multiplot layout 3,3 title 'full-car: undamped linear modes'
set title 'mode 1: 1.408 Hz'
plot $shapes using 1:2 with boxes lc rgb '#1f4e9c' notitle
set title 'mode 2: 1.586 Hz'
plot $shapes using 1:3 with boxes lc rgb '#1f4e9c' notitle
set title 'mode 3: 1.911 Hz'
plot $shapes using 1:4 with boxes lc rgb '#1f4e9c' notitle
set title 'mode 4: 8.642 Hz'
plot $shapes using 1:5 with boxes lc rgb '#1f4e9c' notitle
set title 'mode 5: 8.649 Hz'
plot $shapes using 1:6 with boxes lc rgb '#1f4e9c' notitle
set title 'mode 6: 10.17 Hz'
plot $shapes using 1:7 with boxes lc rgb '#1f4e9c' notitle
set title 'mode 7: 10.17 Hz'
plot $shapes using 1:8 with boxes lc rgb '#1f4e9c' notitle
unset multiplot
