# Written by grainflow; run `gnuplot surface.gp` in this directory to redraw.
set encoding utf8
set terminal pngcairo size 850,450 font 'DejaVu Sans,11'
set output 'surface.png'
set xlabel 'x (mm)'
set ylabel 'free surface: highest sphere top (mm)'
set grid
set key outside bottom center horizontal
set arrow from -7.5, graph 0 to -7.5, graph 1 nohead dt 3
set arrow from 7.5, graph 0 to 7.5, graph 1 nohead dt 3
plot 'surface.dat' using 1:2 with steps lc rgb '#1f77b4' title 'start', 'surface.dat' using 1:3 with steps lc rgb '#d62728' title 'end (Y = 6.00036 mm)'

unset output
set terminal svg size 850,450 dynamic font 'DejaVu Sans,11'
set output 'surface.svg'
set xlabel 'x (mm)'
set ylabel 'free surface: highest sphere top (mm)'
set grid
set key outside bottom center horizontal
set arrow from -7.5, graph 0 to -7.5, graph 1 nohead dt 3
set arrow from 7.5, graph 0 to 7.5, graph 1 nohead dt 3
plot 'surface.dat' using 1:2 with steps lc rgb '#1f77b4' title 'start', 'surface.dat' using 1:3 with steps lc rgb '#d62728' title 'end (Y = 6.00036 mm)'

unset output
