# Fig. 4: D_yy and D_xx over d sqrt(T) against phi, with kinetic theory (see README.md).
fig_plot(fig4)
fig_check_claims(fig4)
fig_check_regression(fig4)
