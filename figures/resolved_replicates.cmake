# Replicates and the paper's protocol (resolved tier; paper/methods.md, sections 9 and 11).
# Included by figures/figdata.cmake after resolved_basis.cmake; every case is stored in the archive
# as it ends (`make figures TIER=resolved STORE=archive`), and the scaling takes them with
# --replicates (a second seed of a case already in the tier) and --paper-protocol:
#
#   g0_phi550_s2, g0_L20_phi550_s2
#                  the concave geometry at g = 0, phi 0.55, in the 10 x 10 x 20 d and the
#                  20 x 20 x 20 d cells, from a second seed (init_phi550_s2): is the offset of
#                  the 20 d cell from the 10 d one a property of the cell or of one run?
#   concave_L20_phi550_g1e-07_s2
#                  the near-homogeneous concave case in the 20 d cell from the same second seed
#                  (its 10 d state prep_phi550_g1e-07_s2 prepared at g = 1e-7 from init_phi550_s2)
#   concave_phi550_g<g>_s2, concave_phi570_g<g>_s2
#                  the tier's 10 d chains at phi 0.55 and 0.57 (every g, continued in g with the
#                  tier's strains) from a second seed: the seed-to-seed differences of neighbouring
#                  g tell whether a chain's history correlates its runs (the clusters rule of
#                  paper/methods.md, section 9)
#   protocol_phi530_g2e-06
#                  the one run of the tier that stays non-stationary (phi 0.53, g = 2e-6), prepared
#                  as the paper prepared its states: a global strain of 1e4 at its g, from the
#                  homogeneous state, then the tier's window (100 strain, extended up to 3 times)
set(replicate_seed 2)
set(protocol_prepare 10000)

granular_chain_dir(rep_g0_dir figdata g0_phi550_s2)
granular_chain_dir(rep_g0_L20_dir figdata g0_L20_phi550_s2)
granular_chain_dir(rep_L20_dir figdata concave_L20_phi550_g1e-07_s2)
granular_chain_dir(protocol_dir figdata protocol_phi530_g2e-06)
set(replicate_steps)

if(NOT fig_archive_mode)
  granular_chain_dir(rep_init_dir figdata init_phi550_s2)
  granular_add_step(CHAIN figdata STEP init_phi550_s2.run OUTPUT_DIR ${rep_init_dir} TIMEOUT ${fig_init_timeout}
                    COST 10000
    COMMAND ${fig_run_plain} -- ${fig_sim} run ${fig_scenes}/homogeneous_shear.toml --out . --quiet --overwrite
            --set "cell.size=[${fig_concave_cell}]" --set particles.phi=0.55
            --set particles.seed=${replicate_seed} --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${fig_init_prepare} --set run.strain_measure=0.5 --set run.sample_every=0.5)

  # g = 0 in the 10 d cell, then 2 x 2 copies of it in the 20 d cell (as g0_phi550 and g0_L20_phi550).
  granular_add_step(CHAIN figdata STEP g0_phi550_s2.run OUTPUT_DIR ${rep_g0_dir} REQUIRES init_phi550_s2.run
                    TIMEOUT ${fig_concave_timeout} COST 1500
    COMMAND ${fig_run_case} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
            --set "cell.size=[${fig_concave_cell}]" --set "initial.from=${rep_init_dir}/trajectory.h5"
            --set flow.g=0 --set particles.phi=0.55 --set particles.seed=${replicate_seed}
            --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${basis_g0_prepare} --set run.strain_measure=${fig_concave_measure}
            --set run.sample_every=${fig_concave_sample})
  basis_concave_analyses(g0_phi550_s2 ${rep_g0_dir})
  granular_add_step(CHAIN figdata STEP g0_L20_phi550_s2.run OUTPUT_DIR ${rep_g0_L20_dir} REQUIRES g0_phi550_s2.run
                    TIMEOUT ${fig_concave_timeout} COST 1600
    COMMAND ${fig_run_case} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
            --set "cell.size=[20,20,20]" --set "initial.from=${rep_g0_dir}/trajectory.h5" --set "initial.tile=[2,2]"
            --set flow.g=0 --set particles.phi=0.55 --set particles.seed=${replicate_seed}
            --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${basis_L20_prepare} --set run.strain_measure=${basis_L20_measure}
            --set run.sample_every=${fig_concave_sample})
  basis_concave_analyses(g0_L20_phi550_s2 ${rep_g0_L20_dir})

  # g = 1e-7 in the 20 d cell (as concave_L20_phi550_g1e-07: a 10 d state prepared over 40 strain).
  granular_chain_dir(rep_prep_dir figdata prep_phi550_g1e-07_s2)
  granular_add_step(CHAIN figdata STEP prep_phi550_g1e-07_s2.run OUTPUT_DIR ${rep_prep_dir}
                    REQUIRES init_phi550_s2.run TIMEOUT ${fig_concave_timeout} COST 20000
    COMMAND ${fig_run_case_once} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
            --set "cell.size=[${fig_concave_cell}]" --set "initial.from=${rep_init_dir}/trajectory.h5"
            --set flow.g=1e-07 --set particles.phi=0.55 --set particles.seed=${replicate_seed}
            --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=40 --set run.strain_measure=0.5 --set run.sample_every=0.5)
  granular_add_step(CHAIN figdata STEP concave_L20_phi550_g1e-07_s2.run OUTPUT_DIR ${rep_L20_dir}
                    REQUIRES prep_phi550_g1e-07_s2.run TIMEOUT ${fig_concave_timeout} COST 15000
    COMMAND ${fig_run_case} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
            --set "cell.size=[20,20,20]" --set "initial.from=${rep_prep_dir}/trajectory.h5" --set "initial.tile=[2,2]"
            --set flow.g=1e-07 --set particles.phi=0.55 --set particles.seed=${replicate_seed}
            --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${basis_L20_prepare} --set run.strain_measure=${basis_L20_measure}
            --set run.sample_every=${fig_concave_sample})
  basis_concave_analyses(concave_L20_phi550_g1e-07_s2 ${rep_L20_dir})

  # The paper's protocol for the run that stays non-stationary: 1e4 strain of preparation at its g
  # from the homogeneous state of its cell (init_phi530, the tier's), then the tier's window.
  granular_chain_dir(init530_dir figdata init_phi530)
  granular_add_step(CHAIN figdata STEP protocol_phi530_g2e-06.run OUTPUT_DIR ${protocol_dir}
                    REQUIRES init_phi530.run TIMEOUT 43200 COST 100000
    COMMAND ${fig_run_case} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
            --set "cell.size=[${fig_concave_cell}]" --set "initial.from=${init530_dir}/trajectory.h5"
            --set flow.g=2e-06 --set particles.phi=0.53 --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${protocol_prepare} --set run.strain_measure=${fig_concave_measure}
            --set run.sample_every=${fig_concave_sample})
  basis_concave_analyses(protocol_phi530_g2e-06 ${protocol_dir})
  list(APPEND replicate_steps g0_phi550_s2.diffusion g0_L20_phi550_s2.diffusion
              concave_L20_phi550_g1e-07_s2.diffusion protocol_phi530_g2e-06.diffusion)
