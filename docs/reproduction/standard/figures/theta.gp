# Written by grainflow; run `gnuplot theta.gp` in this directory to redraw.
set encoding utf8
set terminal pngcairo size 850,520 font 'DejaVu Sans,11'
set output 'theta.png'
set xlabel 'punch penetration Y (mm)'
set ylabel 'stagnation-zone base angle θ (deg)'
set grid
set key outside bottom center horizontal
set yrange [0:*]
plot 'theta_mu0.2.dat' using 1:2:3 with yerrorlines pt 7 lc rgb '#1f77b4' title 'μ = 0.2 (1 seed)', \
     11.3099 with lines dt 2 lw 2 lc rgb '#1f77b4' title 'tan^{-1} 0.2', \
     'theta_mu0.4.dat' using 1:2:3 with yerrorlines pt 7 lc rgb '#d62728' title 'μ = 0.4 (3 seeds)', \
     21.8014 with lines dt 2 lw 2 lc rgb '#d62728' title 'tan^{-1} 0.4', \
     'theta_mu0.8.dat' using 1:2:3 with yerrorlines pt 7 lc rgb '#2ca02c' title 'μ = 0.8 (1 seed)', \
     38.6598 with lines dt 2 lw 2 lc rgb '#2ca02c' title 'tan^{-1} 0.8'

unset output
set terminal svg size 850,520 dynamic font 'DejaVu Sans,11'
set output 'theta.svg'
set xlabel 'punch penetration Y (mm)'
set ylabel 'stagnation-zone base angle θ (deg)'
set grid
set key outside bottom center horizontal
set yrange [0:*]
plot 'theta_mu0.2.dat' using 1:2:3 with yerrorlines pt 7 lc rgb '#1f77b4' title 'μ = 0.2 (1 seed)', \
     11.3099 with lines dt 2 lw 2 lc rgb '#1f77b4' title 'tan^{-1} 0.2', \
     'theta_mu0.4.dat' using 1:2:3 with yerrorlines pt 7 lc rgb '#d62728' title 'μ = 0.4 (3 seeds)', \
     21.8014 with lines dt 2 lw 2 lc rgb '#d62728' title 'tan^{-1} 0.4', \
     'theta_mu0.8.dat' using 1:2:3 with yerrorlines pt 7 lc rgb '#2ca02c' title 'μ = 0.8 (1 seed)', \
     38.6598 with lines dt 2 lw 2 lc rgb '#2ca02c' title 'tan^{-1} 0.8'

unset output
