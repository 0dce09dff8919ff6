# What the verdicts of Figs. 3 and 4 rest on (resolved tier; figures/README.md, "What the verdicts
# rest on"). Included by figures/figdata.cmake after the tier's own cases; adds to the scaling:
#
#   hs_L20_phi<phi>       homogeneous shear in the paper's 20 d cube at every phi of the tier: the
#                         reference curve at the paper's cell (whole cell) and, by the layer code
#                         (layer-control), the like-for-like reference of the concave layers
#   hs_L10_, hs_L14_      the size study at phi 0.55 and 0.57: 10, 14 and 20 d cubes with the same
#                         preparation, strain and timestep
#   g0_phi<phi>           the concave geometry (particle walls) at g = 0, 10 x 10 x 20 d: plane
#                         shear, where the concave flow has to meet homogeneous shear
#   g0_H24_phi550         the same with the walls 24 d apart (cell 10 x 10 x 28 d)
#   g0_L20_phi550         the same in a 20 x 20 x 20 d cell (2 x 2 copies of g0_phi550, parted)
#   concave_L20_phi<phi>_g<g>
#                         the concave runs that carry the strong-gradient group and their low-g
#                         baselines in the paper's 20 x 20 x 20 d cell: 2 x 2 copies of a 10 d
#                         state prepared at that g (prep_phi<phi>_g<g>, a continuation in g as in
#                         the tier), parted and prepared over 10 strain, then measured over 25
#                         (as many layer pieces as 100 strain of the 10 d cell)
#
# Strains: the whole-cell MSD's statistics scale with particles x strain, so 50 strain of the
# 20 d cube (8300 particles) carry twice the data of the tier's 200 strain of the 10 d cube; every
# cube of the size study has the same 50 strain, so that its fit window (window/4 = 12.5 strain)
# is the same at every size.
set(basis_hom_measure 50)
set(basis_hom_sample ${fig_hom_sample})
set(basis_size_phis 0.55 0.57)
set(basis_size_cells 10 14)
set(basis_g0_phis 0.53 0.55 0.57)
set(basis_g0_prepare 20)
set(basis_L20_prepare 10)
set(basis_L20_measure 25)
# <phi>:<g>:<strain of preparation of the 10 d state>, by increasing g (each from the one before).
set(basis_L20_cases 0.55:1e-07:40 0.55:2e-06:60 0.55:3e-06:60
                    0.57:1e-07:40 0.57:3e-06:80 0.57:5e-06:60 0.57:1e-05:80)

set(basis_hom20_dirs)
set(basis_size_dirs)
set(basis_g0_dirs)
set(basis_L20_dirs)
set(basis_steps)

# ---- homogeneous shear: 20 d at every phi, and the size study --------------------------------
set(basis_hom_cases)
foreach(phi IN LISTS fig_hom_phis)
  list(APPEND basis_hom_cases 20:${phi})
endforeach()
foreach(phi IN LISTS basis_size_phis)
  foreach(L IN LISTS basis_size_cells)
    list(APPEND basis_hom_cases ${L}:${phi})
  endforeach()
endforeach()
foreach(case IN LISTS basis_hom_cases)
  string(REPLACE ":" ";" parts ${case})
  list(GET parts 0 L)
  list(GET parts 1 phi)
  fig_phi_key(key ${phi})
  set(name hs_L${L}_${key})
  granular_chain_dir(dir figdata ${name})
  if(L EQUAL 20)
    list(APPEND basis_hom20_dirs ${dir})
  endif()
  if(phi IN_LIST basis_size_phis)
    list(APPEND basis_size_dirs ${dir})
  endif()
  if(fig_archive_mode)
    continue()
  endif()
  fig_run_command(cmd ${name}
    ${fig_run_plain} -- ${fig_sim} run ${fig_scenes}/homogeneous_shear.toml --out . --quiet --overwrite
            --set "cell.size=[${L},${L},${L}]"
            --set particles.phi=${phi} --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${fig_hom_prepare}
            --set run.strain_measure=${basis_hom_measure}
            --set run.sample_every=${basis_hom_sample})
  math(EXPR cost "${L} * ${L} * ${L} / 8")
  granular_add_step(CHAIN figdata STEP ${name}.run OUTPUT_DIR ${dir} TIMEOUT 3600 COST ${cost}
    COMMAND ${cmd})
  granular_add_step(CHAIN figdata STEP ${name}.diffusion OUTPUT_DIR ${dir}
                    REQUIRES ${name}.run TIMEOUT ${fig_analysis_timeout}
    COMMAND ${fig_analysis} diffusion trajectory.h5 --out .)
  granular_add_step(CHAIN figdata STEP ${name}.layer_control OUTPUT_DIR ${dir}
                    REQUIRES ${name}.run TIMEOUT ${fig_analysis_timeout}
    COMMAND ${fig_analysis} layer-control trajectory.h5 --out .)
  fig_store_case(${name} ${dir} ${name}.diffusion ${name}.layer_control)
  list(APPEND basis_steps ${name}.diffusion ${name}.layer_control)