endif()

# The second-seed chains, as the tier's (figdata.cmake), from init_phi<phi>_s2.
set(replicate_chain_phis 0.55 0.57)
set(replicate_chain_names)
foreach(phi IN LISTS replicate_chain_phis)
  fig_phi_key(key ${phi})
  if(NOT fig_archive_mode AND NOT key STREQUAL "phi550")
    granular_chain_dir(init_dir figdata init_${key}_s2)
    granular_add_step(CHAIN figdata STEP init_${key}_s2.run OUTPUT_DIR ${init_dir} TIMEOUT ${fig_init_timeout}
                      COST 10000
      COMMAND ${fig_run_plain} -- ${fig_sim} run ${fig_scenes}/homogeneous_shear.toml --out . --quiet --overwrite
              --set "cell.size=[${fig_concave_cell}]" --set particles.phi=${phi}
              --set particles.seed=${replicate_seed} --set run.dt_over_tc=${fig_dt_over_tc}
              --set run.strain_prepare=${fig_init_prepare} --set run.strain_measure=0.5 --set run.sample_every=0.5)
  endif()
  set(from init_${key}_s2)
  foreach(gp IN ITEMS 1e-07:20 1e-06:30 2e-06:30 3e-06:40 5e-06:60 1e-05:80)
    string(REPLACE ":" ";" parts ${gp})
    list(GET parts 0 g)
    list(GET parts 1 prepare)
    set(name concave_${key}_g${g}_s2)
    list(APPEND replicate_chain_names ${name})
    if(fig_archive_mode)
      continue()
    endif()
    granular_chain_dir(dir figdata ${name})
    granular_chain_dir(from_dir figdata ${from})
    granular_add_step(CHAIN figdata STEP ${name}.run OUTPUT_DIR ${dir} REQUIRES ${from}.run
                      TIMEOUT ${fig_concave_timeout} COST 2000
      COMMAND ${fig_run_case} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
              --set "cell.size=[${fig_concave_cell}]" --set "initial.from=${from_dir}/trajectory.h5"
              --set flow.g=${g} --set particles.phi=${phi} --set particles.seed=${replicate_seed}
              --set run.dt_over_tc=${fig_dt_over_tc} --set run.strain_prepare=${prepare}
              --set run.strain_measure=${fig_concave_measure} --set run.sample_every=${fig_concave_sample})
    basis_concave_analyses(${name} ${dir})
    list(APPEND replicate_steps ${name}.diffusion)
    set(from ${name})
  endforeach()
endforeach()

# What the scaling takes from these runs: in an archive, the cases it holds (a case still running
# when the archive was written is left out, and its claim says so).
set(replicate_names g0_phi550_s2 g0_L20_phi550_s2 concave_L20_phi550_g1e-07_s2 ${replicate_chain_names})
set(fig_replicate_args)
foreach(name IN LISTS replicate_names)
  if(NOT fig_archive_mode OR EXISTS ${GRANULAR_FROM_ARCHIVE}/figdata/${name}/diffusion.json)
    granular_chain_dir(dir figdata ${name})
    list(APPEND fig_replicate_args ${dir})
  endif()
endforeach()
if(fig_replicate_args)
  list(PREPEND fig_replicate_args --replicates)
endif()
if(NOT fig_archive_mode OR EXISTS ${GRANULAR_FROM_ARCHIVE}/figdata/protocol_phi530_g2e-06/diffusion.json)
  list(APPEND fig_replicate_args --paper-protocol ${protocol_dir})
endif()
