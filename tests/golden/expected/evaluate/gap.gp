# gap: written by pmopt evaluate; re-run with 'gnuplot gap.gp' here
set terminal pngcairo size 1200,600
set output 'gap.png'
set datafile separator ','
set grid ytics
set style data histogram
set style histogram cluster gap 1
set style fill solid 0.8 border -1
set boxwidth 0.9
set xtics rotate by -40 noenhanced
set ylabel 'charge-corrected fuel above the DP optimum [%]'
set title 'per-cycle gap to the DP (* training cycle)' noenhanced
set key top left noenhanced
plot 'gap.csv' using 4:xtic(2) title 'picked', 'gap.csv' using 5 title 'multiset'
set terminal svg size 1200,600
set output 'gap.svg'
set datafile separator ','
set grid ytics
set style data histogram
set style histogram cluster gap 1
set style fill solid 0.8 border -1
set boxwidth 0.9
set xtics rotate by -40 noenhanced
set ylabel 'charge-corrected fuel above the DP optimum [%]'
set title 'per-cycle gap to the DP (* training cycle)' noenhanced
set key top left noenhanced
plot 'gap.csv' using 4:xtic(2) title 'picked', 'gap.csv' using 5 title 'multiset'
