# Fig. 1 of the paper: (a) homogeneous shear and (b) concave flow, cell height 20 d, particles
# coloured by the streamwise velocity from dark blue (leftwards) to yellow (rightwards).
#   gnuplot -c plot.gp <scaling folder>     reads snapshot_homogeneous.dat, snapshot_concave.dat
data = ARG1
here = ARG0[1:strstrt(ARG0, "plot.gp") - 1]
load here . "../common/style.gp"
set view 75, 30, 1, 1.3
set view equal xyz
set xyplane 0
unset border
unset tics
set cblabel "v_x  (d / {/Symbol t}_s)"
do for [out = 1:2] {
  if (out == 1) { set terminal pdfcairo size 9in, 6in font "Helvetica,11"; set output "fig1.pdf" }
  if (out == 2) { set terminal pngcairo size 1200, 800 font "Helvetica,11"; set output "fig1.png" }
  set multiplot layout 1, 2
  do for [panel = 1:2] {
    file = data . (panel == 1 ? "/snapshot_homogeneous.dat" : "/snapshot_concave.dat")
    set title (panel == 1 ? "(a) homogeneous shear" : "(b) concave flow")
    stats file using 5 nooutput
    vmax = abs(STATS_max) > abs(STATS_min) ? abs(STATS_max) : abs(STATS_min)
    set cbrange [-vmax:vmax]
    # Point size in proportion to the diameter.
    splot file using 1:2:3:(0.9 * $4):5 with points pt 7 ps variable lc palette notitle
  }
  unset multiplot
}
