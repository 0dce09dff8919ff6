# Fig. B (the reproduction's own, resolved tier): what the verdicts of Figs. 3 and 4 rest on: the
# size study, the g -> 0 meeting point and the paper's cross-section (see README.md).
fig_plot(figB)
fig_check_claims(figB)