endforeach()

# ---- concave-geometry runs: the analyses and the store step of one case ----------------------
function(basis_concave_analyses name dir)
  granular_add_step(CHAIN figdata STEP ${name}.profiles OUTPUT_DIR ${dir}
                    REQUIRES ${name}.run TIMEOUT ${fig_analysis_timeout}
    COMMAND ${CMAKE_COMMAND} -P ${fig_allow_split} -- ${fig_analysis} profiles trajectory.h5 --out .)
  granular_add_step(CHAIN figdata STEP ${name}.diffusion OUTPUT_DIR ${dir}
                    REQUIRES ${name}.profiles TIMEOUT ${fig_analysis_timeout}
    COMMAND ${CMAKE_COMMAND} -P ${fig_allow_split} -- ${fig_analysis} diffusion trajectory.h5 --out .
            --min-segments ${fig_min_segments})
  fig_store_case(${name} ${dir} ${name}.diffusion)
endfunction()

# ---- g -> 0: plane shear between the particle walls ------------------------------------------
foreach(phi IN LISTS basis_g0_phis)
  fig_phi_key(key ${phi})
  set(name g0_${key})
  granular_chain_dir(dir figdata ${name})
  list(APPEND basis_g0_dirs ${dir})
  if(fig_archive_mode)
    continue()
  endif()
  granular_chain_dir(init_dir figdata init_${key})
  fig_run_command(cmd ${name}
    ${fig_run_case} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
            --set "cell.size=[${fig_concave_cell}]" --set "initial.from=${init_dir}/trajectory.h5"
            --set flow.g=0 --set particles.phi=${phi} --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${basis_g0_prepare} --set run.strain_measure=${fig_concave_measure}
            --set run.sample_every=${fig_concave_sample})
  granular_add_step(CHAIN figdata STEP ${name}.run OUTPUT_DIR ${dir} REQUIRES init_${key}.run
                    TIMEOUT ${fig_concave_timeout} COST 1500 COMMAND ${cmd})
  basis_concave_analyses(${name} ${dir})
  list(APPEND basis_steps ${name}.diffusion)
endforeach()

