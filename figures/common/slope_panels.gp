# Two panels of the slope claims (paper/methods.md, section 10, "The slope statistic"), loaded by
# diffusivity_panels.gp inside its multiplot when slope_block >= 0 (0: D_yy, 1: D_xx of
# slope_layers.dat): every concave layer's departure from (c) the shear-rate scaling,
# y = ln(D/(gdot d^2 k)), and (d) the temperature scaling, y - x = ln(D/(d sqrt(T)) / its
# reference), against its temperature excess over homogeneous shear x, both less its run's mean
# over its bulk layers. The scaling that holds leaves its cloud flat: y - x = 0 if D follows
# d sqrt(T), y = 0 if it follows gdot d^2. Filled: the bulk layers of the headline (colour: the
# tier's 10 d cells, its 20 d cells, the design study's flows); open grey: the wall-side layers.
load data . "/slope.gp"
b_slope = slope_block == 0 ? slope_yy : slope_xx
b_ci = slope_block == 0 ? slope_yy_ci : slope_xx_ci
component = slope_block == 0 ? "yy" : "xx"
flows_colour(f) = f == 0 ? "#1F77B4" : (f == 1 ? "#000000" : "#D62728")
flows_title(f) = f == 0 ? "bulk layers, 10 d cells" : (f == 1 ? "bulk layers, 20 d cells" : "bulk layers, design flows")
unset logscale y
set format y "%g"
set xrange [*:*]
set yrange [*:*]
# The sets of flows that hold bulk layers: only those get a key entry.
array flows_count[3]
do for [f = 0:2] {
  STATS_sum = 0
  stats [*:*] data . "/slope_layers.dat" index slope_block using ($6 == 0 && $5 == f ? 1 : 0) nooutput
  flows_count[f + 1] = STATS_sum
}
set xlabel "temperature excess x = ln(T^{1/2} / ({/Symbol q}^{1/2} @^{/Symbol \267}{/Symbol g} d)), less the run's mean"
set key inside top left font ",9" samplen 2 spacing 1.0 box opaque
do for [panel = 3:4] {
  if (panel == 3) {
    set title sprintf("(c) D_{%s}: departure from the shear-rate scaling; slope b = %.2f {/Symbol \261} %.2f", component, b_slope, b_ci)
    set ylabel sprintf("y = ln(D_{%s} / (@^{/Symbol \267}{/Symbol g} d^2 k)), less the run's mean", component)
    plot 0 with lines lc rgb "#777777" dt 2 title "D {/Symbol \265} @^{/Symbol \267}{/Symbol g} d^2 (b = 0)", \
         x with lines lc rgb "#777777" dt 1 title "D {/Symbol \265} d T^{1/2} (b = 1)", \
         b_slope * x with lines lc rgb "#000000" lw 2 title "the within-run fit", \
         data . "/slope_layers.dat" index slope_block using 3:($6 == 1 ? $4 : NaN) with points pt 6 ps 0.6 lc rgb "#AAAAAA" title "wall-side layers (not in the fit)", \
         for [f = 0:2] data . "/slope_layers.dat" index slope_block using 3:($6 == 0 && $5 == f ? $4 : NaN) with points pt 7 ps 0.6 lc rgb flows_colour(f) \
           title (flows_count[f + 1] > 0 ? flows_title(f) : "")
  }
  if (panel == 4) {
    set title sprintf("(d) D_{%s}: departure from the temperature scaling; b - 1 = %.2f {/Symbol \261} %.2f", component, b_slope - 1.0, b_ci)
    set ylabel sprintf("y - x = ln(D_{%s} / (d T^{1/2}) / ref.), less the run's mean", component)
    unset key
    plot 0 with lines lc rgb "#777777" dt 1, -x with lines lc rgb "#777777" dt 2, \
         (b_slope - 1.0) * x with lines lc rgb "#000000" lw 2, \
         data . "/slope_layers.dat" index slope_block using 3:($6 == 1 ? $4 - $3 : NaN) with points pt 6 ps 0.6 lc rgb "#AAAAAA", \
         for [f = 0:2] data . "/slope_layers.dat" index slope_block using 3:($6 == 0 && $5 == f ? $4 - $3 : NaN) with points pt 7 ps 0.6 lc rgb flows_colour(f)
  }
}
