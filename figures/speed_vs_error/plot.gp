# Speed against error: relative deviation from the reference run against the cost of the run.
#   gnuplot -c plot.gp <speed_vs_error.dat>   writes speed_vs_error.pdf and .png in the working directory
# Columns of the table (granular-analysis speed-error): 1 index, 2 name, 11 cost relative to the reference,
# 12/13 T and its ci95, 14/15 p, 16/17 D_yy, 18/19 D_xx (relative deviations).
data = ARG1
set datafile commentschars "#"
# One column per run (table order), its cost under its name: runs of nearly equal cost stay
# apart, and the labels never cover the data.
stats data using 1 nooutput
nrun = STATS_records
set xrange [-0.6:nrun - 0.4]
set xtics scale 0 font ",8" rotate by 25 right
set autoscale yfix
set offsets 0, 0, graph 0.05, graph 0.05
set xlabel "run (below its name: cost in particle-steps relative to the reference run)"
set ylabel "deviation from the reference (%)"
set grid ytics lc rgb "#dddddd"
set key outside top center horizontal box opaque
set bmargin 6
tol = 5
# Run names carry underscores, which enhanced text would take for subscripts: shown as hyphens.
esc(s) = strstrt(s, "_") ? s[1:strstrt(s, "_") - 1] . "-" . esc(s[strstrt(s, "_") + 1:]) : s
tic(name, cost) = esc(name) . "\n" . sprintf("%.3g", cost)
set style fill transparent solid 0.15 noborder
set terminal pdfcairo size 11in, 4.5in font "Helvetica,10"
set output "speed_vs_error.pdf"
do for [out = 1:2] {
  if (out == 2) {
    set terminal pngcairo size 1400, 580 font "Helvetica,10"
    set output "speed_vs_error.png"
  }
  set multiplot layout 1, 2
  set title "(a) temperature and pressure"
  plot tol with filledcurves y1 = -tol lc rgb "#2ca02c" title "within 5 %", \
       data using ($1 - 0.12):(100 * $12):(100 * $13) with yerrorbars pt 7 ps 0.8 lc rgb "#d62728" title "T/({/Symbol g}@^{/Symbol \267} d)^2", \
       data using ($1 + 0.12):(100 * $14):(100 * $15):xticlabels(tic(stringcolumn(2), $11)) with yerrorbars pt 5 ps 0.8 lc rgb "#1f77b4" title "p/({/Symbol g}@^{/Symbol \267}^2 d^2)"
  set title "(b) diffusivities"
  plot tol with filledcurves y1 = -tol lc rgb "#2ca02c" title "within 5 %", \
       data using ($1 - 0.12):(100 * $16):(100 * $17) with yerrorbars pt 9 ps 0.9 lc rgb "#9467bd" title "D_{yy}/({/Symbol g}@^{/Symbol \267} d^2)", \
       data using ($1 + 0.12):(100 * $18):(100 * $19):xticlabels(tic(stringcolumn(2), $11)) with yerrorbars pt 11 ps 0.9 lc rgb "#ff7f0e" title "D_{xx}/({/Symbol g}@^{/Symbol \267} d^2)"
  unset multiplot
}
