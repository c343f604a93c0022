# convergence: written by pmopt; re-run with 'gnuplot convergence.gp' in this directory
set datafile separator ','
set terminal pngcairo size 1000,1000
set output 'convergence.png'
set datafile columnheaders
set grid
set key outside right
set multiplot layout 3,1 title 'Objective convergence per supercap size (paper fig 21)'
set ylabel 'best f1_fuel_kJ [f1]' noenhanced
unset xlabel
plot 'sc_1/convergence.csv' using 'generation':'best_f1_fuel_kJ' with linespoints lw 2 title '1 strings', \
     'sc_2/convergence.csv' using 'generation':'best_f1_fuel_kJ' with linespoints lw 2 title '2 strings'
set ylabel 'best f2_penalty' noenhanced
unset xlabel
plot 'sc_1/convergence.csv' using 'generation':'best_f2_penalty' with linespoints lw 2 title '1 strings', \
     'sc_2/convergence.csv' using 'generation':'best_f2_penalty' with linespoints lw 2 title '2 strings'
set ylabel 'hypervolume' noenhanced
set xlabel 'generation'
plot 'sc_1/convergence.csv' using 'generation':'hypervolume' with linespoints lw 2 title '1 strings', \
     'sc_2/convergence.csv' using 'generation':'hypervolume' with linespoints lw 2 title '2 strings'
unset multiplot
set terminal svg size 1000,1000 dynamic enhanced
set output 'convergence.svg'
set datafile columnheaders
set grid
set key outside right
set multiplot layout 3,1 title 'Objective convergence per supercap size (paper fig 21)'
set ylabel 'best f1_fuel_kJ [f1]' noenhanced
unset xlabel
plot 'sc_1/convergence.csv' using 'generation':'best_f1_fuel_kJ' with linespoints lw 2 title '1 strings', \
     'sc_2/convergence.csv' using 'generation':'best_f1_fuel_kJ' with linespoints lw 2 title '2 strings'
set ylabel 'best f2_penalty' noenhanced
unset xlabel
plot 'sc_1/convergence.csv' using 'generation':'best_f2_penalty' with linespoints lw 2 title '1 strings', \
     'sc_2/convergence.csv' using 'generation':'best_f2_penalty' with linespoints lw 2 title '2 strings'
set ylabel 'hypervolume' noenhanced
set xlabel 'generation'
plot 'sc_1/convergence.csv' using 'generation':'hypervolume' with linespoints lw 2 title '1 strings', \
     'sc_2/convergence.csv' using 'generation':'hypervolume' with linespoints lw 2 title '2 strings'
unset multiplot
unset output
