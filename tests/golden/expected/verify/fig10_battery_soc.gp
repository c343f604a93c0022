set terminal pngcairo size 1000,600
set output 'fig10_battery_soc.png'
set datafile separator ','
set grid
set xlabel 'time [h]'
set ylabel 'SoC [-]'
plot 'battery_pulse.csv' using ($1/3600):4 with lines lw 2 title 'SoC_b'
