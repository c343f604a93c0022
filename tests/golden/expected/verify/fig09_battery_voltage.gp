set terminal pngcairo size 1000,600
set output 'fig09_battery_voltage.png'
set datafile separator ','
set key autotitle columnhead
set grid
set xlabel 'time [h]'
set ylabel 'battery voltage [V]'
plot 'battery_pulse.csv' using ($1/3600):3 with lines lw 2 title 'U_{bat}'
