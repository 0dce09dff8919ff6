# Fig. 2 of the paper: concave flow at phi ~ 0.55, (a) u_x(z), (b) T(z), (c) phi(z), one curve
# per g from dark blue (smallest) to yellow (largest); the layers used for the diffusion
# analysis (used_for_scalings) are drawn bold.
#   gnuplot -c plot.gp <scaling folder>     writes fig2.pdf and fig2.png in the working directory
data = ARG1
here = ARG0[1:strstrt(ARG0, "plot.gp") - 1]
load here . "../common/style.gp"
load data . "/profiles_fig2.gp"
file = data . "/profiles_fig2.dat"
colour(k) = viridis(n_profiles > 1 ? (k - 1.0) / (n_profiles - 1.0) : 0.0)
bold(y) = column(5) > 0 ? y : NaN

do for [out = 1:2] {
  if (out == 1) { set terminal pdfcairo size 11in, 4in font "Helvetica,11"; set output "fig2.pdf" }
  if (out == 2) { set terminal pngcairo size 1400, 520 font "Helvetica,11"; set output "fig2.png" }
  set multiplot layout 1, 3
  set ylabel "z / d"
  set key top left font ",9"
  do for [panel = 1:3] {
    unset logscale x
    set format x "%g"
    if (panel == 1) { col = 2; set xlabel "u_x  (d / {/Symbol t}_s)"; set title "(a)" }
    if (panel == 2) { col = 3; set xlabel "T  (d^2 / {/Symbol t}_s^2)"; set title "(b)"; set logscale x; set format x "10^{%L}" }
    if (panel == 3) { col = 4; set xlabel "{/Symbol f}"; set title "(c)" }
    plot for [k = 1:n_profiles] file index (k - 1) using col:1 with linespoints lw 1 pt 7 ps 0.4 \
           lc rgb colour(k) title sprintf("g = %.0e", profile_g[k]), \
         for [k = 1:n_profiles] file index (k - 1) using (bold(column(col))):1 with lines lw 4 \
           lc rgb colour(k) notitle
  }
  unset multiplot
}
