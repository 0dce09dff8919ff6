# Fig. 3: D_yy and D_xx over gdot d^2 against phi, homogeneous and concave (see README.md).
fig_plot(fig3)
fig_check_claims(fig3)
fig_check_regression(fig3)
