# Two panels, (a) D_yy and (b) D_xx against phi, as Figs. 3 and 4 of the paper; the caller sets
# data (the scaling folder), scaling_label, hom_yy / hom_xx and con_yy / con_xx (value columns of
# homogeneous.dat and concave.dat, the ci95 is the next column), kinetic_theory (0 or 1) and
# y_range ("[lo:hi]").
# Concave layers whose 95% interval is below 30% of the value are drawn in full with their
# interval; the others faded, without a bar (they enter the statistics with their own weight, but
# the eye cannot read a trend from them). Bars: the 95% interval drawn symmetric in log,
# y/(1 + r) to y (1 + r) with r = ci95/y, so that none runs off the axis.
load data . "/concave_cases.gp"
# The homogeneous references (reference_curves.dat, written by granular-analysis scaling): the
# whole cell of the 10 d cubes is drawn from homogeneous.dat (squares); the 20 d cubes (the
# paper's cell) as filled circles; the like-for-like curves (the layer code on the homogeneous
# runs, over the concave layers' median window of rescaled lags) as lines; the 20 d curve at the
# level of the g = 0 concave geometry dotted. ref_yy / ref_xx: their value columns.
n_references = 0
if (strlen(system("ls " . data . "/reference_curves.gp 2>/dev/null")) > 0) { load data . "/reference_curves.gp" }
# The layers of the concave runs in the paper's 20 x 20 x 20 d cell (resolved tier), the ones the
# verdicts of Figs. 3 and 4 are decided on: black open circles, the precise ones with their bars.
n_cases_L20 = 0
if (strlen(system("ls " . data . "/concave_L20_cases.gp 2>/dev/null")) > 0) { load data . "/concave_L20_cases.gp" }
lo(y, ci) = y / (1.0 + ci / y)
hi(y, ci) = y * (1.0 + ci / y)
precise(y, ci) = ci / y < 0.3
faded = "#C8C8C8"
set xlabel "{/Symbol f}"
set logscale y
set format y "10^{%L}"
set xrange [0.46:0.60]
eval "set yrange " . y_range
set grid ytics mytics lc rgb "#EEEEEE"
# The legend lives in the right-hand margin of the page, outside both panels.
set key at screen 0.995, 0.93 right top vertical font ",9" spacing 1.05 samplen 2
# With the slope panels (c) and (d) below (slope_block >= 0 and slope_layers.dat present), two rows.
if (!exists("slope_block")) { slope_block = -1 }
if (slope_block >= 0 && strlen(system("ls " . data . "/slope.gp 2>/dev/null")) == 0) { slope_block = -1 }
if (slope_block >= 0) {
  set key at screen 0.995, 0.96 right top vertical font ",9" spacing 1.05 samplen 2
  set multiplot layout 2, 2 margins 0.07, 0.79, 0.07, 0.95 spacing 0.07, 0.11
} else {
  set multiplot layout 1, 2 margins 0.07, 0.79, 0.13, 0.90 spacing 0.07
}
hom_points = 'data . "/homogeneous.dat" using 1:hom:(lo(column(hom), column(hom + 1))):(hi(column(hom), column(hom + 1))) with yerrorbars lc rgb homogeneous_colour pt homogeneous_symbol ps 1.1 title (headline_ref > 0 ? "homogeneous shear, whole 10 d cube (an alternative reference)" : "homogeneous shear, whole 10 d cube (the reference of the verdicts)")'
con_precise = 'for [k = 1:n_cases] data . "/concave.dat" index (k - 1) using 2:(precise(column(con), column(con + 1)) ? column(con) : NaN):(lo(column(con), column(con + 1))):(hi(column(con), column(con + 1))) with yerrorbars lc rgb phi_colour(case_phi[k]) pt g_symbol(case_g[k]) ps 0.9 lw 1 notitle'
# The key of the concave layers: colour = phi, symbol = g (every case keeps both).
array key_phis[3] = [0.53, 0.55, 0.57]
array key_gs[6] = [1e-7, 1e-6, 2e-6, 3e-6, 5e-6, 1e-5]
key_phi = 'for [i = 1:3] NaN with points pt 7 ps 1 lc rgb phi_colour(key_phis[i]) title sprintf("concave layers, {/Symbol f} %.2f", key_phis[i])'
key_g = 'for [i = 1:6] NaN with points pt g_symbol(key_gs[i]) ps 1 lc rgb "black" title sprintf("g = %s", g_label(key_gs[i]))'
con_faded = 'for [k = 1:n_cases] data . "/concave.dat" index (k - 1) using 2:(precise(column(con), column(con + 1)) ? NaN : column(con)) with points lc rgb faded pt g_symbol(case_g[k]) ps 0.7 notitle'
# Only the verdicts' reference is drawn as a line (the like-for-like curve of the 20 d cube, else
# of the 10 d cube); the whole 10 d cube is the squares, the other references are in Fig. B.
headline_ref = 0
do for [k = 1:n_references] { if (reference_id[k] eq "lfl10" && headline_ref == 0) { headline_ref = k } }
do for [k = 1:n_references] { if (reference_id[k] eq "lfl20") { headline_ref = k } }
ref_lines = 'for [k = headline_ref:headline_ref] data . "/reference_curves.dat" index (k - 1) using 1:(column(ref)) with lines lw 2.5 dt 1 lc rgb "black" title ("reference of the verdicts: homogeneous shear, layer code, " . (reference_id[k] eq "lfl20" ? "20 d" : "10 d") . " cube")'
con_L20 = 'for [k = 1:n_cases_L20] data . "/concave_L20.dat" index (k - 1) using 2:(precise(column(con), column(con + 1)) ? column(con) : NaN):(lo(column(con), column(con + 1))):(hi(column(con), column(con + 1))) with yerrorbars lc rgb "black" pt 6 ps 0.8 lw 0.8 title (k == 1 ? sprintf("concave, 20 x 20 x 20 d cell (%d cases)", n_cases_L20) : "")'
theory = 'data . "/kinetic_theory.dat" using 1:4 with lines dt 1 lw 1.5 lc rgb "black" title "kinetic theory, Torquato g_0", data . "/kinetic_theory.dat" using 1:2 with lines dt 2 lw 1.5 lc rgb "black" title "kinetic theory, Carnahan-Starling g_0", data . "/kinetic_theory.dat" using 1:3 with lines dt 3 lw 1.5 lc rgb "black" title "kinetic theory, g_0 divergent at 0.587"'
do for [panel = 1:2] {
  if (panel == 1) { hom = hom_yy; con = con_yy; ref = ref_yy; set ylabel "D_{yy} / " . scaling_label; set title "(a)" }
  if (panel == 2) { hom = hom_xx; con = con_xx; ref = ref_xx; set ylabel "D_{xx} / " . scaling_label; set title "(b)"; unset key }
  # The layers, the 20 d cells' layers and the verdicts' reference where the tier has them, the
  # homogeneous points, kinetic theory (Fig. 4), the key.
  layers = "@con_faded, @con_precise" . (headline_ref > 0 && n_cases_L20 > 0 ? ", @con_L20" : "")
  eval "plot " . layers . ", @hom_points" . (headline_ref > 0 ? ", @ref_lines" : "") . \
       (kinetic_theory ? ", @theory" : "") . ", @key_phi, @key_g"
}
if (slope_block >= 0) {
  load here . "../common/slope_panels.gp"
  set logscale y
  set format y "10^{%L}"
}
# Fig. 4 (e), below the key: homogeneous D_yy measured over kinetic theory for the three g0
# (kt_ratio.dat), the ratio the claim kinetic_theory_ratio decides (the paper: about 3).
if (kinetic_theory && strlen(system("ls " . data . "/kt_ratio.dat 2>/dev/null")) > 0) {
  set lmargin at screen 0.845
  set rmargin at screen 0.99
  set bmargin at screen 0.08
  set tmargin at screen 0.40
  unset logscale
  set format y "%g"
  set logscale y
  set yrange [1:20]
  set ytics (1, 2, 3, 5, 10, 20)
  set xrange [0.48:0.6]
  set xtics 0.04 font ",8"
  set title "(e) D_{yy}: measured / kinetic theory" font ",9"
  set xlabel "{/Symbol f}" font ",9"
  set ylabel ""
  set key top left font ",8" samplen 1.5
  plot data . "/kt_ratio.dat" using 1:6:7 with yerrorlines pt 7 ps 0.6 lw 1.5 dt 1 lc rgb "black" title "Torquato", \
       data . "/kt_ratio.dat" using 1:2:3 with yerrorlines pt 5 ps 0.5 lw 1.5 dt 2 lc rgb "black" title "C-S", \
       data . "/kt_ratio.dat" using 1:4:5 with yerrorlines pt 9 ps 0.6 lw 1.5 dt 3 lc rgb "black" title "diverging", \
       3 with lines lc rgb "#999999" dt 4 title "3"
  set ytics autofreq
  set xtics autofreq font ""
  set title font ""
  set xlabel font ""
  set autoscale xy
  set lmargin -1
  set rmargin -1
  set bmargin -1
  set tmargin -1
}
unset multiplot
set key default
