# Speed against error (label `figure`): homogeneous shear at phi = 0.55, a reference run and runs
# that change one setting at a time, then the best combination; `granular-analysis speed-error`
# compares T, p, D_yy and D_xx with the reference against the cost of each run. See README.md.
#
# Every run is `granular-sim run sim/scenes/homogeneous_shear.toml` with these overrides; the
# base of the one-at-a-time runs is the small tier of the figures (10 d cell, dt = t_c/50,
# tau_gamma/tau_s = 1e3, 5 strain of preparation, 25 measured, a frame every 0.1 strain).
set(sve_phi 0.55)
if(GRANULAR_TIER STREQUAL "resolved")
  # The resolved study: a reference long enough to know D_yy to about 3% (the small study's
  # 40-strain reference gives 12.6%; the interval shrinks as 1/sqrt(strain): 700 strain), and the
  # settings the figures could relax, each over 260 strain so that its own interval on D_yy is
  # about 4% and the combined one about 5%. The stiffness is left out: the small study resolves
  # its effect already.
  set(sve_cases
    # name      cell  dt/t_c  gdot       prepare  measure  sample
    "reference  10    0.01    1e-3       10       700      0.2"
    "base       10    0.02    1e-3       5        260      0.2"
    "dt_tc10    10    0.1     1e-3       5        260      0.2"
    "dt_tc25    10    0.04    1e-3       5        260      0.2"
    "cell_8     8     0.02    1e-3       5        260      0.2"
    "prepare_1  10    0.02    1e-3       1        260      0.2")
  set(sve_stored ${PROJECT_SOURCE_DIR}/data-resolved/speed_vs_error)
  set(sve_tolerances ${CMAKE_CURRENT_SOURCE_DIR}/tolerances_resolved.toml)
else()
  set(sve_cases
    # name      cell  dt/t_c  gdot       prepare  measure  sample
    "reference  10    0.01    1e-3       10       40       0.1"
    "base       10    0.02    1e-3       5        25       0.1"
    "dt_tc10    10    0.1     1e-3       5        25       0.1"
    "dt_tc25    10    0.04    1e-3       5        25       0.1"
    "stiff_1e2  10    0.02    1e-2       5        25       0.1"
    "stiff_3e2  10    0.02    3.333e-3   5        25       0.1"
    "cell_6     6     0.02    1e-3       5        25       0.1"
    "cell_8     8     0.02    1e-3       5        25       0.1"
    "prepare_1  10    0.02    1e-3       1        25       0.1"
    "measure_10 10    0.02    1e-3       5        10       0.1"
    "sample_0.3 10    0.02    1e-3       5        25       0.3"
    "combined   10    0.04    3.333e-3   5        25       0.1")
  set(sve_stored ${PROJECT_SOURCE_DIR}/data-small/speed_vs_error)
  set(sve_tolerances ${CMAKE_CURRENT_SOURCE_DIR}/tolerances.toml)
endif()

granular_chain(speed_vs_error LABELS figure)
# The study's runs (small tier: about 290 s of one core here, three times that on a 2-GHz Xeon;
# resolved tier: about 35 core-minutes) are stored in data-small/speed_vs_error/<run>/ or
# data-resolved/speed_vs_error/<run>/ (diffusion.json and timing.txt of each); the chain
# summarises the stored runs and reruns the cheapest one, dt_tc10, live, to check that the stored
# ones still are what this code computes (the same scene and seed: the same numbers, or numbers
# within their intervals after a change of the engine); redrawn from the archive, nothing runs.
# `make speed-error [TIER=resolved]` (GRANULAR_SPEED_ERROR_LIVE=ON) runs every run live and
# stores it again.
option(GRANULAR_SPEED_ERROR_LIVE
       "speed-against-error study: run every run live and store it (data-small/ or data-resolved/)" OFF)
set(sve_live_all ${GRANULAR_SPEED_ERROR_LIVE})
if(NOT EXISTS ${sve_stored}/reference/diffusion.json)
  set(sve_live_all ON)
