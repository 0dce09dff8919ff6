# Fig. B (the reproduction's own): what the verdicts of Figs. 3 and 4 rest on.
#   gnuplot -c plot.gp <scaling folder>     writes figB.pdf and figB.png in the working directory
# (a), (b) the size study: homogeneous D_yy and D_xx over gdot d^2 against 1/L, whole cell (filled)
# and layer pieces over the concave layers' median window (open), phi 0.55 and 0.57;
# (c) the g -> 0 meeting point: ln(D/D_ref) of the centre layers of the concave geometry at g = 0
# against each homogeneous reference, D_yy (circles) and D_xx (squares) over gdot d^2;
# (d) the paper's cross-section: per concave case run in the 20 x 20 x 20 d cell, the mean over its
# flowing layers not next to a wall of ln(D(20 d)/D(10 d)) against its 10 x 10 x 20 d twin, D_yy
# (circles) and D_xx (squares), with 95% intervals (cross_section_summary.dat).
data = ARG1
here = ARG0[1:strstrt(ARG0, "plot.gp") - 1]
load here . "../common/style.gp"
load data . "/size_study.gp"
load data . "/g0_offsets.gp"
load data . "/cross_section.gp"
run_colour(k) = word("#1F77B4 #D62728 #2CA02C #9467BD #FF7F0E #8C564B #E377C2 #17BECF", (k - 1) % 8 + 1)
ratio_ci(a, ca, b, cb) = sqrt((ca / a)**2 + (cb / b)**2)
do for [out = 1:2] {
  if (out == 1) { set terminal pdfcairo size 11in, 8in font "Helvetica,11"; set output "figB.pdf" }
  if (out == 2) { set terminal pngcairo size 1400, 1020 font "Helvetica,11"; set output "figB.png" }
  set multiplot layout 2, 2 margins 0.07, 0.97, 0.07, 0.95 spacing 0.09, 0.11
  # (a) and (b): against 1/L
  set xlabel "1 / L (d^{-1})"
  set xrange [0.0:0.11]
  set autoscale y
  set key vertical maxrows auto top right font ",9"
  do for [panel = 1:2] {
    if (panel == 1) { wc = 5; lp = 11; set ylabel "D_{yy} / ({@^{/Symbol \267}{/Symbol g}} d^2)"; set title "(a) size of the homogeneous cube: D_{yy}" }
    if (panel == 2) { wc = 7; lp = 13; set ylabel "D_{xx} / ({@^{/Symbol \267}{/Symbol g}} d^2)"; set title "(b) size of the homogeneous cube: D_{xx}" }
    plot for [k = 1:n_size] data . "/size_study.dat" index (k - 1) using 2:wc:(column(wc + 1)) with yerrorlines pt 7 ps 1.0 lc rgb phi_colour(size_phi[k]) title sprintf("{/Symbol f} %.2f, whole cell", size_phi[k]), \
         for [k = 1:n_size] data . "/size_study.dat" index (k - 1) using 2:lp:(column(lp + 1)) with yerrorlines pt 6 ps 1.0 dt 2 lc rgb phi_colour(size_phi[k]) title sprintf("{/Symbol f} %.2f, layer pieces", size_phi[k])
  }
  # (c): the g = 0 runs against the references
  set title "(c) concave geometry at g = 0, centre layers, against each reference"
  set xlabel "reference"
  set ylabel "ln(D / D_{ref})"
  set xrange [0.5:4.5]
  set xtics ("wc10" 1, "wc20" 2, "lfl10" 3, "lfl20" 4)
  set autoscale y
  set key vertical maxrows auto bottom left font ",9" title "circles D_{yy}, squares D_{xx}"
  plot 0 with lines lc rgb "#999999" notitle, \
       for [k = 1:n_g0] data . "/g0_offsets.dat" index (k - 1) using ($1 - 0.25 + 0.5 * k / (n_g0 + 1)):2:3 with yerrorbars pt 7 ps 1.0 lc rgb run_colour(k) title g0_run[k] noenhanced, \
       for [k = 1:n_g0] data . "/g0_offsets.dat" index (k - 1) using ($1 - 0.25 + 0.5 * k / (n_g0 + 1) + 0.03):4:5 with yerrorbars pt 5 ps 0.8 lc rgb run_colour(k) notitle
  unset xtics
  set key notitle
  set xtics
  # (d): 20 d against 10 d, one mean per case and component
  set title "(d) concave cases, 20 x 20 x 20 d cell against 10 x 10 x 20 d: mean over the layers"
  set xlabel ""
  set ylabel "mean ln(D(20 d) / D(10 d))"
  set xrange [0.4:n_cross + 0.6]
  set autoscale y
  set xtics rotate by -30 font ",9" noenhanced
  set key top left horizontal font ",9"
  plot 0 with lines lc rgb "#999999" notitle, \
       data . "/cross_section_summary.dat" using ($1 - 0.12):2:3:xtic(7) with yerrorbars pt 7 ps 1.2 lc rgb "#1F77B4" title "D_{yy}", \
       data . "/cross_section_summary.dat" using ($1 + 0.12):4:5 with yerrorbars pt 5 ps 1.1 lc rgb "#D62728" title "D_{xx} (instantaneous)"
  set xtics norotate
  unset multiplot
}
