# The figures of Artoni, Larcher, Jenkins, Richard, "Self-Diffusion in Inhomogeneous Granular
# Shearing Flows", as CTest chains (label `figure`).
#
# The simulations and their analyses are shared steps of one chain, `figdata`; each figure is a
# chain of its own (plot -> checks) that requires the shared `figdata.scaling` step through its
# fixture, so `ctest -R fig3` runs the simulations, the analyses and the scaling first. The set
# of simulations is the tier (GRANULAR_TIER = small | paper, set by the CMake presets); see
# figures/README.md for what each tier runs and costs.

include(${PROJECT_SOURCE_DIR}/ctest/GranularTests.cmake)

if(TARGET granular-sim)
  set(fig_sim $<TARGET_FILE:granular-sim>)
else()
  set(fig_sim ${CMAKE_BINARY_DIR}/bin/granular-sim)
endif()
set(fig_analysis $<TARGET_FILE:granular-analysis>)
set(fig_scenes ${PROJECT_SOURCE_DIR}/sim/scenes)
set(fig_allow_split ${CMAKE_CURRENT_SOURCE_DIR}/allow_split.cmake)
# The resolved tier's cases refreshed into its archive (`make figures TIER=resolved STORE=archive`):
# every case is stored in data-resolved/ as soon as its analyses end (figures/store_case.cmake),
# and a finished case is not run again (figures/run_case.cmake, RESUME), so that the same command
# continues a killed refresh.
option(GRANULAR_STORE_ARCHIVE "resolved tier: store every finished case in data-resolved/ and keep finished runs" OFF)
set(fig_store_dir ${PROJECT_SOURCE_DIR}/data-resolved)
set(fig_data_small ${PROJECT_SOURCE_DIR}/data-small)

# ---- tiers ------------------------------------------------------------------------------------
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

# The run step of a concave case (figures/run_case.cmake): exit 4 (split) recorded, a window that
# is not stationary turned into preparation up to fig_concave_extend times, and with
# GRANULAR_STORE_ARCHIVE a finished run kept.
if(GRANULAR_STORE_ARCHIVE AND NOT GRANULAR_TIER STREQUAL "resolved")
  message(FATAL_ERROR "GRANULAR_STORE_ARCHIVE stores the resolved tier (data-resolved/): configure with the resolved preset")
endif()
set(fig_run_case_script ${CMAKE_CURRENT_SOURCE_DIR}/run_case.cmake)
set(fig_resume -DRESUME=$<BOOL:${GRANULAR_STORE_ARCHIVE}>)
set(fig_run_case ${CMAKE_COMMAND} -DALLOW_SPLIT=1 -DEXTEND=${fig_concave_extend} -DANALYSIS=${fig_analysis}
                 ${fig_resume} -P ${fig_run_case_script})
# A concave run that is not measured (a state to start from): no stationarity test.
set(fig_run_case_once ${CMAKE_COMMAND} -DALLOW_SPLIT=1 ${fig_resume} -P ${fig_run_case_script})
# A homogeneous run.
set(fig_run_plain ${CMAKE_COMMAND} ${fig_resume} -P ${fig_run_case_script})

# fig_store_case(<case> <run folder> <step>...): with GRANULAR_STORE_ARCHIVE, the step
# figdata.<case>.store copies the case's analysed outputs into data-resolved/figdata/<case>/
# once the given steps have passed.
function(fig_store_case case dir)
  if(NOT GRANULAR_STORE_ARCHIVE OR fig_archive_mode)
    return()
  endif()
  granular_add_step(CHAIN figdata STEP ${case}.store OUTPUT_DIR ${dir} REQUIRES ${ARGN} TIMEOUT 120
    COMMAND ${CMAKE_COMMAND} -DFROM=${dir} -DTO=${fig_store_dir}/figdata/${case} -DSOURCE=${PROJECT_SOURCE_DIR}
            -P ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/store_case.cmake)