# The walls 24 d apart: its own homogeneous initial state in the 10 x 10 x 28 d cell.
granular_chain_dir(g0_H24_dir figdata g0_H24_phi550)
granular_chain_dir(g0_L20_dir figdata g0_L20_phi550)
list(APPEND basis_g0_dirs ${g0_H24_dir} ${g0_L20_dir})
if(NOT fig_archive_mode)
  granular_chain_dir(init_H28_dir figdata init_H28_phi550)
  granular_add_step(CHAIN figdata STEP init_H28_phi550.run OUTPUT_DIR ${init_H28_dir} TIMEOUT ${fig_init_timeout}
                    COST 10000
    COMMAND ${fig_run_plain} -- ${fig_sim} run ${fig_scenes}/homogeneous_shear.toml --out . --quiet --overwrite
            --set "cell.size=[10,10,28]" --set particles.phi=0.55 --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${fig_init_prepare} --set run.strain_measure=0.5 --set run.sample_every=0.5)
  granular_add_step(CHAIN figdata STEP g0_H24_phi550.run OUTPUT_DIR ${g0_H24_dir} REQUIRES init_H28_phi550.run
                    TIMEOUT ${fig_concave_timeout} COST 1600
    COMMAND ${fig_run_case} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
            --set "cell.size=[10,10,28]" --set "initial.from=${init_H28_dir}/trajectory.h5"
            --set flow.g=0 --set particles.phi=0.55 --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${basis_g0_prepare} --set run.strain_measure=${fig_concave_measure}
            --set run.sample_every=${fig_concave_sample})
  basis_concave_analyses(g0_H24_phi550 ${g0_H24_dir})
  granular_chain_dir(g0_dir figdata g0_phi550)
  granular_add_step(CHAIN figdata STEP g0_L20_phi550.run OUTPUT_DIR ${g0_L20_dir} REQUIRES g0_phi550.run
                    TIMEOUT ${fig_concave_timeout} COST 1600
    COMMAND ${fig_run_case} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
            --set "cell.size=[20,20,20]" --set "initial.from=${g0_dir}/trajectory.h5" --set "initial.tile=[2,2]"
            --set flow.g=0 --set particles.phi=0.55 --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${basis_L20_prepare} --set run.strain_measure=${basis_L20_measure}
            --set run.sample_every=${fig_concave_sample})
  basis_concave_analyses(g0_L20_phi550 ${g0_L20_dir})
  list(APPEND basis_steps g0_H24_phi550.diffusion g0_L20_phi550.diffusion)
endif()

# ---- the concave runs in the paper's 20 x 20 x 20 d cell ------------------------------------
set(previous_phi "")
foreach(case IN LISTS basis_L20_cases)
  string(REPLACE ":" ";" parts ${case})
  list(GET parts 0 phi)
  list(GET parts 1 g)
  list(GET parts 2 prepare)
  fig_phi_key(key ${phi})
  set(name concave_L20_${key}_g${g})
  set(prep prep_${key}_g${g})
  granular_chain_dir(dir figdata ${name})
  list(APPEND basis_L20_dirs ${dir})
  if(fig_archive_mode)
    continue()
  endif()
  if(phi STREQUAL previous_phi)
    set(from ${previous_prep})
  else()
    set(from init_${key})
  endif()
  granular_chain_dir(from_dir figdata ${from})
  granular_chain_dir(prep_dir figdata ${prep})
  # The 10 d state at this g: a short window (one frame after the preparation) is all it needs.
  granular_add_step(CHAIN figdata STEP ${prep}.run OUTPUT_DIR ${prep_dir} REQUIRES ${from}.run
                    TIMEOUT ${fig_concave_timeout} COST 20000
    COMMAND ${fig_run_case_once} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
            --set "cell.size=[${fig_concave_cell}]" --set "initial.from=${from_dir}/trajectory.h5"
            --set flow.g=${g} --set particles.phi=${phi} --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${prepare} --set run.strain_measure=0.5 --set run.sample_every=0.5)
  granular_add_step(CHAIN figdata STEP ${name}.run OUTPUT_DIR ${dir} REQUIRES ${prep}.run
                    TIMEOUT ${fig_concave_timeout} COST 15000
    COMMAND ${fig_run_case} -- ${fig_sim} run ${fig_scenes}/concave_flow.toml --out . --quiet --overwrite
            --set "cell.size=[20,20,20]" --set "initial.from=${prep_dir}/trajectory.h5" --set "initial.tile=[2,2]"
            --set flow.g=${g} --set particles.phi=${phi} --set run.dt_over_tc=${fig_dt_over_tc}
            --set run.strain_prepare=${basis_L20_prepare} --set run.strain_measure=${basis_L20_measure}
            --set run.sample_every=${fig_concave_sample})
  basis_concave_analyses(${name} ${dir})
  list(APPEND basis_steps ${name}.diffusion)
  set(previous_phi ${phi})
  set(previous_prep ${prep})
endforeach()

# What the scaling step takes from these runs.
set(fig_basis_args --homogeneous-L20 ${basis_hom20_dirs} --size-study ${basis_size_dirs}
                   --g0 ${basis_g0_dirs} --concave-L20 ${basis_L20_dirs})
