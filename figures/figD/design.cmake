# The design study of the slope claims (resolved tier; figures/figD/README.md): short pilots of
# candidate concave flows of the paper's family, from which `granular-analysis scaling
# --design-pilots` measures each candidate's leverage in the bulk layers and chooses the flows that
# decide the claims diffusivity_follows_temperature_yy/_xx (design.json, design.md, Fig. D). The
# candidates and the rule were fixed before any pilot ran (the commit that added this file).
#
#   pilot_phi<phi>_H<H>_g<g>   10 x 10 x (H + 4) d, flow height H, the homogeneous state of its cell
#                              (5 strain, its own seed), then 40 strain of concave flow at g and a
#                              window of 10 strain (a frame every 0.05)
set(design_phis 0.52 0.55 0.58)
set(design_heights 16 24 32)
set(design_gs 1e-06 3e-06 1e-05)
set(design_pilot_prepare 40)
set(design_pilot_measure 10)

set(fig_design_pilot_dirs)
set(design_steps)
set(design_seed 100)
foreach(phi IN LISTS design_phis)
  fig_phi_key(key ${phi})
  foreach(H IN LISTS design_heights)
    math(EXPR Lz "${H} + 4")
    foreach(g IN LISTS design_gs)
      math(EXPR design_seed "${design_seed} + 1")
      set(name pilot_${key}_H${H}_g${g})
      granular_chain_dir(dir figdata ${name})
      if(NOT fig_archive_mode OR EXISTS ${GRANULAR_FROM_ARCHIVE}/figdata/${name}/profiles.json)
        list(APPEND fig_design_pilot_dirs ${dir})
      endif()
      if(fig_archive_mode)
        continue()
      endif()
      granular_chain_dir(init_dir figdata init_${name})
      granular_add_step(CHAIN figdata STEP init_${name}.run OUTPUT_DIR ${init_dir} TIMEOUT ${fig_init_timeout}
                        COST 10000
        COMMAND ${fig_run_plain} -- ${fig_sim} run ${fig_scenes}/homogeneous_shear.toml --out . --quiet --overwrite
                --set "cell.size=[10,10,${Lz}]" --set particles.phi=${phi} --set particles.seed=${design_seed}
                --set run.dt_over_tc=${fig_dt_over_tc} --set run.strain_prepare=${fig_init_prepare}
                --set run.strain_measure=0.5 --set run.sample_every=0.5)
      granular_add_step(CHAIN figdata STEP ${name}.run OUTPUT_DIR ${dir} REQUIRES init_${name}.run
                        TIMEOUT ${fig_concave_timeout} COST 1000
        COMMAND ${fig_run_case_once} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
                --set "cell.size=[10,10,${Lz}]" --set "initial.from=${init_dir}/trajectory.h5"
                --set flow.g=${g} --set particles.phi=${phi} --set particles.seed=${design_seed}
                --set run.dt_over_tc=${fig_dt_over_tc} --set run.strain_prepare=${design_pilot_prepare}
                --set run.strain_measure=${design_pilot_measure} --set run.sample_every=${fig_concave_sample})
      granular_add_step(CHAIN figdata STEP ${name}.profiles OUTPUT_DIR ${dir} REQUIRES ${name}.run
                        TIMEOUT ${fig_analysis_timeout}
        COMMAND ${CMAKE_COMMAND} -P ${fig_allow_split} -- ${fig_analysis} profiles trajectory.h5 --out .)
      fig_store_case(${name} ${dir} ${name}.profiles)
      list(APPEND design_steps ${name}.profiles)
    endforeach()
  endforeach()
endforeach()

# The budget of the chosen 10 d flows, in core-hours of this machine: the study's 4 core-hours where
# make bench's LAMMPS serial row takes 1.7 s, scaled to this machine's row (1.56 s on the machine
# that ran it: 3.67), less the pilots (about 0.4) and the six 20 d replications (about 0.6).
set(design_budget 2.6)
set(fig_design_args)
if(fig_design_pilot_dirs)
  set(fig_design_args --design-pilots ${fig_design_pilot_dirs} --design-budget ${design_budget})
endif()

# ---- the flows the rule chose (chosen.cmake, written by the design study's analysis and kept) ----
#   design_phi<phi>_H<H>_g<g>_s<seed>       10 x 10 x (H + 4) d, its own homogeneous state (5 strain,
#                                            its seed), 60 strain of preparation at g, a window of 60
#                                            strain (prepared longer, up to 3 times, when not stationary)
#   design_L20_phi<phi>_H<H>_g<g>_s<seed>    the six of largest leverage again in 20 x 20 x (H + 4) d:
#                                            2 x 2 copies of the 10 d run's last state, 10 + 25 strain
set(design_flow_prepare 60)
set(design_flow_measure 60)
set(fig_design_flow_dirs)
set(fig_design_L20_dirs)
set(design_chosen)
set(design_L20)
if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/chosen.cmake)
  include(${CMAKE_CURRENT_LIST_DIR}/chosen.cmake)