endfunction()

# Case keys as in scaling.json: phi550, phi550_g1e-06.
function(fig_phi_key var phi)
  string(REGEX REPLACE "^0\\." "" frac "${phi}")
  string(SUBSTRING "${frac}000" 0 3 frac)
  set(${var} phi${frac} PARENT_SCOPE)
endfunction()

# ---- shared simulations and analyses ----------------------------------------------------------
granular_chain(figdata LABELS figure)

# The analysed outputs of an archived run of the tier (data-resolved/, `make figures
# TIER=resolved FROM=archive`): with GRANULAR_FROM_ARCHIVE set to such a folder, no simulation
# or analysis of a run is declared; one step, figdata.restore, copies the archive's run folders
# into runs/figdata/, and the scaling, the plots, the checks and the document work on them.
set(GRANULAR_FROM_ARCHIVE "" CACHE PATH
    "archive of analysed runs (data-resolved/) to redraw the figures from, instead of running")
if(GRANULAR_FROM_ARCHIVE)
  set(fig_archive_mode ON)
  granular_chain_dir(fig_runs_dir figdata)
  granular_add_step(CHAIN figdata STEP restore OUTPUT_DIR ${fig_runs_dir} TIMEOUT 120
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${GRANULAR_FROM_ARCHIVE}/figdata ${fig_runs_dir})
else()
  set(fig_archive_mode OFF)
endif()

# Trajectories made elsewhere, e.g. the paper tier run with LAMMPS on a cluster (granular-sim
# export-lammps, lmp, granular-analysis import-lammps; README): with GRANULAR_FIGURE_RUNS set,
# the run step of each case links <GRANULAR_FIGURE_RUNS>/<case>/trajectory.h5 (case = hs_phi550,
# init_phi550, concave_phi550_g2e-06, ...) instead of running granular-sim; the analysis,
# scaling, plots and checks are unchanged.
set(GRANULAR_FIGURE_RUNS "" CACHE PATH
    "folder with <case>/trajectory.h5 for every case, used instead of granular-sim runs")
# fig_run_command(<var> <case> <granular-sim command>...): the run step's command.
function(fig_run_command var case)
  if(GRANULAR_FIGURE_RUNS)
    set(${var} ${CMAKE_COMMAND} -E create_symlink ${GRANULAR_FIGURE_RUNS}/${case}/trajectory.h5
               trajectory.h5 PARENT_SCOPE)
  else()
    set(${var} ${ARGN} PARENT_SCOPE)
  endif()
endfunction()

set(fig_hom_dirs)
set(fig_hom_steps)
foreach(phi IN LISTS fig_hom_phis)
  fig_phi_key(key ${phi})
  granular_chain_dir(dir figdata hs_${key})
  fig_run_command(cmd hs_${key}
    ${fig_run_plain} -- ${fig_sim} run ${fig_scenes}/homogeneous_shear.toml --out . --quiet --overwrite
            --set "cell.size=[${fig_hom_cell},${fig_hom_cell},${fig_hom_cell}]"
            --set particles.phi=${phi} --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${fig_hom_prepare}
            --set run.strain_measure=${fig_hom_measure}
            --set run.sample_every=${fig_hom_sample})
  list(APPEND fig_hom_dirs ${dir})
  if(fig_archive_mode)
    continue()
  endif()
  granular_add_step(CHAIN figdata STEP hs_${key}.run OUTPUT_DIR ${dir} TIMEOUT ${fig_hom_timeout}
    COMMAND ${cmd})
  granular_add_step(CHAIN figdata STEP hs_${key}.diffusion OUTPUT_DIR ${dir}
                    REQUIRES hs_${key}.run TIMEOUT ${fig_analysis_timeout}
    COMMAND ${fig_analysis} diffusion trajectory.h5 --out .)
  list(APPEND fig_hom_steps hs_${key}.diffusion)
  # Resolved tier: the layer code on every homogeneous run (the like-for-like reference of the
  # concave layers; phi 0.55 is the control below).
  if(GRANULAR_TIER STREQUAL "resolved" AND NOT key STREQUAL "phi550")
    granular_add_step(CHAIN figdata STEP hs_${key}.layer_control OUTPUT_DIR ${dir}
                      REQUIRES hs_${key}.run TIMEOUT ${fig_analysis_timeout}
      COMMAND ${fig_analysis} layer-control trajectory.h5 --out .)
    fig_store_case(hs_${key} ${dir} hs_${key}.diffusion hs_${key}.layer_control)
  elseif(GRANULAR_TIER STREQUAL "resolved")
    fig_store_case(hs_${key} ${dir} hs_${key}.diffusion hs_${key}.layer_control)
  endif()
