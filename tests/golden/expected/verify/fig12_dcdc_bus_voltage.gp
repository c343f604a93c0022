set terminal pngcairo size 1000,600
set output 'fig12_dcdc_bus_voltage.png'
set datafile separator ','
set grid
set xlabel 'time [s]'
set ylabel 'bus voltage -U_{C2} [V]'
plot 'dcdc_step.csv' using 1:3 with lines lw 2 title 'output voltage'
