# dp: written by pmopt; re-run with 'gnuplot dp.gp' in this directory
set terminal pngcairo size 1100,900
set output 'dp.png'
set datafile separator ','
set grid
set multiplot layout 3,1 title 'DP policy replayed: fast and dynamic plant, DP model' noenhanced
set ylabel 'SoC_b [-]'
plot 'trace.csv' using 1:7 with lines title 'fast plant', '' using 1:11 with lines title 'dynamic plant', '' using 1:14 with lines dt 2 title 'DP model'
set ylabel 'SoC_{sc} [-]'
plot 'trace.csv' using 1:8 with lines title 'fast plant', '' using 1:12 with lines title 'dynamic plant', '' using 1:15 with lines dt 2 title 'DP model'
set ylabel 'P_{FC} [kW]'
set xlabel 'time [s]'
plot 'trace.csv' using 1:($9/1000) with lines title 'fast plant', '' using 1:($13/1000) with lines title 'dynamic plant'
unset multiplot
set terminal svg size 1100,900
set output 'dp.svg'
set datafile separator ','
set grid
set multiplot layout 3,1 title 'DP policy replayed: fast and dynamic plant, DP model' noenhanced
set ylabel 'SoC_b [-]'
plot 'trace.csv' using 1:7 with lines title 'fast plant', '' using 1:11 with lines title 'dynamic plant', '' using 1:14 with lines dt 2 title 'DP model'
set ylabel 'SoC_{sc} [-]'
plot 'trace.csv' using 1:8 with lines title 'fast plant', '' using 1:12 with lines title 'dynamic plant', '' using 1:15 with lines dt 2 title 'DP model'
set ylabel 'P_{FC} [kW]'
set xlabel 'time [s]'
plot 'trace.csv' using 1:($9/1000) with lines title 'fast plant', '' using 1:($13/1000) with lines title 'dynamic plant'
unset multiplot
