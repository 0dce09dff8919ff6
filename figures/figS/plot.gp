# Supplementary analysis of the paper: layer MSDs of one concave run against the rescaled lag
# tau = lag sqrt(T)/d, (a) transverse, (b) streamwise with the instantaneous (solid) and the
# time-averaged (dashed) mean-flow correction, colour = layer height; (c) alpha(z) of that run,
# with the layer-mean-only correction as a grey diagnostic; (d) alpha_xx against d grad(T)/T for
# the layers of the scalings of every stationary run, where super-diffusion shows.
#   gnuplot -c plot.gp <scaling folder> <run folder> <phi_mean> <g>
data = ARG1
run = ARG2
eval "case_phi_wanted = " . ARG3
eval "case_g_wanted = " . ARG4
here = ARG0[1:strstrt(ARG0, "plot.gp") - 1]
load here . "../common/style.gp"
load data . "/alpha_layers.gp"
msd = run . "/msd_layers.dat"
alpha = data . "/alpha_layers.dat"
stats msd using 1 nooutput
n_layers = STATS_blocks
block = 0
do for [k = 1:n_alpha] { if (near(alpha_phi[k], case_phi_wanted) && near(alpha_g[k], case_g_wanted)) { block = k } }
# Each layer's fitted lags (alpha_layers.dat columns 12-13, by layer index int(z) + 1): panels (a)
# and (b) draw the MSD thick over them.
array fit_lo[400]
array fit_hi[400]
do for [i = 1:400] { fit_lo[i] = NaN; fit_hi[i] = NaN }
if (block > 0) { stats alpha index (block - 1) using (zi = int($1) + 1, fit_lo[zi] = $12, fit_hi[zi] = $13, 0) nooutput }
fitted(z, tau, y) = (tau >= fit_lo[int(z) + 1] && tau <= fit_hi[int(z) + 1]) ? y : NaN

do for [out = 1:2] {
  if (out == 1) { set terminal pdfcairo size 10in, 8in font "Helvetica,11"; set output "figS.pdf" }
  if (out == 2) { set terminal pngcairo size 1300, 1040 font "Helvetica,11"; set output "figS.png" }
  set multiplot layout 2, 2 margins 0.07, 0.92, 0.07, 0.92 spacing 0.1, 0.1 title sprintf("concave flow, {/Symbol f} = %.2f, g = %.0e", case_phi_wanted, case_g_wanted)
  set logscale xy
  set format y "10^{%L}"
  set xlabel "{/Symbol D}t T^{1/2} / d"
  set cblabel "layer height z / d"
  set key top left font ",9"
  unset colorbox
  set title "(a) thick: each layer's fitted lags"
  set ylabel "<{/Symbol D}y^2> / d^2"
  plot for [l = 0:n_layers - 1] msd index l using 3:6:1 with lines lc palette notitle, \
       for [l = 0:n_layers - 1] msd index l using 3:(fitted($1, $3, $6)):1 with lines lw 4 lc palette notitle, \
       x * x / 10 with lines dt 3 lc rgb "grey" title "slope 2", x / 5 with lines dt 2 lc rgb "black" title "slope 1"
  set colorbox vertical user origin graph 1.03, graph 0.0 size character 1.5, graph 1.0
  set title "(b) solid: instantaneous, dashed: time-averaged mean flow; thick: fitted lags"
  set ylabel "<{/Symbol D}x^2> / d^2"
  plot for [l = 0:n_layers - 1] msd index l using 3:4:1 with lines lc palette notitle, \
       for [l = 0:n_layers - 1] msd index l using 3:5:1 with lines dt 2 lc palette notitle, \
       for [l = 0:n_layers - 1] msd index l using 3:(fitted($1, $3, $4)):1 with lines lw 4 lc palette notitle, \
       x / 5 with lines dt 2 lc rgb "black" title "slope 1"
  unset logscale
  set format y "%g"
  unset colorbox
  set title "(c) bars: 95% block intervals"
  set xlabel "z / d"
  set ylabel "{/Symbol a}"
  set key top center font ",9"
  set yrange [0.6:1.8]
  if (block > 0) {
    plot alpha index (block - 1) using 1:10 with linespoints pt 2 dt 3 lc rgb "#A0A0A0" title "xx, layer mean only (diagnostic)", \
         alpha index (block - 1) using 1:2:3 with yerrorlines pt 7 lw 1.5 lc rgb "#33638D" title "xx, instantaneous mean flow", \
         alpha index (block - 1) using 1:4:5 with yerrorlines pt 6 dt 2 lc rgb "#B5367A" title "xx, time-averaged mean flow", \
         alpha index (block - 1) using 1:6:7 with yerrorlines pt 5 lc rgb "#21908C" title "yy", \
         1 with lines lc rgb "black" dt 3 notitle
  } else {
    plot NaN title "no alpha for this run"
  }
  set xlabel "|d {/Symbol \321}T / T|"
  set key top left
  set title "(d) layers of the scalings, every stationary run"
  set xrange [0:1]
  plot alpha using (abs($8)):($9 > 0 ? $2 : NaN) with points pt 7 ps 0.6 lc rgb "#33638D" title "xx, instantaneous", \
       alpha using (abs($8)):($9 > 0 ? $4 : NaN) with points pt 6 ps 0.6 lc rgb "#B5367A" title "xx, time-averaged", \
       1 with lines lc rgb "black" dt 3 notitle
  set autoscale xy
  unset multiplot
}
