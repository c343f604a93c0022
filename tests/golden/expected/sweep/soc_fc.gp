# soc_fc: written by pmopt; re-run with 'gnuplot soc_fc.gp' in this directory
set datafile separator ','
set terminal pngcairo size 1100,1000
set output 'soc_fc.png'
set datafile columnheaders
set grid
set key outside right
set multiplot layout 3,1 title 'Picked (solid) and non-optimal (dashed) sets at every supercap size (paper fig 23)'
set ylabel 'SoC_b [-]'
unset xlabel
plot 'trace_sc_1.csv' using 't_s':'soc_bat' with lines lc 1 lw 1.5 dt 1 title '1 strings', \
     'trace_nonopt_sc_1.csv' using 't_s':'soc_bat' with lines lc 1 lw 1 dt 2 title '1 strings, non-optimal', \
     'trace_sc_2.csv' using 't_s':'soc_bat' with lines lc 2 lw 1.5 dt 1 title '2 strings', \
     'trace_nonopt_sc_2.csv' using 't_s':'soc_bat' with lines lc 2 lw 1 dt 2 title '2 strings, non-optimal'
set ylabel 'SoC_{sc} [-]'
unset xlabel
plot 'trace_sc_1.csv' using 't_s':'soc_sc' with lines lc 1 lw 1.5 dt 1 title '1 strings', \
     'trace_nonopt_sc_1.csv' using 't_s':'soc_sc' with lines lc 1 lw 1 dt 2 title '1 strings, non-optimal', \
     'trace_sc_2.csv' using 't_s':'soc_sc' with lines lc 2 lw 1.5 dt 1 title '2 strings', \
     'trace_nonopt_sc_2.csv' using 't_s':'soc_sc' with lines lc 2 lw 1 dt 2 title '2 strings, non-optimal'
set ylabel 'P_{FC} [kW]'
set xlabel 'time [s]'
plot 'trace_sc_1.csv' using 't_s':'p_fc_kW' with lines lc 1 lw 1.5 dt 1 title '1 strings', \
     'trace_nonopt_sc_1.csv' using 't_s':'p_fc_kW' with lines lc 1 lw 1 dt 2 title '1 strings, non-optimal', \
     'trace_sc_2.csv' using 't_s':'p_fc_kW' with lines lc 2 lw 1.5 dt 1 title '2 strings', \
     'trace_nonopt_sc_2.csv' using 't_s':'p_fc_kW' with lines lc 2 lw 1 dt 2 title '2 strings, non-optimal'
unset multiplot
set terminal svg size 1100,1000 dynamic enhanced
set output 'soc_fc.svg'
set datafile columnheaders
set grid
set key outside right
set multiplot layout 3,1 title 'Picked (solid) and non-optimal (dashed) sets at every supercap size (paper fig 23)'
set ylabel 'SoC_b [-]'
unset xlabel
plot 'trace_sc_1.csv' using 't_s':'soc_bat' with lines lc 1 lw 1.5 dt 1 title '1 strings', \
     'trace_nonopt_sc_1.csv' using 't_s':'soc_bat' with lines lc 1 lw 1 dt 2 title '1 strings, non-optimal', \
     'trace_sc_2.csv' using 't_s':'soc_bat' with lines lc 2 lw 1.5 dt 1 title '2 strings', \
     'trace_nonopt_sc_2.csv' using 't_s':'soc_bat' with lines lc 2 lw 1 dt 2 title '2 strings, non-optimal'
set ylabel 'SoC_{sc} [-]'
unset xlabel
plot 'trace_sc_1.csv' using 't_s':'soc_sc' with lines lc 1 lw 1.5 dt 1 title '1 strings', \
     'trace_nonopt_sc_1.csv' using 't_s':'soc_sc' with lines lc 1 lw 1 dt 2 title '1 strings, non-optimal', \
     'trace_sc_2.csv' using 't_s':'soc_sc' with lines lc 2 lw 1.5 dt 1 title '2 strings', \
     'trace_nonopt_sc_2.csv' using 't_s':'soc_sc' with lines lc 2 lw 1 dt 2 title '2 strings, non-optimal'
set ylabel 'P_{FC} [kW]'
set xlabel 'time [s]'
plot 'trace_sc_1.csv' using 't_s':'p_fc_kW' with lines lc 1 lw 1.5 dt 1 title '1 strings', \
     'trace_nonopt_sc_1.csv' using 't_s':'p_fc_kW' with lines lc 1 lw 1 dt 2 title '1 strings, non-optimal', \
     'trace_sc_2.csv' using 't_s':'p_fc_kW' with lines lc 2 lw 1.5 dt 1 title '2 strings', \
     'trace_nonopt_sc_2.csv' using 't_s':'p_fc_kW' with lines lc 2 lw 1 dt 2 title '2 strings, non-optimal'
unset multiplot
unset output
