# Fig. 3 of the paper: D_yy and D_xx over gdot d^2 against phi.
#   gnuplot -c plot.gp <scaling folder>     writes fig3.pdf and fig3.png in the working directory
data = ARG1
here = ARG0[1:strstrt(ARG0, "plot.gp") - 1]
load here . "../common/style.gp"
scaling_label = "(@^{/Symbol \267}{/Symbol g} d^2)"
hom_yy = 4; hom_xx = 6; con_yy = 6; con_xx = 8; ref_yy = 2; ref_xx = 4
y_range = "[0.01:0.2]"
kinetic_theory = 0
slope_block = 0
set terminal pdfcairo size 11in, 8.5in font "Helvetica,11"
set output "fig3.pdf"
load here . "../common/diffusivity_panels.gp"
set terminal pngcairo size 1400, 1080 font "Helvetica,11"
set output "fig3.png"
load here . "../common/diffusivity_panels.gp"
