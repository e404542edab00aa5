# Written by grainflow; run `gnuplot eta.gp` in this directory to redraw.
set encoding utf8
set terminal pngcairo size 900,560 font 'DejaVu Sans,11'
set output 'eta.png'
set xlabel 'x / D'
set ylabel 'y / D'
set size ratio -1
set palette rgb 33,13,10
set cblabel 'η'
set cbrange [0:*]
set object 1 rect from -1,0 to 1,0.4 fc rgb '#888888' fs solid 0.5
plot 'eta.dat' using 1:2:3 with points pt 7 ps 0.45 lc palette notitle

unset output
set terminal svg size 900,560 dynamic font 'DejaVu Sans,11'
set output 'eta.svg'
set xlabel 'x / D'
set ylabel 'y / D'
set size ratio -1
set palette rgb 33,13,10
set cblabel 'η'
set cbrange [0:*]
set object 1 rect from -1,0 to 1,0.4 fc rgb '#888888' fs solid 0.5
plot 'eta.dat' using 1:2:3 with points pt 7 ps 0.45 lc palette notitle

unset output
