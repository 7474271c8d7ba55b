# docs/verify.md, "Why the goal is not reached": the distance of ibvs and weighted-ibvs-graceful to the
# reference pose on variant 180 of the recorded paper-constant-L sweep, with 5 % of each peak (the
# sweep's convergence bound; peaks from metrics.json). Run in the replay's folder:
#   wvs verify --sweep scenarios/paper-constant-L.yaml --samples 200 --seed 1 --fixed shape --replay 180 \
#     --laws ibvs,weighted-ibvs-graceful,invariant,weighted-invariant-graceful
#   cd wvs-output/verify-paper-constant-L/replay-180 && gnuplot PATH/TO/docs/img/replay-constant-L-180-distance.gp
set terminal pngcairo size 900,520 enhanced font 'Sans,11' linewidth 1.5
set output 'replay-constant-L-180-distance.png'
set datafile separator ','
set multiplot layout 2,1 title "paper-constant-L, sweep variant 180: distance to the reference pose, and 5 % of each law's peak"
set grid
set key bottom center
set ylabel 'position error (mm)'
set logscale y
set yrange [0.5:80]
set xlabel 't (s)'
plot 'ibvs.csv' every ::1 using 1:(1000*sqrt($14**2+$15**2+$16**2)) with lines lw 2 lc rgb '#1f77b4' title 'ibvs (stable)', \
     'weighted-ibvs-graceful.csv' every ::1 using 1:(1000*sqrt($14**2+$15**2+$16**2)) with lines lw 2 lc rgb '#d62728' title 'weighted-ibvs-graceful (not converged)', \
     0.05*48.7716 with lines dt 2 lc rgb '#1f77b4' title '5 % of 48.8 mm = 2.44 mm', \
     0.05*35.6393 with lines dt 2 lc rgb '#d62728' title '5 % of 35.6 mm = 1.78 mm'
set ylabel 'orientation error (mrad)'
set yrange [3:600]
plot 'ibvs.csv' every ::1 using 1:(1000*sqrt($17**2+$18**2+$19**2)) with lines lw 2 lc rgb '#1f77b4' title 'ibvs', \
     'weighted-ibvs-graceful.csv' every ::1 using 1:(1000*sqrt($17**2+$18**2+$19**2)) with lines lw 2 lc rgb '#d62728' title 'weighted-ibvs-graceful', \
     0.05*428.1 with lines dt 2 lc rgb '#1f77b4' title '5 % of the peaks (21.4 mrad)'
unset multiplot
