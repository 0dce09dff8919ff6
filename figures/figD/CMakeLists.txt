# Fig. D (the reproduction's own, resolved tier): the design study of the slope claims: each
# candidate's temperature excess x across its bulk layers, and the predicted power against the
# number of new flows (README.md). Without its pilots (an archive written before they ran) the
# figure and its check say so and are skipped.
if(fig_design_pilot_dirs)
  fig_plot(figD)
  fig_check_claims(figD)
else()
  granular_add_skip(figD plot "the archive holds no pilot of the design study (figures/figD/design.cmake)")
endif()
