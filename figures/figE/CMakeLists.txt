# Fig. E (beyond the paper): the layer-mean velocity fluctuation and the time-averaged excess it
# predicts (see README.md).
fig_plot(figE)
fig_check_claims(figE)
fig_check_regression(figE)
