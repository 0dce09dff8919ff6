# Fig. D (the reproduction's own): the design study of the slope claims (README.md).
#   gnuplot -c plot.gp <scaling folder>     writes figD.pdf and figD.png in the working directory
# (a)-(c) the temperature excess x = 1/2 ln(T / (theta(phi) gdot^2 d^2)) of each pilot's bulk layers
# against the height (z - z0) / (H/2), one panel per flow height, colour by phi, filled symbols for
# the candidates the rule chose; (d) the predicted probability that the slope's interval is decided
# against the number of new flows, if b were 0 or 1 (solid) and at the present estimate (dashed).
data = ARG1
here = ARG0[1:strstrt(ARG0, "plot.gp") - 1]
load here . "../common/style.gp"
load data . "/design.gp"
height(k) = (strstrt(design_name[k], "_H16_") > 0) ? 16 : ((strstrt(design_name[k], "_H24_") > 0) ? 24 : 32)
phi_of(k) = (strstrt(design_name[k], "phi520") > 0) ? 0.52 : ((strstrt(design_name[k], "phi550") > 0) ? 0.55 : 0.58)
g_of(k) = (strstrt(design_name[k], "g1e-06") > 0) ? 1 : ((strstrt(design_name[k], "g3e-06") > 0) ? 2 : 3)
dash_of(k) = g_of(k)
design_colour(phi) = abs(phi - 0.52) < 1e-3 ? "#8E44AD" : abs(phi - 0.55) < 1e-3 ? "#16A085" : "#E67E22"
do for [out = 1:2] {
  if (out == 1) { set terminal pdfcairo size 11in, 8in font "Helvetica,11"; set output "figD.pdf" }
  if (out == 2) { set terminal pngcairo size 1400, 1020 font "Helvetica,11"; set output "figD.png" }
  set multiplot layout 2, 2 margins 0.07, 0.97, 0.07, 0.93 spacing 0.09, 0.12
  set xlabel "(z - z_0) / (H/2)"
  set ylabel "x = ln(T^{1/2} / ({/Symbol q}^{1/2} {@^{/Symbol \267}{/Symbol g}} d))"
  set xrange [-1:1]
  set autoscale y
  # Each panel's key in a band kept free below its curves; what colour, line and fill mean, once
  # at the top of the page.
  set key inside bottom center horizontal maxrows 2 font ",8" samplen 2 title "" box opaque
  set offsets 0, 0, 0, graph 0.3
  set label 99 "colour: {/Symbol f}; line: g = 10^{-6} (solid), 3{/Symbol \264}10^{-6} (dashed), 10^{-5} (dotted); filled symbols: the candidates the rule chose" at screen 0.5, 0.985 center font ",10"
  do for [H in "16 24 32"] {
    set title sprintf("(%s) the pilots' temperature excess in the bulk layers, H = %s d", H eq "16" ? "a" : (H eq "24" ? "b" : "c"), H)
    plot 0 with lines lc rgb "#999999" notitle, \
         for [k = 1:n_design] data . "/design_x.dat" index (k - 1) \
           using 1:(height(k) == int(H) && !design_split[k] ? $2 : NaN) with linespoints \
           pt (design_chosen[k] > 0 ? 7 : 6) ps 0.9 dt dash_of(k) lc rgb design_colour(phi_of(k)) \
           title (height(k) == int(H) && !design_split[k] ? sprintf("{/Symbol f} %.2f, g %s", phi_of(k), word("1e-6 3e-6 1e-5", g_of(k))) : "")
  }
  set title "(d) predicted probability that the slope's 95% interval is decided"
  set xlabel "new flows"
  set ylabel "predicted probability"
  set xrange [0:*]
  set yrange [0:1.05]
  unset label 99
  set key default
  set offsets 0, 0, 0, 0
  set key at graph 0.98, 0.62 right top font ",9" title "" box opaque
  plot 0.8 with lines lc rgb "#999999" dt 2 title "80%", \
       data . "/design_power.dat" using 1:3 with lines lw 2 lc rgb "#1F77B4" title "D_{yy}, if b = 0 or 1", \
       data . "/design_power.dat" using 1:4 with lines lw 2 lc rgb "#D62728" title "D_{xx}, if b = 0 or 1", \
       data . "/design_power.dat" using 1:5 with lines lw 1.5 dt 2 lc rgb "#1F77B4" title "D_{yy}, at the present estimate", \
       data . "/design_power.dat" using 1:6 with lines lw 1.5 dt 2 lc rgb "#D62728" title "D_{xx}, at the present estimate"
  unset multiplot
}
