# Written by jounce; remake the figure with `gnuplot guide-nnm1.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) set terminal pngcairo size 1100,900 noenhanced font 'Sans,11' background rgb 'white'; else set terminal png size 1100,900 noenhanced
set encoding utf8
set datafile separator ','
# jounce runs this with to_stdout set and keeps the image only when it succeeds
if (!exists('to_stdout')) set output 'guide-nnm1.png'
set hidden3d front
set xyplane 0
set key off
set multiplot layout 2,2 title 'full-car NNM 1, branch 0, order 9: the manifold (mesh) and the full model''s trajectory from z = 0.05 on it (red)'
set xlabel 'z [m]'
set ylabel 'z_dot [m/s]'
set view 50, 20
set zlabel 'x1 [m]' rotate parallel
splot 'guide-nnm1.csv' skip 1 using ($1*1):($2*1):($5*1) with lines lc rgb '#7f9cc8', \
      'guide-nnm1.traj.csv' skip 1 using ($2*1):($9*1):($5*1) with lines lw 2.5 lc rgb '#d62728' nohidden3d
set view 50, 20
set zlabel 'x3 [m]' rotate parallel
splot 'guide-nnm1.csv' skip 1 using ($1*1):($2*1):($7*1) with lines lc rgb '#7f9cc8', \
      'guide-nnm1.traj.csv' skip 1 using ($2*1):($9*1):($7*1) with lines lw 2.5 lc rgb '#d62728' nohidden3d
set view 50, 110
set zlabel 'x1_dot [m/s]' rotate parallel
splot 'guide-nnm1.csv' skip 1 using ($1*1):($2*1):($11*1) with lines lc rgb '#7f9cc8', \
      'guide-nnm1.traj.csv' skip 1 using ($2*1):($9*1):($12*1) with lines lw 2.5 lc rgb '#d62728' nohidden3d
set view 50, 110
set zlabel 'x3_dot [m/s]' rotate parallel
splot 'guide-nnm1.csv' skip 1 using ($1*1):($2*1):($13*1) with lines lc rgb '#7f9cc8', \
      'guide-nnm1.traj.csv' skip 1 using ($2*1):($9*1):($14*1) with lines lw 2.5 lc rgb '#d62728' nohidden3d
unset multiplot
