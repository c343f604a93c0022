set terminal pngcairo size 900,900
set output 'convergence.png'
set datafile separator ','
set datafile columnheaders
set grid
set multiplot layout 3,1
set ylabel 'best f1_fuel_kJ' noenhanced
unset xlabel
plot 'convergence.csv' using 'generation':'best_f1_fuel_kJ' with linespoints notitle
set ylabel 'best f2_penalty' noenhanced
plot 'convergence.csv' using 'generation':'best_f2_penalty' with linespoints notitle
set ylabel 'hypervolume'
set xlabel 'generation'
plot 'convergence.csv' using 'generation':'hypervolume' with linespoints notitle
unset multiplot
set terminal svg size 900,900
set output 'convergence.svg'
set datafile separator ','
set datafile columnheaders
set grid
set multiplot layout 3,1
set ylabel 'best f1_fuel_kJ' noenhanced
unset xlabel
plot 'convergence.csv' using 'generation':'best_f1_fuel_kJ' with linespoints notitle
set ylabel 'best f2_penalty' noenhanced
plot 'convergence.csv' using 'generation':'best_f2_penalty' with linespoints notitle
set ylabel 'hypervolume'
set xlabel 'generation'
plot 'convergence.csv' using 'generation':'hypervolume' with linespoints notitle
unset multiplot
