# Fig. E (beyond the paper): the fluctuation in time of each layer's mean streamwise velocity, the
# quantity behind the paper's conjecture on the time-averaged super-diffusion, and the spatial
# correlation of the velocity fluctuations, its "eddies" (see README.md).
# (a) the rms of the layer-mean fluctuation over the wall velocity against height, (b) its
# correlation time in strain, both for the phi 0.55 and 0.57 runs (colour = phi, symbol = g);
# (c) the excess D_xx,ii - D_xx,i it predicts against the measured one, over D_xx,i, for every
# fitted flowing layer of every unsplit run (in colour: the layers of the scalings; grey: the
# others), with the line of equality; (d) the correlation length xi_xx,x of the streamwise
# fluctuations along the flow against height (phi 0.55 and 0.57 runs); (e) xi_xx,x against
# |d grad T / T| for the layers of the scalings of every run; (f) the correlation functions of one
# run, averaged over its layers of the scalings with a strong and a weak gradient.
# Bars: 95% block intervals.
#   gnuplot -c plot.gp <scaling folder>
data = ARG1
here = ARG0[1:strstrt(ARG0, "plot.gp") - 1]
load here . "../common/style.gp"
load data . "/layer_fluctuation.gp"
table = data . "/layer_fluctuation.dat"
correlations = data . "/eddy_correlation.dat"
# Layers that carry the measurement (none in an archive analysed before it existed).
points = n_fluctuation_rows
wanted(k) = near(fluctuation_phi[k], 0.55) || near(fluctuation_phi[k], 0.57)
# What each panel has to draw (gnuplot refuses a plot without a valid point): rows of the
# phi 0.55 and 0.57 runs, layers with both excesses, with xi, with xi among the scalings' layers.
wanted_rows = 0; wanted_eddies = 0; excess_rows = 0; eddies_used = 0
array rows_of_phi[2] = [0, 0]
do for [k = 1:n_fluctuation] {
  if (near(fluctuation_phi[k], 0.55)) { rows_of_phi[1] = rows_of_phi[1] + fluctuation_rows[k] }
  if (near(fluctuation_phi[k], 0.57)) { rows_of_phi[2] = rows_of_phi[2] + fluctuation_rows[k] }
  wanted_rows = wanted_rows + (wanted(k) ? fluctuation_rows[k] : 0)
  wanted_eddies = wanted_eddies + (wanted(k) ? fluctuation_eddies[k] : 0)
  excess_rows = excess_rows + fluctuation_excess[k]
  eddies_used = eddies_used + fluctuation_eddies_used[k]
}
# An empty panel that says why.
empty_panel = 'set label 9 empty_text at graph 0.5, 0.5 center font ",10"; plot [0:1][0:1] NaN notitle; unset label 9'

