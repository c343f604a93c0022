set terminal pngcairo size 1000,600
set output 'fig13_dcdc_source_current.png'
set datafile separator ','
set grid
set xlabel 'time [s]'
set ylabel 'I_{L1} [A]'
plot 'dcdc_step.csv' using 1:4 with lines lw 2 title 'source current'
