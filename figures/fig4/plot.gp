# Fig. 4 of the paper: D_yy and D_xx over d sqrt(T) against phi, with kinetic theory
# D = d sqrt(pi T) / (8 (1 + e) phi g0(phi)) for two g0 (kinetic_theory.dat).
#   gnuplot -c plot.gp <scaling folder>     writes fig4.pdf and fig4.png in the working directory
data = ARG1
here = ARG0[1:strstrt(ARG0, "plot.gp") - 1]
load here . "../common/style.gp"
scaling_label = "(d T^{1/2})"
hom_yy = 8; hom_xx = 10; con_yy = 10; con_xx = 12; ref_yy = 6; ref_xx = 8
y_range = "[0.01:0.4]"
kinetic_theory = 1
slope_block = 1
set terminal pdfcairo size 11in, 8.5in font "Helvetica,11"
set output "fig4.pdf"
load here . "../common/diffusivity_panels.gp"
set terminal pngcairo size 1400, 1080 font "Helvetica,11"
set output "fig4.png"
load here . "../common/diffusivity_panels.gp"
