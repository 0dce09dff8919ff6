# The claims of fig4 (their statistics and verdicts come from analysis/src/claims/fig4_claims.cpp):
# its regression reference (figures/make_references.cmake) holds each one's verdict and values.
set(fig_claims diffusivity_follows_temperature_xx temperature_scaling_better_yy temperature_scaling_better_xx
    kinetic_theory_ratio
    alpha_yy_diffusive Dxy_zero)
