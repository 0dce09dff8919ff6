# The tiers (included by figures/CMakeLists.txt): what each one runs, its cells, strains and
# timeouts. GRANULAR_TIER = small | resolved | paper (the CMake presets); figures/README.md
# says what each tier runs and costs.

# Concave cases are <phi>:<g>; g is written as `granular-analysis scaling` names its cases
# (printf %.0e), so test names, folders and the keys of scaling.json agree.
if(GRANULAR_TIER STREQUAL "small")
  # dt = t_c/25, from the speed-against-error study (figures/speed_vs_error/README.md): up to
  # t_c/10 no change of T, p, D_yy or D_xx is resolved beyond the runs' 95% intervals, and the
  # energy budget still closes to about 1e-3; t_c/25 keeps a factor 2.5 of margin to that.
  set(fig_dt_over_tc 0.04)
  set(fig_hom_cell 10)
  set(fig_hom_phis 0.49 0.50 0.53 0.55 0.57 0.58)
  set(fig_hom_prepare 5)
  set(fig_hom_measure 25)
  set(fig_hom_sample 0.1)
  set(fig_concave_cell 10,10,20)
  set(fig_init_prepare 5)
  # g = 1e-5 at phi 0.55: the largest g of the paper, where this cell may split.
  set(fig_concave_cases 0.55:1e-07 0.55:1e-06 0.55:2e-06 0.55:3e-06 0.55:1e-05 0.53:1e-06
                        0.53:3e-06 0.57:1e-06 0.57:5e-06)
  set(fig_concave_prepare 10)
  set(fig_concave_measure 15)
  # A 10 d x 10 d cross-section and a 15-strain window leave most layers' D_yy with a 95%
  # interval above the analysis's 30% rule: every fitted layer is drawn, with its error bar.
  set(fig_layers fitted)
  # Independent trajectory pieces per fitted lag: the analysis's default (800, about 5% on each
  # MSD point) needs longer windows than this tier's; 200 doubles the interval instead.
  set(fig_min_segments 200)
  set(fig_concave_sample 0.05)
  # A concave run that fails the stationarity rules is kept as it is (the small tier's budget;
  # the claim `stationarity` lists it): no extension of its preparation.
  set(fig_concave_extend 0)
  # Wall-clock limits per step (one core), about three times the measured time, so that a run
  # far beyond its budget fails instead of holding the suite.
  set(fig_hom_timeout 300)
  set(fig_init_timeout 600)
  set(fig_concave_timeout 900)
  set(fig_analysis_timeout 300)
elseif(GRANULAR_TIER STREQUAL "resolved")
  # Every case of the paper in the small tier's cells (10 d, 10 x 10 x 20 d) and timestep, with
  # the statistics from strain rather than width: 200 strain of homogeneous shear and 100 of
  # concave flow per case (6.7 and 8 times the small tier's), so that the claims the small tier
  # leaves unresolved can be decided (figures/README.md, "Resolved tier").
  set(fig_dt_over_tc 0.04)
  set(fig_hom_cell 10)
  set(fig_hom_phis 0.49 0.51 0.53 0.55 0.56 0.57 0.58 0.587)
  # The small tier's preparation and seed: its hs_phi550 run is this tier's first 25 strain of
  # measurement, bit for bit, which the archive check uses (data-resolved/README.md).
  set(fig_hom_prepare 5)
  set(fig_hom_measure 200)
  # A frame every 0.05 strain, as the concave runs: the layer code on these runs (the like-for-like
  # reference of the concave layers) then sees the pieces of trajectories the concave layers see.
  set(fig_hom_sample 0.05)
  set(fig_concave_cell 10,10,20)
  set(fig_init_prepare 5)
  # Continuation: at each phi the g are run in increasing order, each from the last frame of the
  # one before (initial.from), so that preparation only has to carry the flow from the previous
  # g's steady state to the next one. The strain of preparation grows with g, where the density
  # profile takes longer to form (<phi>:<g>:<strain of preparation>).
  set(fig_concave_continuation ON)
  set(fig_concave_cases)
  foreach(phi IN ITEMS 0.53 0.55 0.57)
    foreach(gp IN ITEMS 1e-07:20 1e-06:30 2e-06:30 3e-06:40 5e-06:60 1e-05:80)
      list(APPEND fig_concave_cases ${phi}:${gp})
    endforeach()
  endforeach()
  # The check of the continuation: phi 0.55, g = 3e-6 also prepared from the homogeneous state
  # alone, over 150 strain, and its profiles compared with the continued run's
  # (figures/continuation.toml).
  set(fig_concave_scratch 0.55:3e-06:150)
  set(fig_concave_measure 100)
  set(fig_layers analysis)
  set(fig_min_segments 800)
  set(fig_concave_sample 0.05)
  # A run whose window fails the stationarity rules is prepared longer: the window becomes
  # preparation and a new one is measured, up to 3 times (figures/run_case.cmake).
  set(fig_concave_extend 3)
  set(fig_hom_timeout 1800)
  set(fig_init_timeout 600)
  set(fig_concave_timeout 3600)
  set(fig_analysis_timeout 900)
elseif(GRANULAR_TIER STREQUAL "paper")
  set(fig_dt_over_tc 0.02)  # the paper's t_c/50
  set(fig_hom_cell 20)
  set(fig_hom_phis 0.49 0.51 0.53 0.55 0.56 0.57 0.58 0.587)
  set(fig_hom_prepare 100)
  set(fig_hom_measure 100)
  set(fig_hom_sample 0.1)
  set(fig_concave_cell 20,20,20)
  set(fig_init_prepare 100)
  set(fig_concave_cases)
  foreach(phi IN ITEMS 0.53 0.55 0.57)
    foreach(g IN ITEMS 1e-07 1e-06 2e-06 3e-06 5e-06 1e-05)
      list(APPEND fig_concave_cases ${phi}:${g})
    endforeach()
  endforeach()
  set(fig_layers analysis)
  set(fig_min_segments 800)
  set(fig_concave_prepare 150)
  set(fig_concave_measure 100)
  set(fig_concave_sample 0.05)
  set(fig_concave_extend 3)
  set(fig_hom_timeout 43200)
  set(fig_init_timeout 43200)
  set(fig_concave_timeout 86400)
  set(fig_analysis_timeout 7200)
else()
  message(FATAL_ERROR "GRANULAR_TIER must be small, resolved or paper (is '${GRANULAR_TIER}')")
endif()
