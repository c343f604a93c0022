set terminal pngcairo size 900,650
set output 'front.png'
set datafile separator ','
set datafile columnheaders
set grid
set title 'Pareto front (fast fidelity; dynamic re-simulation where done)'
set xlabel 'f1_fuel_kJ, and at zero stored-energy change (SAE J1711)' noenhanced
set ylabel 'f2_penalty' noenhanced
plot 'front.csv' using 'f1_fuel_kJ':'f2_penalty' with points pt 7 title 'search', '' using 'dyn_f1_fuel_kJ':'dyn_f2_penalty' with points pt 6 ps 2 title 'dynamic', '' using 'f1_sustain_kJ':'f2_penalty' with points pt 2 title 'charge-corrected'
set terminal svg size 900,650
set output 'front.svg'
set datafile separator ','
set datafile columnheaders
set grid
set title 'Pareto front (fast fidelity; dynamic re-simulation where done)'
set xlabel 'f1_fuel_kJ, and at zero stored-energy change (SAE J1711)' noenhanced
set ylabel 'f2_penalty' noenhanced
plot 'front.csv' using 'f1_fuel_kJ':'f2_penalty' with points pt 7 title 'search', '' using 'dyn_f1_fuel_kJ':'dyn_f2_penalty' with points pt 6 ps 2 title 'dynamic', '' using 'f1_sustain_kJ':'f2_penalty' with points pt 2 title 'charge-corrected'
