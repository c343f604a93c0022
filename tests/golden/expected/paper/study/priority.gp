# priority: written by pmopt; re-run with 'gnuplot priority.gp' in this directory
set datafile separator ','
set terminal pngcairo size 1100,1000
set output 'priority.png'
set datafile columnheaders
set grid
set key outside right
set multiplot layout 3,1 title 'Priority between the objectives (paper fig 24)'
set ylabel 'SoC_b [-]'
unset xlabel
plot 'trace_case1.csv' using 't_s':'soc_bat' with lines lw 1.5 lc rgb '#1a9850' title 'Case 1 (knee)', \
     'trace_case2.csv' using 't_s':'soc_bat' with lines lw 4 lc rgb '#2166ac' title 'Case 2 (weights=0.8,0.2)', \
     'trace_case3.csv' using 't_s':'soc_bat' with lines lw 1.5 lc rgb '#d73027' title 'Case 3 (weights=1,0)'
set ylabel 'SoC_{sc} [-]'
unset xlabel
plot 'trace_case1.csv' using 't_s':'soc_sc' with lines lw 1.5 lc rgb '#1a9850' title 'Case 1 (knee)', \
     'trace_case2.csv' using 't_s':'soc_sc' with lines lw 4 lc rgb '#2166ac' title 'Case 2 (weights=0.8,0.2)', \
     'trace_case3.csv' using 't_s':'soc_sc' with lines lw 1.5 lc rgb '#d73027' title 'Case 3 (weights=1,0)'
set ylabel 'P_{FC} [kW]'
set xlabel 'time [s]'
plot 'trace_case1.csv' using 't_s':'p_fc_kW' with lines lw 1.5 lc rgb '#1a9850' title 'Case 1 (knee)', \
     'trace_case2.csv' using 't_s':'p_fc_kW' with lines lw 4 lc rgb '#2166ac' title 'Case 2 (weights=0.8,0.2)', \
     'trace_case3.csv' using 't_s':'p_fc_kW' with lines lw 1.5 lc rgb '#d73027' title 'Case 3 (weights=1,0)'
unset multiplot
set terminal svg size 1100,1000 dynamic enhanced
set output 'priority.svg'
set datafile columnheaders
set grid
set key outside right
set multiplot layout 3,1 title 'Priority between the objectives (paper fig 24)'
set ylabel 'SoC_b [-]'
unset xlabel
plot 'trace_case1.csv' using 't_s':'soc_bat' with lines lw 1.5 lc rgb '#1a9850' title 'Case 1 (knee)', \
     'trace_case2.csv' using 't_s':'soc_bat' with lines lw 4 lc rgb '#2166ac' title 'Case 2 (weights=0.8,0.2)', \
     'trace_case3.csv' using 't_s':'soc_bat' with lines lw 1.5 lc rgb '#d73027' title 'Case 3 (weights=1,0)'
set ylabel 'SoC_{sc} [-]'
unset xlabel
plot 'trace_case1.csv' using 't_s':'soc_sc' with lines lw 1.5 lc rgb '#1a9850' title 'Case 1 (knee)', \
     'trace_case2.csv' using 't_s':'soc_sc' with lines lw 4 lc rgb '#2166ac' title 'Case 2 (weights=0.8,0.2)', \
     'trace_case3.csv' using 't_s':'soc_sc' with lines lw 1.5 lc rgb '#d73027' title 'Case 3 (weights=1,0)'
set ylabel 'P_{FC} [kW]'
set xlabel 'time [s]'
plot 'trace_case1.csv' using 't_s':'p_fc_kW' with lines lw 1.5 lc rgb '#1a9850' title 'Case 1 (knee)', \
     'trace_case2.csv' using 't_s':'p_fc_kW' with lines lw 4 lc rgb '#2166ac' title 'Case 2 (weights=0.8,0.2)', \
     'trace_case3.csv' using 't_s':'p_fc_kW' with lines lw 1.5 lc rgb '#d73027' title 'Case 3 (weights=1,0)'
unset multiplot
unset output