endforeach()

# The archive of the resolved tier against this code (small tier, label validation): the resolved
# tier's homogeneous run at phi 0.55 has the small tier's cell, timestep, seed and preparation, so
# its first 25 strain of measurement are this tier's hs_phi550 run bit for bit; the small run's
# T, pressure, mu and diffusivities must agree with the archived 200-strain ones within their
# combined intervals (data-resolved/archive_check.toml). A change of the engine or the analysis
# that moves them is caught here, without rerunning the resolved tier.
set(fig_archived_hs ${PROJECT_SOURCE_DIR}/data-resolved/figdata/hs_phi550/diffusion.json)
if(GRANULAR_TIER STREQUAL "small" AND EXISTS ${fig_archived_hs} AND NOT fig_archive_mode)
  granular_chain_dir(archive_dir figdata hs_phi550)
  granular_add_check(CHAIN figdata STEP archive.check OUTPUT_DIR ${archive_dir}
                     REQUIRES hs_phi550.diffusion LABELS validation MODE compare
                     JSON ${fig_archived_hs} ${archive_dir}/diffusion.json
                     TOLERANCES ${PROJECT_SOURCE_DIR}/data-resolved/archive_check.toml)
endif()
# The same for the size study's 10 d cube at phi 0.55 (50 strain measured; the small tier's run
# is its first 25 strain bit for bit): the runs that say what the verdicts rest on are what this
# code computes.
set(fig_archived_L10 ${PROJECT_SOURCE_DIR}/data-resolved/figdata/hs_L10_phi550/diffusion.json)
if(GRANULAR_TIER STREQUAL "small" AND EXISTS ${fig_archived_L10} AND NOT fig_archive_mode)
  granular_chain_dir(archive_dir figdata hs_phi550)
  granular_add_check(CHAIN figdata STEP archive.size_study.check OUTPUT_DIR ${archive_dir}
                     REQUIRES hs_phi550.diffusion LABELS validation MODE compare
                     JSON ${fig_archived_L10} ${archive_dir}/diffusion.json
                     TOLERANCES ${PROJECT_SOURCE_DIR}/data-resolved/archive_check.toml)
endif()

# The control of the layer diffusivities (label validation): the concave flow's layer-piece
# measurement on the homogeneous run at phi 0.55, against the whole-cell one on the same lags
# (granular-analysis layer-control, layer_control.toml).
fig_phi_key(control_key 0.55)
granular_chain_dir(control_dir figdata hs_${control_key})
if(fig_archive_mode)
  set(control_step restore)
else()
  set(control_step hs_${control_key}.layer_control)
  granular_add_step(CHAIN figdata STEP hs_${control_key}.layer_control OUTPUT_DIR ${control_dir}
                    REQUIRES hs_${control_key}.run TIMEOUT ${fig_analysis_timeout} LABELS validation
    COMMAND ${fig_analysis} layer-control trajectory.h5 --out .)
endif()
granular_add_check(CHAIN figdata STEP hs_${control_key}.layer_control.check OUTPUT_DIR ${control_dir}
                   REQUIRES ${control_step} LABELS validation
                   MODE values JSON layer_control.json
                   TOLERANCES ${CMAKE_CURRENT_SOURCE_DIR}/layer_control.toml)

