# Written by grainflow; run `gnuplot vperp.gp` in this directory to redraw.
set encoding utf8
set terminal pngcairo size 800,480 font 'DejaVu Sans,11'
set output 'vperp.png'
set xlabel 'z (mm)'
set ylabel 'v⊥ / v_p = ⟨|v_z|⟩ / v_p'
set grid
set key outside bottom center horizontal
set yrange [0:*]
plot 'vperp_mu0.4_seed1_v15.dat' using 1:2 with linespoints pt 7 lc rgb '#1f77b4' title 'mu0.4 seed1 v15', 'vperp_mu0.4_seed2_v15.dat' using 1:2 with linespoints pt 7 lc rgb '#d62728' title 'mu0.4 seed2 v15', 'vperp_mu0.4_seed3_v15.dat' using 1:2 with linespoints pt 7 lc rgb '#2ca02c' title 'mu0.4 seed3 v15', 'vperp_mu0.4_seed1_v60.dat' using 1:2 with linespoints pt 7 lc rgb '#9467bd' title 'mu0.4 seed1 v60'

unset output
set terminal svg size 800,480 dynamic font 'DejaVu Sans,11'
set output 'vperp.svg'
set xlabel 'z (mm)'
set ylabel 'v⊥ / v_p = ⟨|v_z|⟩ / v_p'
set grid
set key outside bottom center horizontal
set yrange [0:*]
plot 'vperp_mu0.4_seed1_v15.dat' using 1:2 with linespoints pt 7 lc rgb '#1f77b4' title 'mu0.4 seed1 v15', 'vperp_mu0.4_seed2_v15.dat' using 1:2 with linespoints pt 7 lc rgb '#d62728' title 'mu0.4 seed2 v15', 'vperp_mu0.4_seed3_v15.dat' using 1:2 with linespoints pt 7 lc rgb '#2ca02c' title 'mu0.4 seed3 v15', 'vperp_mu0.4_seed1_v60.dat' using 1:2 with linespoints pt 7 lc rgb '#9467bd' title 'mu0.4 seed1 v60'

unset output
