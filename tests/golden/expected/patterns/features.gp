# features: written by pmopt patterns; re-run with 'gnuplot features.gp' here
set terminal pngcairo size 1200,550
set output 'features.png'
set datafile separator ','
set grid
set key off
set multiplot layout 1,2 title 'training windows by class (colour), centroids (crosses)'
set xlabel 'mean speed [m/s]'
set ylabel 'standstill share [-]'
plot 'windows.csv' every ::1 using 4:7:8 with points pt 7 ps 0.8 lc variable, 'centroids.csv' every ::1 using 4:7:1 with points pt 2 ps 3 lw 3 lc variable
set xlabel 'highest block-mean speed [m/s]'
set ylabel 'mean positive acceleration [m/s^2]'
plot 'windows.csv' every ::1 using 5:6:8 with points pt 7 ps 0.8 lc variable, 'centroids.csv' every ::1 using 5:6:1 with points pt 2 ps 3 lw 3 lc variable
unset multiplot
set terminal svg size 1200,550
set output 'features.svg'
set datafile separator ','
set grid
set key off
set multiplot layout 1,2 title 'training windows by class (colour), centroids (crosses)'
set xlabel 'mean speed [m/s]'
set ylabel 'standstill share [-]'
plot 'windows.csv' every ::1 using 4:7:8 with points pt 7 ps 0.8 lc variable, 'centroids.csv' every ::1 using 4:7:1 with points pt 2 ps 3 lw 3 lc variable
set xlabel 'highest block-mean speed [m/s]'
set ylabel 'mean positive acceleration [m/s^2]'
plot 'windows.csv' every ::1 using 5:6:8 with points pt 7 ps 0.8 lc variable, 'centroids.csv' every ::1 using 5:6:1 with points pt 2 ps 3 lw 3 lc variable
unset multiplot
