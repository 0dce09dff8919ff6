# Fig. D (the reproduction's own, resolved tier): the design study of the slope claims: each
# candidate's temperature excess x across its bulk layers, and the predicted power against the
# number of new flows (README.md).
fig_plot(figD)
fig_check_claims(figD)
