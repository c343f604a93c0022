# energy: written by pmopt; re-run with 'gnuplot energy.gp' in this directory
set datafile separator ','
set terminal pngcairo size 1100,900
set output 'energy.png'
set datafile columnheaders
set grid ytics
set key outside right
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.7 border -1
set boxwidth 0.9
set multiplot layout 2,1 title 'Energy per supercap size (paper fig 25), rule knee'
set ylabel 'energy [kJ]'
unset xlabel
set yrange [280.805:333.548]
plot 'sweep.csv' using 'nonopt_e_total_kJ':xtic(1) title 'non-optimal: E_{total} = J_{FC} - dE_{store}', \
     '' using 'e_total_kJ' title 'picked: E_{total}', \
     '' using 'nonopt_e_terminal_kJ' title 'non-optimal: fig 25 terminal measure', \
     '' using 'e_terminal_kJ' title 'picked: fig 25 terminal measure'
set ylabel 'fuel at dE_{store} = 0 [kJ]'
set xlabel 'supercap strings in parallel'
set yrange [689.055:875.235]
plot 'sweep.csv' using 'nonopt_intercept_fuel_kJ':xtic(1) title 'non-optimal (J1711 intercept)', \
     '' using 'fuel_sustain_kJ' title 'picked (charge-corrected)', \
     '' using 'dp_fuel_sustain_kJ' title 'DP optimum', \
     '' using 'ecms_fuel_sustain_kJ' title 'ECMS'
unset multiplot
set terminal svg size 1100,900 dynamic enhanced
set output 'energy.svg'
set datafile columnheaders
set grid ytics
set key outside right
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.7 border -1
set boxwidth 0.9
set multiplot layout 2,1 title 'Energy per supercap size (paper fig 25), rule knee'
set ylabel 'energy [kJ]'
unset xlabel
set yrange [280.805:333.548]
plot 'sweep.csv' using 'nonopt_e_total_kJ':xtic(1) title 'non-optimal: E_{total} = J_{FC} - dE_{store}', \
     '' using 'e_total_kJ' title 'picked: E_{total}', \
     '' using 'nonopt_e_terminal_kJ' title 'non-optimal: fig 25 terminal measure', \
     '' using 'e_terminal_kJ' title 'picked: fig 25 terminal measure'
set ylabel 'fuel at dE_{store} = 0 [kJ]'
set xlabel 'supercap strings in parallel'
set yrange [689.055:875.235]
plot 'sweep.csv' using 'nonopt_intercept_fuel_kJ':xtic(1) title 'non-optimal (J1711 intercept)', \
     '' using 'fuel_sustain_kJ' title 'picked (charge-corrected)', \
     '' using 'dp_fuel_sustain_kJ' title 'DP optimum', \
     '' using 'ecms_fuel_sustain_kJ' title 'ECMS'
unset multiplot
unset output
