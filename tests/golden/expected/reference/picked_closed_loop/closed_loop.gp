set terminal pngcairo size 1100,900
set output 'closed_loop.png'
set datafile separator ','
set grid
set multiplot layout 3,1
set ylabel 'bus current [A]'
plot 'trace.csv' using 1:3 with lines title 'I_{board}', '' using 1:4 with lines title 'I_{fc}', '' using 1:5 with lines title 'I_b', '' using 1:6 with lines title 'I_{sc}'
set ylabel 'SoC [-]'
plot 'trace.csv' using 1:7 with lines title 'SoC_b', '' using 1:8 with lines title 'SoC_{sc}'
set ylabel 'P_{FC} [kW]'
set xlabel 'time [s]'
plot 'trace.csv' using 1:($10/1000) with lines title 'fuel-cell power'
unset multiplot