do for [out = 1:2] {
  if (out == 1) { set terminal pdfcairo size 13in, 8.4in font "Helvetica,11"; set output "figE.pdf" }
  if (out == 2) { set terminal pngcairo size 1560, 1010 font "Helvetica,11"; set output "figE.png" }
  if (points == 0) {
    set title "beyond the paper: the layer-mean velocity's fluctuation in time"
    unset border; unset tics; unset key
    set label 1 "no layer of these runs' analyses holds the layer-mean fluctuation\n(analysed before the measurement existed)" at graph 0.5, 0.5 center
    plot [0:1][0:1] NaN notitle
    unset label 1
  } else {
    set multiplot layout 2, 3 title "beyond the paper: the layer-mean velocity's fluctuation in time, and the eddies"
    set key top left font ",9"
    set xlabel "z / d"
    set title "(a) rms of {/Symbol d}u_l(t)"
    set ylabel "rms({/Symbol d}u_l) / V"
    empty_text = "no layer of the {/Symbol f} 0.55 and 0.57 runs holds the measurement\n(analysed before it existed)"
    if (wanted_rows == 0) { eval empty_panel } else {
    plot for [k = 1:n_fluctuation] table index (k - 1) using 1:(wanted(k) ? $2 : NaN) with linespoints \
         pt g_symbol(fluctuation_g[k]) lc rgb phi_colour(fluctuation_phi[k]) notitle, \
         for [p = 1:2] NaN with points pt 7 lc rgb phi_colour(p == 1 ? 0.55 : 0.57) \
           title (rows_of_phi[p] > 0 ? sprintf("{/Symbol f} %.2f (symbol: g, as in Fig. 3)", p == 1 ? 0.55 : 0.57) : "")
    }
    set title "(b) correlation time of {/Symbol d}u_l"
    set ylabel "{/Symbol g}_{glob} {/Symbol t}_u  (strain)"
    unset key
    if (wanted_rows == 0) { eval empty_panel } else {
    plot for [k = 1:n_fluctuation] table index (k - 1) using 1:(wanted(k) ? $3 : NaN) with linespoints \
         pt g_symbol(fluctuation_g[k]) lc rgb phi_colour(fluctuation_phi[k]) notitle
    }
    set title "(c) D_{xx,ii} - D_{xx,i}: predicted against measured (95% bars)"
    set xlabel "predicted / D_{xx,i}"
    set ylabel "measured / D_{xx,i}"
    set key top left font ",9"
    set size ratio -1
    empty_text = "no fitted layer holds both excesses"
    if (excess_rows == 0) { eval empty_panel } else {
    plot for [k = 1:n_fluctuation] table index (k - 1) using ($10 == 0 ? $6 / $8 : NaN):($4 / $8):($7 / $8):($5 / $8) \
         with xyerrorbars pt g_symbol(fluctuation_g[k]) ps 0.5 lc rgb "#C8C8C8" notitle, \
         for [k = 1:n_fluctuation] table index (k - 1) using ($10 == 1 ? $6 / $8 : NaN):($4 / $8):($7 / $8):($5 / $8) \
         with xyerrorbars pt g_symbol(fluctuation_g[k]) ps 0.7 lc rgb phi_colour(fluctuation_phi[k]) notitle, \
         NaN with points pt 6 lc rgb "#C8C8C8" title "not in the scalings", \
         x with lines dt 2 lc rgb "black" title "equality"
    }
    set size noratio
    set title "(d) correlation length of v'_x along x"
    set xlabel "z / d"
    set ylabel "{/Symbol x}_{xx,x} / d"
    unset key
    empty_text = "no layer of the {/Symbol f} 0.55 and 0.57 runs holds the eddies\n(analysed before they were measured)"
    if (wanted_eddies == 0) { eval empty_panel } else {
    plot for [k = 1:n_fluctuation] table index (k - 1) using 1:(wanted(k) ? $11 : NaN):12 with yerrorlines \
         pt g_symbol(fluctuation_g[k]) lc rgb phi_colour(fluctuation_phi[k]) notitle
    }
    set title "(e) {/Symbol x}_{xx,x} against the temperature gradient (layers of the scalings)"
    set xlabel "|d {/Symbol \321}T / T|"
    empty_text = "no layer of the scalings holds the eddies"
    if (eddies_used == 0) { eval empty_panel } else {
    stats table using ($10 == 1 && $11 == $11 ? abs($9) : NaN) nooutput
    set xrange [0:(STATS_max > 0 ? 1.1 * STATS_max : 1)]
    # The key: one colour per phi the panel draws (0.52 to 0.58; symbol: g, as in Fig. 3).
    array key_phi_e[5] = [0.52, 0.53, 0.55, 0.57, 0.58]
    array drawn_e[5] = [0, 0, 0, 0, 0]
    do for [k = 1:n_fluctuation] { do for [p = 1:5] { if (abs(fluctuation_phi[k] - key_phi_e[p]) < 1e-3) { drawn_e[p] = 1 } } }
    set key top right font ",9"
    plot for [k = 1:n_fluctuation] table index (k - 1) using (abs($9)):($10 == 1 ? $11 : NaN):12 with yerrorbars \
         pt g_symbol(fluctuation_g[k]) ps 0.7 lc rgb phi_colour(fluctuation_phi[k]) notitle, \
         for [p = 1:5] NaN with points pt 7 lc rgb phi_colour(key_phi_e[p]) \
           title (drawn_e[p] ? sprintf("{/Symbol f} %.2f", key_phi_e[p]) : "")
    }
    set title sprintf("(f) c(r) of one run: {/Symbol f} %.2f, g %s", fluctuation_phi[eddy_example > 0 ? eddy_example : 1], \
                      g_label(fluctuation_g[eddy_example > 0 ? eddy_example : 1]))
    set xlabel "separation in the layer's plane, r / d"
    set ylabel "c(r) = <v'_a v'_b> / <v'^2>"
    set xrange [*:*]
    set key top right font ",9"
    set arrow 1 from 0.5, graph 0 to 0.5, graph 1 nohead dt 3 lc rgb "#808080"
    if (eddy_example > 0) {
      plot correlations index (eddy_example - 1) using 1:2 with linespoints pt 7 ps 0.5 lc rgb "#C0392B" title "xx along x, |d{/Symbol \321}T/T| > 0.5", \
           correlations index (eddy_example - 1) using 1:3 with linespoints pt 6 ps 0.5 dt 2 lc rgb "#C0392B" title "xx along x, weaker gradient", \
           correlations index (eddy_example - 1) using 1:4 with linespoints pt 7 ps 0.5 lc rgb "#2874A6" title "xx along y, > 0.5", \
           correlations index (eddy_example - 1) using 1:5 with linespoints pt 6 ps 0.5 dt 2 lc rgb "#2874A6" title "xx along y, weaker", \
           correlations index (eddy_example - 1) using 1:6 with linespoints pt 7 ps 0.5 lc rgb "#7D7D7D" title "yy along y, > 0.5", \
           0 with lines lc rgb "black" notitle
    } else {
      empty_text = "no run of these analyses holds the eddies"
      eval empty_panel
    }
    unset arrow 1
    unset multiplot
  }
}
