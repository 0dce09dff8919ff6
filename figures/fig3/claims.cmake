# The claims of fig3 (their statistics and verdicts come from analysis/src/claims/fig3_claims.cpp):
# its regression reference (figures/make_references.cmake) holds each one's verdict and values.
set(fig_claims k_homogeneous anisotropy_xx_gt_yy dilute_growth diffusivity_follows_temperature_yy
    shear_scaling_fails_with_gradient)
