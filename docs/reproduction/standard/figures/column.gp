# Written by grainflow; run `gnuplot column.gp` in this directory to redraw.
set encoding utf8
set terminal pngcairo size 700,800 font 'DejaVu Sans,11'
set output 'column.png'
set xlabel 'x (mm)'
set ylabel 'y (mm)'
set grid
set key outside bottom center vertical
plot 'column.dat' using 1:2 with linespoints pt 6 lc rgb '#1f77b4' title 'marked at the start', 'column.dat' using 3:4 with linespoints pt 7 lc rgb '#d62728' title 'the same spheres at the end'

unset output
set terminal svg size 700,800 dynamic font 'DejaVu Sans,11'
set output 'column.svg'
set xlabel 'x (mm)'
set ylabel 'y (mm)'
set grid
set key outside bottom center vertical
plot 'column.dat' using 1:2 with linespoints pt 6 lc rgb '#1f77b4' title 'marked at the start', 'column.dat' using 3:4 with linespoints pt 7 lc rgb '#d62728' title 'the same spheres at the end'

unset output
