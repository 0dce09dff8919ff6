# The runs every figure shares (included by figures/CMakeLists.txt): the chain `figdata` of the
# tier's simulations and analyses (homogeneous shear, initial states, concave cases, the
# continuation check, the basis runs of resolved_basis.cmake), ending in `figdata.scaling`, whose
# tables and claims the figure chains plot and check. Each run feeds several figures, so the runs
# are declared once here, not in a figure's folder.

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

# The second estimator of the diffusivities (Green-Kubo, label validation; paper/methods.md,
# "Green-Kubo"): short runs of the homogeneous shear at phi 0.55 and of the concave case at phi 0.55,
# g = 3e-6 (continued from its measured state) with a frame every 13 timesteps, whose velocity
# autocorrelation gives the short lags; the runs' own frames give the long ones. The diffusivities
# of those runs analysed again with them (gk_<case>/diffusion.json) against their MSD's over the same
# lags (green_kubo_homogeneous.toml, green_kubo_concave.toml). A frame costs about 2 ms per 1000
# particles on the machine of the README's test time (the dense homogeneous run measures at
# 4.9e6 particle-steps per second against 1.9e7 in its preparation, 500 frames in 0.6 strain).
set(fig_gk_sample 0.0012)  # strain: 13 timesteps at dt_over_tc 0.04 and shear rate 1e-3
if(NOT fig_archive_mode AND NOT GRANULAR_FIGURE_RUNS)
  fig_phi_key(gk_key 0.55)
  granular_chain_dir(gk_hs_dir figdata gk_hs_${gk_key})
  granular_chain_dir(hs_dir figdata hs_${gk_key})
  granular_add_step(CHAIN figdata STEP gk_hs_${gk_key}.run OUTPUT_DIR ${gk_hs_dir} TIMEOUT ${fig_hom_timeout}
                    LABELS validation
    COMMAND ${fig_run_plain} -- ${fig_sim} run ${fig_scenes}/homogeneous_shear.toml --out . --quiet --overwrite
            --set "cell.size=[${fig_hom_cell},${fig_hom_cell},${fig_hom_cell}]"
            --set particles.phi=0.55 --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${fig_hom_prepare} --set run.strain_measure=0.6
            --set run.sample_every=${fig_gk_sample})
  granular_add_step(CHAIN figdata STEP gk_hs_${gk_key}.diffusion OUTPUT_DIR ${gk_hs_dir}
                    REQUIRES gk_hs_${gk_key}.run hs_${gk_key}.run TIMEOUT ${fig_analysis_timeout} LABELS validation
    COMMAND ${fig_analysis} diffusion ${hs_dir}/trajectory.h5 --out . --velocity-frames trajectory.h5)
  granular_add_check(CHAIN figdata STEP gk_hs_${gk_key}.check OUTPUT_DIR ${gk_hs_dir}
                     REQUIRES gk_hs_${gk_key}.diffusion LABELS validation
                     MODE values JSON diffusion.json
                     TOLERANCES ${CMAKE_CURRENT_SOURCE_DIR}/green_kubo_homogeneous.toml)
  set(gk_case ${gk_key}_g3e-06)
  granular_chain_dir(gk_cc_dir figdata gk_concave_${gk_case})
  granular_chain_dir(cc_dir figdata concave_${gk_case})
  granular_add_step(CHAIN figdata STEP gk_concave_${gk_case}.run OUTPUT_DIR ${gk_cc_dir}
                    REQUIRES concave_${gk_case}.run TIMEOUT ${fig_concave_timeout} LABELS validation
    COMMAND ${fig_run_plain} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
            --set "cell.size=[${fig_concave_cell}]" --set "initial.from=${cc_dir}/trajectory.h5"
            --set flow.g=3e-06 --set particles.phi=0.55 --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=0.05 --set run.strain_measure=0.3
            --set run.sample_every=${fig_gk_sample})
  granular_add_step(CHAIN figdata STEP gk_concave_${gk_case}.diffusion OUTPUT_DIR ${gk_cc_dir}
                    REQUIRES gk_concave_${gk_case}.run TIMEOUT ${fig_analysis_timeout} LABELS validation
    COMMAND ${fig_analysis} diffusion ${cc_dir}/trajectory.h5 --out . --min-segments ${fig_min_segments}
            --velocity-frames trajectory.h5)
  granular_add_check(CHAIN figdata STEP gk_concave_${gk_case}.check OUTPUT_DIR ${gk_cc_dir}
                     REQUIRES gk_concave_${gk_case}.diffusion LABELS validation
                     MODE values JSON diffusion.json
                     TOLERANCES ${CMAKE_CURRENT_SOURCE_DIR}/green_kubo_concave.toml)
