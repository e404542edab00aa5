# Written by grainflow; run `gnuplot layers.gp` in this directory to redraw.
set encoding utf8
set terminal pngcairo size 850,480 font 'DejaVu Sans,11'
set output 'layers.png'
set xlabel 'x / D'
set ylabel 'mean ω (1/s)'
set grid
set key outside bottom center horizontal
plot 'layer1.dat' using 1:2 with linespoints pt 7 ps 0.5 lc rgb '#1f77b4' title 'layer 1', 'layer2.dat' using 1:2 with linespoints pt 7 ps 0.5 lc rgb '#d62728' title 'layer 2', 'layer3.dat' using 1:2 with linespoints pt 7 ps 0.5 lc rgb '#2ca02c' title 'layer 3'

unset output
set terminal svg size 850,480 dynamic font 'DejaVu Sans,11'
set output 'layers.svg'
set xlabel 'x / D'
set ylabel 'mean ω (1/s)'
set grid
set key outside bottom center horizontal
plot 'layer1.dat' using 1:2 with linespoints pt 7 ps 0.5 lc rgb '#1f77b4' title 'layer 1', 'layer2.dat' using 1:2 with linespoints pt 7 ps 0.5 lc rgb '#d62728' title 'layer 2', 'layer3.dat' using 1:2 with linespoints pt 7 ps 0.5 lc rgb '#2ca02c' title 'layer 3'

unset output