# Initial states of the concave flow: homogeneous shear in the concave cell, one per mean phi.
set(fig_init_phis)
foreach(case IN LISTS fig_concave_cases)
  string(REPLACE ":" ";" parts ${case})
  list(GET parts 0 phi)
  list(APPEND fig_init_phis ${phi})
endforeach()
list(REMOVE_DUPLICATES fig_init_phis)
foreach(phi IN LISTS fig_init_phis)
  if(fig_archive_mode)
    break()
  endif()
  fig_phi_key(key ${phi})
  granular_chain_dir(dir figdata init_${key})
  fig_run_command(cmd init_${key}
    ${fig_run_plain} -- ${fig_sim} run ${fig_scenes}/homogeneous_shear.toml --out . --quiet --overwrite
            --set "cell.size=[${fig_concave_cell}]"
            --set particles.phi=${phi} --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${fig_init_prepare}
            --set run.strain_measure=0.5 --set run.sample_every=0.5)
  granular_add_step(CHAIN figdata STEP init_${key}.run OUTPUT_DIR ${dir} TIMEOUT ${fig_init_timeout}
    COST 10000 COMMAND ${cmd})
endforeach()

# A concave run that splits into two solid blocks (granular-sim and granular-analysis exit 4)
# passes through allow_split.cmake, which leaves a `split_into_blocks` marker; the scaling lists
# it under split_runs and leaves it out of every metric.
set(fig_concave_dirs)
set(fig_concave_steps)
# One concave case: run (from the homogeneous initial state of its phi, or with continuation from
# the previous g of the same phi), profiles, diffusion and, from g = 1e-6, the momentum balance.
#   fig_concave_case(<key> <phi> <g> <prepare> <initial key> <initial step>)
function(fig_concave_case key phi g prepare initial_key initial_step)
  granular_chain_dir(init_dir figdata ${initial_key})
  granular_chain_dir(dir figdata concave_${key})
  if(fig_archive_mode)
    set(profiles_step restore)
  else()
    set(profiles_step concave_${key}.profiles)
  fig_run_command(cmd concave_${key}
    ${fig_run_case} --
            ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
            --set "cell.size=[${fig_concave_cell}]"
            --set "initial.from=${init_dir}/trajectory.h5"
            --set flow.g=${g} --set particles.phi=${phi} --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${prepare}
            --set run.strain_measure=${fig_concave_measure}
            --set run.sample_every=${fig_concave_sample})
  # CTest starts the costliest ready steps first: the concave runs (whose chains are the longest)
  # before the homogeneous ones.
  math(EXPR cost "${prepare} + 2 * ${fig_concave_measure} + 1000")
  granular_add_step(CHAIN figdata STEP concave_${key}.run OUTPUT_DIR ${dir}
                    REQUIRES ${initial_step} TIMEOUT ${fig_concave_timeout} COST ${cost}
    COMMAND ${cmd})
  granular_add_step(CHAIN figdata STEP concave_${key}.profiles OUTPUT_DIR ${dir}
                    REQUIRES concave_${key}.run TIMEOUT ${fig_analysis_timeout}
    COMMAND ${CMAKE_COMMAND} -P ${fig_allow_split} -- ${fig_analysis} profiles trajectory.h5 --out .)
  granular_add_step(CHAIN figdata STEP concave_${key}.diffusion OUTPUT_DIR ${dir}
                    REQUIRES concave_${key}.profiles TIMEOUT ${fig_analysis_timeout}
    COMMAND ${CMAKE_COMMAND} -P ${fig_allow_split} -- ${fig_analysis} diffusion trajectory.h5 --out .
            --min-segments ${fig_min_segments})
  fig_store_case(concave_${key} ${dir} concave_${key}.diffusion)
  endif()
  # Mechanics of the measured profiles: z-momentum balance d(sigma_zz)/dz = phi rho g sign(z - z0)
  # and uniform sigma_xz (momentum_balance.toml). At g = 1e-7 the body force is below the noise of
  # the layer stresses of a short run, so the check starts at g = 1e-6; a run that fails the
  # stationarity rules is skipped with a message (the balance holds in a steady state only).
  if(g GREATER_EQUAL 1e-6)
    granular_add_check(CHAIN figdata STEP concave_${key}.momentum OUTPUT_DIR ${dir}
                       REQUIRES ${profiles_step}
                       MODE values JSON profiles.json
                       TOLERANCES ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/momentum_balance.toml
                       LAUNCHER ${CMAKE_COMMAND} -DSKIP_IF_SPLIT=1
                                -DSKIP_IF_NOT_STATIONARY=profiles.json -P ${fig_allow_split} --
                       MUTATION_SKIP_REGULAR_EXPRESSION "nothing to check")
  endif()
