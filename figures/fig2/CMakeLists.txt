# Fig. 2: concave-flow profiles u(z), T(z), phi(z) at phi ~ 0.55 (see README.md).
fig_plot(fig2)
fig_check_claims(fig2)
fig_check_regression(fig2)
