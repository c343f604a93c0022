set terminal pngcairo size 1000,600
set output 'fig11_supercap_voltage.png'
set datafile separator ','
set grid
set xlabel 'time [s]'
set ylabel 'module voltage [V]'
plot 'supercap_charge.csv' using 1:3 with lines lw 2 title 'U_{SC}'