endfunction()

# Cases are <phi>:<g>[:<strain of preparation>]; by increasing g within each phi for continuation.
set(fig_previous_phi "")
foreach(case IN LISTS fig_concave_cases)
  string(REPLACE ":" ";" parts ${case})
  list(GET parts 0 phi)
  list(GET parts 1 g)
  list(LENGTH parts n_parts)
  set(prepare ${fig_concave_prepare})
  if(n_parts GREATER 2)
    list(GET parts 2 prepare)
  endif()
  fig_phi_key(pkey ${phi})
  set(key ${pkey}_g${g})
  if(fig_concave_continuation AND phi STREQUAL fig_previous_phi)
    set(initial_key concave_${fig_previous_key})
    set(initial_step concave_${fig_previous_key}.run)
  else()
    set(initial_key init_${pkey})
    set(initial_step init_${pkey}.run)
  endif()
  fig_concave_case(${key} ${phi} ${g} ${prepare} ${initial_key} ${initial_step})
  set(fig_previous_phi ${phi})
  set(fig_previous_key ${key})
  granular_chain_dir(dir figdata concave_${key})
  list(APPEND fig_concave_dirs ${dir})
  if(NOT fig_archive_mode)
    list(APPEND fig_concave_steps concave_${key}.diffusion)
  endif()
endforeach()

# The continuation against a preparation from scratch (resolved tier): the same case prepared
# from the homogeneous state alone; its profiles must agree with the continued run's within
# their intervals (continuation.toml). It stays out of the scalings.
if(fig_concave_scratch)
  string(REPLACE ":" ";" parts ${fig_concave_scratch})
  list(GET parts 0 phi)
  list(GET parts 1 g)
  list(GET parts 2 prepare)
  fig_phi_key(pkey ${phi})
  fig_concave_case(${pkey}_g${g}_scratch ${phi} ${g} ${prepare} init_${pkey} init_${pkey}.run)
  granular_chain_dir(scratch_dir figdata concave_${pkey}_g${g}_scratch)
  granular_chain_dir(continued_dir figdata concave_${pkey}_g${g})
  if(fig_archive_mode)
    set(continuation_steps restore)
  else()
    set(continuation_steps concave_${pkey}_g${g}_scratch.profiles concave_${pkey}_g${g}.profiles)
  endif()
  granular_add_check(CHAIN figdata STEP continuation.check OUTPUT_DIR ${scratch_dir}
                     REQUIRES ${continuation_steps}
                     LABELS validation MODE compare
                     JSON ${scratch_dir}/profiles.json ${continued_dir}/profiles.json
                     TOLERANCES ${CMAKE_CURRENT_SOURCE_DIR}/continuation.toml)
endif()

# Resolved tier: the runs that say what the verdicts of Figs. 3 and 4 rest on (the paper's 20 d
# cells, the size study, the like-for-like reference, g -> 0; resolved_basis.cmake).
set(fig_basis_args)
set(basis_steps)
if(GRANULAR_TIER STREQUAL "resolved")
  include(${CMAKE_CURRENT_SOURCE_DIR}/resolved_basis.cmake)
