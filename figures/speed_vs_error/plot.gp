# Speed against error: relative deviation from the reference run against the cost of the run.
#   gnuplot -c plot.gp <speed_vs_error.dat>   writes speed_vs_error.pdf and .png in the working directory
# Columns of the table (granular-analysis speed-error): 2 name, 11 cost relative to the reference,
# 12/13 T and its ci95, 14/15 p, 16/17 D_yy, 18/19 D_xx (relative deviations).
data = ARG1
set datafile commentschars "#"
set logscale x
set xrange [0.01:1.5]
set xlabel "cost (particle-steps) relative to the reference run"
set ylabel "deviation from the reference (%)"
set grid ytics lc rgb "#dddddd"
set key top left box opaque
tol = 5
# Run names carry underscores, which enhanced text would take for subscripts: shown as hyphens.
esc(s) = strstrt(s, "_") ? s[1:strstrt(s, "_") - 1] . "-" . esc(s[strstrt(s, "_") + 1:]) : s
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
  plot [0.01:1.5] [-40:40] \
       tol with filledcurves y1 = -tol lc rgb "#2ca02c" title "within 5 %", \
       data using ($11 * 0.96):(100 * $12):(100 * $13) with yerrorbars pt 7 ps 0.7 lc rgb "#d62728" title "T/({/Symbol g}@^{/Symbol \267} d)^2", \
       data using ($11 * 1.04):(100 * $14):(100 * $15) with yerrorbars pt 5 ps 0.7 lc rgb "#1f77b4" title "p/({/Symbol g}@^{/Symbol \267}^2 d^2)", \
       data using 11:(100 * ($12 > $14 ? $12 : $14) + 4):(esc(stringcolumn(2))) with labels font ",7" rotate by 60 left notitle
  set title "(b) diffusivities"
  plot [0.01:1.5] [-60:60] \
       tol with filledcurves y1 = -tol lc rgb "#2ca02c" title "within 5 %", \
       data using ($11 * 0.96):(100 * $16):(100 * $17) with yerrorbars pt 9 ps 0.8 lc rgb "#9467bd" title "D_{yy}/({/Symbol g}@^{/Symbol \267} d^2)", \
       data using ($11 * 1.04):(100 * $18):(100 * $19) with yerrorbars pt 11 ps 0.8 lc rgb "#ff7f0e" title "D_{xx}/({/Symbol g}@^{/Symbol \267} d^2)", \
       data using 11:(-55):(esc(stringcolumn(2))) with labels font ",7" rotate by 90 left notitle
  unset multiplot
}