endif()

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
set(fig_replicate_args)
set(replicate_steps)
set(fig_design_args)
set(design_steps)
if(GRANULAR_TIER STREQUAL "resolved")
  include(${CMAKE_CURRENT_SOURCE_DIR}/resolved_basis.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/resolved_replicates.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/figD/design.cmake)
endif()

# The package's answer leads every document's verdict table: the archived resolved tier at the
# paper's cell (data-resolved/), beside this build's tier.
set(fig_answer_args)
set(fig_answer_claims ${PROJECT_SOURCE_DIR}/data-resolved/figdata/scaling/claims.json)
# With LAMMPS as the engine, the other column is the same tier run by granular-sim
# (GRANULAR_CROSS_ENGINE_CLAIMS, by default the claims of build/ for the small tier), and the
# check figdata.cross_engine compares the two engines' statistics.
set(fig_default_cross "")
set(fig_cross_engine_with "")
if(GRANULAR_TIER STREQUAL "small")
  set(fig_default_cross ${PROJECT_SOURCE_DIR}/build/runs/figdata/scaling/claims.json)
endif()
set(GRANULAR_CROSS_ENGINE_CLAIMS "${fig_default_cross}" CACHE FILEPATH
    "ENGINE=lammps: claims.json of the same tier run by granular-sim, for the cross-engine table and check")
if(GRANULAR_ENGINE STREQUAL "lammps" AND EXISTS "${GRANULAR_CROSS_ENGINE_CLAIMS}")
  set(fig_answer_args --answer ${GRANULAR_CROSS_ENGINE_CLAIMS}
      "--answer-label=the same ${GRANULAR_TIER} tier run by granular-sim (${GRANULAR_CROSS_ENGINE_CLAIMS})"
      "--tier-label=this build: the ${GRANULAR_TIER} tier run by LAMMPS under '${GRANULAR_LAUNCH}'")
  set(fig_cross_engine_with ${GRANULAR_CROSS_ENGINE_CLAIMS})
endif()
# Otherwise the other column is the archived resolved tier (the package's answer).
if(NOT fig_answer_args AND NOT GRANULAR_TIER STREQUAL "resolved" AND EXISTS ${fig_answer_claims})
  set(fig_answer_args --answer ${fig_answer_claims}
      "--answer-label=the archived resolved tier (data-resolved/): the paper's 20 x 20 x 20 d concave cells and 20 d cubes with the 10 x 10 x 20 d cells, 25 and 100 strain windows"
      "--tier-label=the ${GRANULAR_TIER} tier: 10 x 10 x 20 d concave cells and 10 d cubes, windows of ${fig_concave_measure} and ${fig_hom_measure} strain")
elseif(NOT fig_answer_args AND GRANULAR_TIER STREQUAL "resolved")
  set(fig_answer_args
      "--answer-label=the resolved tier: the paper's 20 x 20 x 20 d concave cells and 20 d cubes with the 10 x 10 x 20 d cells, 25 and 100 strain windows")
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
  set(fig_scaling_inputs ${fig_hom_steps} ${fig_concave_steps} ${basis_steps} ${replicate_steps} ${design_steps})
  set(fig_snapshots --snapshot-homogeneous ${fig1_homogeneous}/trajectory.h5
                    --snapshot-concave ${fig1_concave}/trajectory.h5)