endif()

# Fig. 1 snapshots: the homogeneous initial state at phi 0.55 (a 20 d tall cell, like the
# concave one) and the most inhomogeneous concave run at phi 0.55 that the tier has.
fig_phi_key(fig1_key 0.55)
granular_chain_dir(fig1_homogeneous figdata init_${fig1_key})
set(fig1_concave_g 3e-06)
granular_chain_dir(fig1_concave figdata concave_${fig1_key}_g${fig1_concave_g})
granular_chain_dir(fig_scaling_dir figdata scaling)
# From an archive the snapshot tables of Fig. 1 come with it (no trajectories are archived).
if(fig_archive_mode)
  set(fig_scaling_inputs restore)
  set(fig_snapshots)
else()
  set(fig_scaling_inputs ${fig_hom_steps} ${fig_concave_steps} ${basis_steps})
  set(fig_snapshots --snapshot-homogeneous ${fig1_homogeneous}/trajectory.h5
                    --snapshot-concave ${fig1_concave}/trajectory.h5)
endif()
granular_add_step(CHAIN figdata STEP scaling OUTPUT_DIR ${fig_scaling_dir}
                  REQUIRES ${fig_scaling_inputs} TIMEOUT 600
  COMMAND ${fig_analysis} scaling --out . --layers ${fig_layers} --tier ${GRANULAR_TIER}
          --homogeneous ${fig_hom_dirs} --concave ${fig_concave_dirs} ${fig_basis_args} ${fig_snapshots})

# The archive refresh (GRANULAR_STORE_ARCHIVE): the scaling's outputs stored with the cases, and
# the resolved tier's regression references written from them (make_references.cmake).
if(GRANULAR_STORE_ARCHIVE AND NOT fig_archive_mode)
  set(fig_scaling_files claims.json claims.md verdicts.md scaling.json basis.md snapshot_homogeneous.dat
      snapshot_concave.dat reference_curves.dat reference_curves.gp cross_section.dat cross_section.gp)
  string(REPLACE ";" "," fig_scaling_files_arg "${fig_scaling_files}")
  granular_add_step(CHAIN figdata STEP scaling.store OUTPUT_DIR ${fig_scaling_dir} REQUIRES scaling TIMEOUT 120
    COMMAND ${CMAKE_COMMAND} -DFROM=${fig_scaling_dir} -DTO=${fig_store_dir}/figdata/scaling
            -DSOURCE=${PROJECT_SOURCE_DIR} -DFILES=${fig_scaling_files_arg}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/store_case.cmake)
  granular_add_step(CHAIN figdata STEP references.store OUTPUT_DIR ${fig_scaling_dir} REQUIRES scaling.store
                    TIMEOUT 120
    COMMAND ${CMAKE_COMMAND} -DSCALING=${fig_store_dir}/figdata/scaling/scaling.json
            -DOUT=${fig_store_dir}/references -P ${CMAKE_CURRENT_SOURCE_DIR}/make_references.cmake)
endif()

# A figure step needs the shared scaling: CTest fixtures across chains.
function(fig_requires_scaling test)
  set_property(TEST ${test} APPEND PROPERTY FIXTURES_REQUIRED figdata.scaling)
endfunction()

# Plot step of figure <fig>: gnuplot -c plot.gp <scaling dir> [<extra>...], run in the figure's
# output folder, so fig<N>.pdf and fig<N>.png land in build/runs/<fig>/.
function(fig_plot fig)
  granular_chain(${fig} LABELS figure)
  granular_add_step(CHAIN ${fig} STEP plot TIMEOUT 120
    COMMAND ${GNUPLOT} -c ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/${fig}/plot.gp ${fig_scaling_dir} ${ARGN})
  fig_requires_scaling(${fig}.plot)
endfunction()