endif()
foreach(flow IN LISTS design_chosen)
  string(REPLACE ":" ";" parts ${flow})
  list(GET parts 0 phi)
  list(GET parts 1 H)
  list(GET parts 2 g)
  list(GET parts 3 seed)
  fig_phi_key(key ${phi})
  math(EXPR Lz "${H} + 4")
  set(name design_${key}_H${H}_g${g}_s${seed})
  granular_chain_dir(dir figdata ${name})
  if(NOT fig_archive_mode OR EXISTS ${GRANULAR_FROM_ARCHIVE}/figdata/${name}/diffusion.json)
    list(APPEND fig_design_flow_dirs ${dir})
  endif()
  # The 20 d replication of this flow, when the rule chose its candidate for one.
  set(wide_name "")
  foreach(w IN LISTS design_L20)
    if(w STREQUAL "pilot_${key}_H${H}_g${g}")
      set(wide_name design_L20_${key}_H${H}_g${g}_s${seed})
    endif()
  endforeach()
  if(wide_name)
    list(REMOVE_ITEM design_L20 pilot_${key}_H${H}_g${g})
    granular_chain_dir(wide_dir figdata ${wide_name})
    if(NOT fig_archive_mode OR EXISTS ${GRANULAR_FROM_ARCHIVE}/figdata/${wide_name}/diffusion.json)
      list(APPEND fig_design_L20_dirs ${wide_dir})
    endif()
  endif()
  if(fig_archive_mode)
    continue()
  endif()
  granular_chain_dir(init_dir figdata init_${name})
  granular_add_step(CHAIN figdata STEP init_${name}.run OUTPUT_DIR ${init_dir} TIMEOUT ${fig_init_timeout}
                    COST 10000
    COMMAND ${fig_run_plain} -- ${fig_sim} run ${fig_scenes}/homogeneous_shear.toml --out . --quiet --overwrite
            --set "cell.size=[10,10,${Lz}]" --set particles.phi=${phi} --set particles.seed=${seed}
            --set run.dt_over_tc=${fig_dt_over_tc} --set run.strain_prepare=${fig_init_prepare}
            --set run.strain_measure=0.5 --set run.sample_every=0.5)
  granular_add_step(CHAIN figdata STEP ${name}.run OUTPUT_DIR ${dir} REQUIRES init_${name}.run
                    TIMEOUT ${fig_concave_timeout} COST 3000
    COMMAND ${fig_run_case} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
            --set "cell.size=[10,10,${Lz}]" --set "initial.from=${init_dir}/trajectory.h5"
            --set flow.g=${g} --set particles.phi=${phi} --set particles.seed=${seed}
            --set run.dt_over_tc=${fig_dt_over_tc} --set run.strain_prepare=${design_flow_prepare}
            --set run.strain_measure=${design_flow_measure} --set run.sample_every=${fig_concave_sample})
  basis_concave_analyses(${name} ${dir})
  list(APPEND design_steps ${name}.diffusion)
  if(wide_name)
    granular_add_step(CHAIN figdata STEP ${wide_name}.run OUTPUT_DIR ${wide_dir} REQUIRES ${name}.run
                      TIMEOUT ${fig_concave_timeout} COST 15000
      COMMAND ${fig_run_case} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
              --set "cell.size=[20,20,${Lz}]" --set "initial.from=${dir}/trajectory.h5" --set "initial.tile=[2,2]"
              --set flow.g=${g} --set particles.phi=${phi} --set particles.seed=${seed}
              --set run.dt_over_tc=${fig_dt_over_tc} --set run.strain_prepare=${basis_L20_prepare}
              --set run.strain_measure=${basis_L20_measure} --set run.sample_every=${fig_concave_sample})
    basis_concave_analyses(${wide_name} ${wide_dir})
    list(APPEND design_steps ${wide_name}.diffusion)
  endif()
endforeach()
if(fig_design_flow_dirs)
  list(APPEND fig_design_args --design-flows ${fig_design_flow_dirs})
endif()
if(fig_design_L20_dirs)
  list(APPEND fig_design_args --design-flows-L20 ${fig_design_L20_dirs})
endif()
