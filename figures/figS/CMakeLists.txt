# Supplementary analysis: layer MSDs against rescaled lag and alpha(z) for both mean-flow
# corrections (see README.md). The MSDs drawn are those of the most inhomogeneous phi 0.55 run.
fig_plot(figS ${fig1_concave} 0.55 ${fig1_concave_g})
fig_check_claims(figS)
fig_check_regression(figS)
