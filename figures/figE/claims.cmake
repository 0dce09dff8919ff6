# The claims of figE (their statistics and verdicts come from analysis/src/claims/figS_claims.cpp,
# beside the exponents they explain): its regression reference (figures/make_references.cmake)
# holds each one's verdict and values.
set(fig_claims time_averaged_excess_from_layer_mean_fluctuation)