endif()
set(sve_steps)
set(sve_case_args)
foreach(row IN LISTS sve_cases)
  string(REGEX REPLACE " +" ";" f "${row}")
  list(GET f 0 name)
  list(GET f 1 cell)
  list(GET f 2 dt)
  list(GET f 3 gdot)
  list(GET f 4 prepare)
  list(GET f 5 measure)
  list(GET f 6 sample)
  set(live ${sve_live_all})
  if(name STREQUAL "dt_tc10" AND NOT fig_archive_mode)
    set(live ON)
  endif()
  granular_chain_dir(dir speed_vs_error ${name})
  # The reference is the longest run of the study: it starts first.
  set(cost 0)
  if(name STREQUAL "reference")
    set(cost 100000)
  endif()
  if(live)
    granular_add_step(CHAIN speed_vs_error STEP ${name}.run OUTPUT_DIR ${dir} TIMEOUT 3600 COST ${cost}
      COMMAND ${fig_sim} run ${fig_scenes}/homogeneous_shear.toml --out . --quiet --overwrite
              --set "cell.size=[${cell},${cell},${cell}]" --set particles.phi=${sve_phi}
              --set run.dt_over_tc=${dt} --set flow.shear_rate=${gdot}
              --set run.strain_prepare=${prepare} --set run.strain_measure=${measure}
              --set run.sample_every=${sample})
    granular_add_step(CHAIN speed_vs_error STEP ${name}.diffusion OUTPUT_DIR ${dir}
                      REQUIRES ${name}.run TIMEOUT 300
      COMMAND ${fig_analysis} diffusion trajectory.h5 --out .)
    if(GRANULAR_SPEED_ERROR_LIVE)
      file(MAKE_DIRECTORY ${sve_stored}/${name})
      granular_add_step(CHAIN speed_vs_error STEP ${name}.store OUTPUT_DIR ${dir}
                        REQUIRES ${name}.diffusion TIMEOUT 60
        COMMAND ${CMAKE_COMMAND} -E copy diffusion.json timing.txt ${sve_stored}/${name}/)
    endif()
  endif()
  if(sve_live_all)
    list(APPEND sve_steps ${name}.diffusion)
    set(case_dir ${dir})
  else()
    set(case_dir ${sve_stored}/${name})
  endif()
  if(name STREQUAL "reference")
    set(sve_reference ${case_dir})
  else()
    list(APPEND sve_case_args --case ${name}=${case_dir})
  endif()
endforeach()

granular_chain_dir(sve_dir speed_vs_error)
granular_add_step(CHAIN speed_vs_error STEP summary OUTPUT_DIR ${sve_dir} REQUIRES ${sve_steps} TIMEOUT 60
  COMMAND ${fig_analysis} speed-error --reference ${sve_reference} ${sve_case_args} --out .)
granular_add_step(CHAIN speed_vs_error STEP plot OUTPUT_DIR ${sve_dir} REQUIRES summary TIMEOUT 120
  COMMAND ${GNUPLOT} -c ${CMAKE_CURRENT_SOURCE_DIR}/plot.gp ${sve_dir}/speed_vs_error.dat)
granular_add_check(CHAIN speed_vs_error STEP check OUTPUT_DIR ${sve_dir} REQUIRES summary
                   MODE values JSON ${sve_dir}/speed_vs_error.json
                   TOLERANCES ${sve_tolerances})
# The stored runs against this code: the live dt_tc10 run against its stored analysis.
if(NOT sve_live_all AND NOT fig_archive_mode)
  granular_chain_dir(live_dir speed_vs_error dt_tc10)
  granular_add_check(CHAIN speed_vs_error STEP stored.check OUTPUT_DIR ${live_dir}
                     REQUIRES dt_tc10.diffusion LABELS validation MODE compare
                     JSON ${sve_stored}/dt_tc10/diffusion.json ${live_dir}/diffusion.json
                     TOLERANCES ${CMAKE_CURRENT_SOURCE_DIR}/stored_check.toml)
endif()
