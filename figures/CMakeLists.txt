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
# The engine of every case (`make figures ENGINE=lammps [LAUNCH='srun -n 64']`): granular-sim, or
# LAMMPS under an MPI launcher through figures/lammps_run.cmake, which takes granular-sim's run
# arguments (export-lammps, the launcher, import-lammps), so that the chains, the analyses, the
# plots and the checks are the same. The regression references are granular-sim's trajectories:
# with LAMMPS only the statistical checks apply.
set(GRANULAR_ENGINE "granular-sim" CACHE STRING "engine of the figure chains: granular-sim or lammps")
set_property(CACHE GRANULAR_ENGINE PROPERTY STRINGS granular-sim lammps)
set(GRANULAR_LAUNCH "mpirun -np 2" CACHE STRING "MPI launcher of LAMMPS with GRANULAR_ENGINE=lammps (e.g. 'srun -n 64')")
if(GRANULAR_ENGINE STREQUAL "lammps")
  if(NOT LAMMPS_EXECUTABLE)
    message(FATAL_ERROR "GRANULAR_ENGINE=lammps: no LAMMPS executable (lmp) found; scripts/install-deps installs Debian's lammps")
  endif()
  set(fig_sim ${CMAKE_COMMAND} -DSIM=${fig_sim} -DANALYSIS=${fig_analysis} -DLAMMPS=${LAMMPS_EXECUTABLE}
              "-DLAUNCH=${GRANULAR_LAUNCH}" -P ${CMAKE_CURRENT_SOURCE_DIR}/lammps_run.cmake --)
  set(fig_launch_ranks 1)
  if(GRANULAR_LAUNCH MATCHES "(-np|-n|--ntasks)[ =]+([0-9]+)")
    set(fig_launch_ranks ${CMAKE_MATCH_2})
  endif()
elseif(NOT GRANULAR_ENGINE STREQUAL "granular-sim")
  message(FATAL_ERROR "GRANULAR_ENGINE must be granular-sim or lammps, not '${GRANULAR_ENGINE}'")
endif()
set(fig_scenes ${PROJECT_SOURCE_DIR}/sim/scenes)
set(fig_allow_split ${CMAKE_CURRENT_SOURCE_DIR}/allow_split.cmake)
# The resolved tier's cases refreshed into its archive (`make figures TIER=resolved STORE=archive`):
# every case is stored in data-resolved/ as soon as its analyses end (figures/store_case.cmake),
# and a finished case is not run again (figures/run_case.cmake, RESUME), so that the same command
# continues a killed refresh.
option(GRANULAR_STORE_ARCHIVE "resolved tier: store every finished case in data-resolved/ and keep finished runs" OFF)
set(fig_store_dir ${PROJECT_SOURCE_DIR}/data-resolved)
set(fig_data_small ${PROJECT_SOURCE_DIR}/data-small)

# ---- tiers and the runs the figures share -----------------------------------------------------
include(${CMAKE_CURRENT_SOURCE_DIR}/tiers.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/figdata.cmake)

# ---- the figures ------------------------------------------------------------------------------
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
  if(GRANULAR_ENGINE STREQUAL "lammps")
    granular_add_skip(${fig} check.regression
      "the references of data-small/ and data-resolved/ are granular-sim's trajectories; this build runs LAMMPS: the statistical checks (check.claims) still apply")
  elseif(NOT GRANULAR_MARCH STREQUAL "x86-64-v3" OR NOT CMAKE_BUILD_TYPE STREQUAL "Release")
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
# Fig. E (beyond the paper): the layer-mean fluctuation behind the paper's conjecture.
add_subdirectory(figE)
# Fig. B (the reproduction's own): what the verdicts of Figs. 3 and 4 rest on; its runs are the
# resolved tier's (resolved_basis.cmake).
if(GRANULAR_TIER STREQUAL "resolved")
  add_subdirectory(figB)
  # Fig. D (the reproduction's own): the design study of the slope claims (figD/design.cmake).
  add_subdirectory(figD)
endif()
# The speed-against-error study: the small tier's set that tier's timestep; the resolved tier's
# is the longer one of figures/speed_vs_error/README.md (stored in data-resolved/speed_vs_error/).
if(GRANULAR_TIER STREQUAL "small" OR GRANULAR_TIER STREQUAL "resolved")
  add_subdirectory(speed_vs_error)
endif()
add_subdirectory(tests)
add_subdirectory(${PROJECT_SOURCE_DIR}/paper ${CMAKE_BINARY_DIR}/paper-build)

# With LAMMPS every run step holds the launcher's ranks: CTest runs as many steps at once as
# -j allows cores.
if(GRANULAR_ENGINE STREQUAL "lammps")
  get_property(fig_tests DIRECTORY PROPERTY TESTS)
  foreach(t IN LISTS fig_tests)
    if(t MATCHES "^figdata\\..*\\.run$")
      set_tests_properties(${t} PROPERTIES PROCESSORS ${fig_launch_ranks})
    endif()
  endforeach()
endif()