endif()
granular_add_step(CHAIN figdata STEP scaling OUTPUT_DIR ${fig_scaling_dir}
                  REQUIRES ${fig_scaling_inputs} TIMEOUT 600
  COMMAND ${fig_analysis} scaling --out . --layers ${fig_layers} --tier ${GRANULAR_TIER} ${fig_answer_args}
          --homogeneous ${fig_hom_dirs} --concave ${fig_concave_dirs} ${fig_basis_args} ${fig_replicate_args}
          ${fig_design_args} ${fig_snapshots})

# The two engines' statistics against each other (figures/cross_engine.cmake): with LAMMPS as the
# engine against the same tier run by granular-sim; otherwise the check on the tier against itself,
# so that the check is tested in every build. The mutation moves one statistic by five combined
# intervals and must fail for that reason (ctest/expect_exit.cmake).
if(fig_cross_engine_with)
  set(fig_cross_name cross_engine)
  set(fig_cross_b ${fig_cross_engine_with})
  set(fig_cross_labels check lammps)
else()
  set(fig_cross_name cross_engine.self)
  set(fig_cross_b ${fig_scaling_dir}/claims.json)
  set(fig_cross_labels check)
endif()
granular_add_step(CHAIN figdata STEP ${fig_cross_name} OUTPUT_DIR ${fig_scaling_dir} REQUIRES scaling
                  TIMEOUT 60 LABELS ${fig_cross_labels}
  COMMAND ${CMAKE_COMMAND} -DA=${fig_scaling_dir}/claims.json -DB=${fig_cross_b}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cross_engine.cmake)
granular_add_step(CHAIN figdata STEP ${fig_cross_name}.mutation OUTPUT_DIR ${fig_scaling_dir} REQUIRES scaling
                  TIMEOUT 60 LABELS ${fig_cross_labels} mutation
  COMMAND ${CMAKE_COMMAND} -DEXPECT_RC=1 "-DEXPECT_REGEX=statistics differ beyond 1.54 combined intervals"
          -P ${PROJECT_SOURCE_DIR}/ctest/expect_exit.cmake --
          ${CMAKE_COMMAND} -DA=${fig_scaling_dir}/claims.json -DB=${fig_cross_b} -DMUTATE=1
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cross_engine.cmake)

# One analysis for the tier (figures/one_analysis.cmake): the check fails when the runs' documents
# name more than one analysis_commit (an archive analysed by several versions); its test
# (figures/one_analysis_check.cmake): two of the tier's homogeneous runs pass together, and fail
# once one's analysis_commit is changed or removed.
granular_add_step(CHAIN figdata STEP one_analysis OUTPUT_DIR ${fig_scaling_dir} REQUIRES scaling TIMEOUT 60
                  LABELS check
  COMMAND ${CMAKE_COMMAND} -DSCALING=${fig_scaling_dir}/scaling.json -P ${CMAKE_CURRENT_SOURCE_DIR}/one_analysis.cmake)
list(GET fig_hom_dirs 0 fig_one_a)
list(GET fig_hom_dirs 1 fig_one_b)
granular_add_step(CHAIN figdata STEP one_analysis.mutation OUTPUT_DIR ${fig_scaling_dir}_one_analysis
                  REQUIRES ${fig_scaling_inputs} TIMEOUT 300 LABELS stability
  COMMAND ${CMAKE_COMMAND} -DANALYSIS=${fig_analysis} -DWORK=${fig_scaling_dir}_one_analysis/work
          -DRUNS=${fig_one_a},${fig_one_b} -P ${CMAKE_CURRENT_SOURCE_DIR}/one_analysis_check.cmake)

# The archive refresh (GRANULAR_STORE_ARCHIVE): the scaling's outputs stored with the cases, and
# the resolved tier's regression references written from them (make_references.cmake).
if(GRANULAR_STORE_ARCHIVE AND NOT fig_archive_mode)
  set(fig_scaling_files claims.json claims.md verdicts.md scaling.json basis.md snapshot_homogeneous.dat
      snapshot_concave.dat reference_curves.dat reference_curves.gp cross_section.dat cross_section.gp cross_section_summary.dat design.json
      design.md design_chosen.cmake)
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
