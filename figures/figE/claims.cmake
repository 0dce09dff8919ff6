# The claims of figE (their statistics and verdicts come from analysis/src/claims/figE_claims.cpp):
# its regression reference (figures/make_references.cmake) holds each one's verdict and values.
set(fig_claims time_averaged_excess_from_layer_mean_fluctuation eddy_length_grows_with_gradient)
