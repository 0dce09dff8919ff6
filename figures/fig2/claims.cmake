# The claims of fig2 (their statistics and verdicts come from analysis/src/claims/fig2_claims.cpp, the
# three flow-regime claims from regime_claims.cpp):
# its regression reference (figures/make_references.cmake) holds each one's verdict and values.
set(fig_claims s_shaped_profiles strong_temperature_gradients inertial_number_ranges local_inertial_numbers
    time_scale_separation stationarity split_above_some_g)