# The claims of the figure, as bounds on measured quantities of scaling.json: tolerances.toml for
# the small tier, tolerances_<tier>.toml for the others (each tier measures with its own noise).
function(fig_check_claims fig)
  set(tolerances ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/${fig}/tolerances.toml)
  if(NOT GRANULAR_TIER STREQUAL "small")
    set(tolerances ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/${fig}/tolerances_${GRANULAR_TIER}.toml)
  endif()
  if(NOT EXISTS ${tolerances})
    granular_add_skip(${fig} check.claims
      "no statistical bounds for the ${GRANULAR_TIER} tier (figures/${fig}/tolerances_${GRANULAR_TIER}.toml)")
    return()
  endif()
  granular_add_check(CHAIN ${fig} STEP check.claims
                     MODE values JSON ${fig_scaling_dir}/scaling.json TOLERANCES ${tolerances})
  fig_requires_scaling(${fig}.check.claims)
  fig_requires_scaling(${fig}.check.claims.mutation)
endfunction()

# Regression against data-small/<fig>_reference.toml, written by make_references.cmake from a
# run of the small tier (command in data-small/README.md): the verdicts exactly, the values to
# 1e-6. The small tier is deterministic for a given build; the references hold for Release builds
# at -march=x86-64-v3 (GRANULAR_MARCH, the default on CPUs with AVX2, FMA and BMI2), whose
# floating-point results other targets do not reproduce.
# The resolved tier's references are those of its archive (data-resolved/references/), which a
# rerun of the tier reproduces to the digit as well, and which its redrawing from the archive
# (FROM=archive) must reproduce from the archived analyses alone.
function(fig_check_regression fig)
  if(GRANULAR_TIER STREQUAL "resolved")
    set(reference ${PROJECT_SOURCE_DIR}/data-resolved/references/${fig}_reference.toml)
  else()
    set(reference ${fig_data_small}/${fig}_reference.toml)
  endif()
  if(NOT GRANULAR_MARCH STREQUAL "x86-64-v3" OR NOT CMAKE_BUILD_TYPE STREQUAL "Release")
    granular_add_skip(${fig} check.regression
      "the references of data-small/ and data-resolved/ are the tiers' outputs of a Release build at -march=x86-64-v3; this build (${CMAKE_BUILD_TYPE}, ${GRANULAR_MARCH}) makes other trajectories: the statistical checks (check.claims) still apply")
  elseif((GRANULAR_TIER STREQUAL "small" OR GRANULAR_TIER STREQUAL "resolved") AND EXISTS ${reference})
    granular_add_check(CHAIN ${fig} STEP check.regression
                       MODE values JSON ${fig_scaling_dir}/scaling.json TOLERANCES ${reference})
    fig_requires_scaling(${fig}.check.regression)
    fig_requires_scaling(${fig}.check.regression.mutation)
  else()
    granular_add_skip(${fig} check.regression
      "no reference values for the ${GRANULAR_TIER} tier (data-small/ holds those of the small tier)")
  endif()
endfunction()

add_subdirectory(fig1)
add_subdirectory(fig2)
add_subdirectory(fig3)
add_subdirectory(fig4)
add_subdirectory(figS)
# Fig. B (the reproduction's own): what the verdicts of Figs. 3 and 4 rest on; its runs are the
# resolved tier's (resolved_basis.cmake).
if(GRANULAR_TIER STREQUAL "resolved")
  add_subdirectory(figB)
endif()
# The speed-against-error study: the small tier's set that tier's timestep; the resolved tier's
# is the longer one of figures/speed_vs_error/README.md (stored in data-resolved/speed_vs_error/).
if(GRANULAR_TIER STREQUAL "small" OR GRANULAR_TIER STREQUAL "resolved")
  add_subdirectory(speed_vs_error)
endif()
add_subdirectory(tests)
add_subdirectory(${PROJECT_SOURCE_DIR}/paper ${CMAKE_BINARY_DIR}/paper-build)
