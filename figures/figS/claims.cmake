# The claims of figS (their statistics and verdicts come from analysis/src/claims/figS_claims.cpp):
# its regression reference (figures/make_references.cmake) holds each one's verdict and values.
set(fig_claims alpha_xx_instantaneous_diffusive alpha_xx_time_averaged_superdiffusive_with_gradient)
