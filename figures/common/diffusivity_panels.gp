# Two panels, (a) D_yy and (b) D_xx against phi, as Figs. 3 and 4 of the paper; the caller sets
# data (the scaling folder), scaling_label, hom_yy / hom_xx and con_yy / con_xx (value columns of
# homogeneous.dat and concave.dat, the ci95 is the next column) and kinetic_theory (0 or 1).
load data . "/concave_cases.gp"
set multiplot layout 1, 2
set xlabel "{/Symbol f}"
set logscale y
set format y "10^{%L}"
set xrange [0.28:0.6]
points = 'data . "/homogeneous.dat" using 1:hom:(column(hom + 1)) with yerrorbars lc rgb homogeneous_colour pt homogeneous_symbol ps 1.0 title "homogeneous shear", for [k = 1:n_cases] data . "/concave.dat" index (k - 1) using 2:con:(column(con + 1)) with yerrorbars lc rgb phi_colour(case_phi[k]) pt g_symbol(case_g[k]) ps 0.9 title sprintf("{/Symbol f} %.2f, g %.0e", case_phi[k], case_g[k])'
theory = 'data . "/kinetic_theory.dat" using 1:2 with lines dt 2 lw 1.5 lc rgb "black" title "kinetic theory, Carnahan-Starling g_0", data . "/kinetic_theory.dat" using 1:3 with lines dt 3 lw 1.5 lc rgb "black" title "kinetic theory, g_0 diverging at {/Symbol f}_c = 0.587"'
do for [panel = 1:2] {
  # One legend, in the empty low-phi part of panel (a); panel (b) uses the same symbols.
  if (panel == 1) { hom = hom_yy; con = con_yy; set ylabel "D_{yy} / " . scaling_label; set title "(a)"; set key top left font ",9" spacing 1.1 }
  if (panel == 2) { hom = hom_xx; con = con_xx; set ylabel "D_{xx} / " . scaling_label; set title "(b) symbols as in (a)"; unset key }
  if (kinetic_theory) { plot @points, @theory } else { plot @points }
}
unset multiplot
