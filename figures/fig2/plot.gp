# Fig. 2 of the paper: concave flow at phi ~ 0.55, (a) u_x(z), (b) T(z), (c) phi(z), one curve
# per g from dark blue (smallest) to yellow (largest); the layers used for the diffusion
# analysis (in the scalings) are drawn bold; a run that fails the stationarity rules is dashed.
#   gnuplot -c plot.gp <scaling folder>     writes fig2.pdf and fig2.png in the working directory
data = ARG1
here = ARG0[1:strstrt(ARG0, "plot.gp") - 1]
load here . "../common/style.gp"
load data . "/profiles_fig2.gp"
file = data . "/profiles_fig2.dat"
colour(k) = viridis(n_profiles > 1 ? (k - 1.0) / (n_profiles - 1.0) : 0.0)
bold(y) = column(5) > 0 ? y : NaN

do for [out = 1:2] {
  if (out == 1) { set terminal pdfcairo size 11in, 4.2in font "Helvetica,11"; set output "fig2.pdf" }
  if (out == 2) { set terminal pngcairo size 1400, 540 font "Helvetica,11"; set output "fig2.png" }
  # One legend, in the empty lower right of panel (a) (u > 0 only above the mid-plane).
  set multiplot layout 1, 3 margins 0.06, 0.98, 0.14, 0.92 spacing 0.06
  set ylabel "z / d"
  set key bottom right font ",9" samplen 2
  do for [panel = 1:3] {
    unset logscale x
    set format x "%g"
    set xtics autofreq
    set autoscale x
    if (panel == 1) { col = 2; set xlabel "u_x  (d / {/Symbol t}_s)"; set title "(a)"; set xrange [-0.009:0.009]; set xtics 0.004 }
    if (panel > 1) { unset key }
    if (panel == 2) { col = 3; set xlabel "T  (d^2 / {/Symbol t}_s^2)"; set title "(b)"; set logscale x; set format x "10^{%L}" }
    if (panel == 3) { col = 4; set xlabel "{/Symbol f}"; set title "(c)" }
    plot for [k = 1:n_profiles] file index (k - 1) using col:1 with linespoints lw 1 pt 7 ps 0.4 \
           dt 2-profile_stationary[k] lc rgb colour(k) \
           title sprintf("g = %s%s", g_label(profile_g[k]), profile_stationary[k] ? "" : " (not stationary)"), \
         for [k = 1:n_profiles] file index (k - 1) using (bold(column(col))):1 with lines lw 4 \
           lc rgb colour(k) notitle
  }
  unset multiplot
  set key default
}
