# Cross-engine tests: the checker (granular-check), the LAMMPS reference deck and its importer,
# and the `validation` chain (granular-sim against LAMMPS on the same homogeneous shear).
# Chains are declared with the helpers of GranularTests.cmake; their outputs go under
# ${CMAKE_BINARY_DIR}/runs/<chain>/.

include(${CMAKE_CURRENT_SOURCE_DIR}/GranularTests.cmake)
get_filename_component(granular_root ${CMAKE_CURRENT_SOURCE_DIR} DIRECTORY)

add_executable(granular-check src/check.cpp)
target_link_libraries(granular-check PRIVATE
  CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus granular_input_error)

# Two trajectories bit for bit, for the resume tests (sim/tests): the trajectory library's
# comparison (its HDF5 layer), nothing of the engine or the analysis.
add_executable(granular-trajectory-compare src/trajectory_compare.cpp)
target_link_libraries(granular-trajectory-compare PRIVATE granular_trajectory)

set(GRANULAR_LAMMPS_DECK ${granular_root}/lammps/decks/homogeneous_shear.lmp)
set(check_data ${CMAKE_CURRENT_SOURCE_DIR}/data/check)
set(import_data ${CMAKE_CURRENT_SOURCE_DIR}/data/import_lammps)

# Executables of the other parts, by target when they exist (build/bin/...).
if(TARGET granular-sim)
  set(granular_sim_exe $<TARGET_FILE:granular-sim>)
else()
  set(granular_sim_exe ${CMAKE_BINARY_DIR}/bin/granular-sim)
endif()
if(TARGET granular-analysis)
  set(granular_analysis_exe $<TARGET_FILE:granular-analysis>)
else()
  set(granular_analysis_exe ${CMAKE_BINARY_DIR}/bin/granular-analysis)
endif()

# ---- the house: no include runs up (ARCHITECTURE.md) --------------------------------------------
add_test(NAME architecture.include_graph
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/include_graph.cmake)
set_tests_properties(architecture.include_graph PROPERTIES LABELS quick
                     PASS_REGULAR_EXPRESSION "include graph: no arrow runs up")
# Its twin on a planted tree (data/include_graph/): an engine include in the trajectory library and
# a tier include in the analysis's core must both be named.
add_test(NAME architecture.include_graph.planted
         COMMAND ${CMAKE_COMMAND} -DEXPECT_RC=1
                 "-DEXPECT_REGEX=trajectory/src/upward.cpp: #include .granular_sim/system.hpp. .may include: granular_trajectory.*analysis/src/core/upward.cpp: #include .granular_analysis/tier/scaling.hpp. .may include: core."
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake --
                 ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/data/include_graph
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/include_graph.cmake)
set_tests_properties(architecture.include_graph.planted PROPERTIES LABELS quick)

# ---- the checker itself (fast, label quick) ----------------------------------------------------
add_test(NAME check.compare_pass
         COMMAND granular-check compare ${check_data}/a.json ${check_data}/b_close.json
                 --tolerances ${CMAKE_CURRENT_SOURCE_DIR}/validation_homogeneous.toml)
add_test(NAME check.compare_fail
         COMMAND granular-check compare ${check_data}/a.json ${check_data}/b_far.json
                 --tolerances ${CMAKE_CURRENT_SOURCE_DIR}/validation_homogeneous.toml)
set_tests_properties(check.compare_fail PROPERTIES WILL_FAIL TRUE)
add_test(NAME check.values_pass
         COMMAND granular-check values ${check_data}/a.json --tolerances ${check_data}/values.toml)
add_test(NAME check.values_fail
         COMMAND granular-check values ${check_data}/a.json --tolerances ${check_data}/values_fail.toml)
set_tests_properties(check.values_fail PROPERTIES WILL_FAIL TRUE)
add_test(NAME check.missing_path
         COMMAND granular-check compare ${check_data}/a.json ${check_data}/b_close.json
                 --tolerances ${check_data}/missing_path.toml)
set_tests_properties(check.missing_path PROPERTIES
  PASS_REGULAR_EXPRESSION "a.json: no value at 'D.zx.value'")
set_tests_properties(check.compare_pass check.compare_fail check.values_pass check.values_fail
                     check.missing_path PROPERTIES LABELS "quick;check")

# check_run(<name> <exit code> <output regex> <granular-check argument>...): check.<name> passes
# when the checker exits with <exit code> and its output matches <output regex>.
function(check_run name rc regex)
  add_test(NAME check.${name}
           COMMAND ${CMAKE_COMMAND} -DEXPECT_RC=${rc} "-DEXPECT_REGEX=${regex}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake --
                   $<TARGET_FILE:granular-check> ${ARGN})
  set_tests_properties(check.${name} PROPERTIES LABELS "quick;check")
endfunction()

# Elements of an array of named objects (a claim's parts, by "name"; its alternatives, by "id")
# are looked up by name; a position in their place is refused.
check_run(named_pass 0 "PASS claims.profiles.parts.ratio.value.*PASS claims.profiles.alternatives.other_g0.parts.slope.value"
          values ${check_data}/named.json --tolerances ${check_data}/named_pass.toml)
check_run(named_position 2 "'claims.profiles.parts.1.value': '1' is a position, name the element .its elements are named: share, ratio."
          values ${check_data}/named.json --tolerances ${check_data}/named_position.toml)
check_run(named_missing 2 "'claims.profiles.parts.slope.value': no element named 'slope' .its elements are named: share, ratio."
          values ${check_data}/named.json --tolerances ${check_data}/named_missing.toml)

# `expect`: a verdict string, equal or not.
check_run(expect_pass 0 "PASS verdict +value=\"reproduced\" expect=\"reproduced\""
          values ${check_data}/verdict.json --tolerances ${check_data}/expect_pass.toml)
check_run(expect_fail 1 "FAIL verdict +value=\"reproduced\" expect=\"not reproduced\""
          values ${check_data}/verdict.json --tolerances ${check_data}/expect_fail.toml)
check_run(bad_mutation 2 "quantity #1: mutation 'triple' is not one of negate, halve, double"
          values ${check_data}/a.json --tolerances ${check_data}/mutate_bad.toml)
# --mutate: exit 1 when the check passes and rejects every mutation, 0 otherwise.
check_run(mutate.decorative_min 0 "ACCEPTED T_over_gdot2_d2 +halve +value=0.175 +min=0 max=10\n.*1 of 2 mutations rejected"
          values ${check_data}/a.json --tolerances ${check_data}/mutate_decorative.toml --mutate)
check_run(mutate.untested_bound 0 "UNTESTED T_over_gdot2_d2 +min=0 rejects none of the mutations.*1 of 1 mutations rejected over 1 quantities. rejecting none: T_over_gdot2_d2 .min=0."
          values ${check_data}/a.json --tolerances ${check_data}/mutate_untested.toml --mutate)
check_run(mutate.caught 1 "6 of 6 mutations rejected over 3 quantities\nmutation check passed"
          values ${check_data}/a.json --tolerances ${check_data}/mutate_caught.toml --mutate)
check_run(mutate.compare_caught 1 "REJECTED D_yy +halve +A=3e-05 +B=1.65e-05 .*10 of 10 mutations rejected"
          compare ${check_data}/a.json ${check_data}/b_close.json
          --tolerances ${CMAKE_CURRENT_SOURCE_DIR}/validation_homogeneous.toml --mutate)
check_run(mutate.add_set 1 "REJECTED D_xz +add:2e-5 +value=1.5e-05 .*REJECTED D.yy.alpha +set:0.5 +value=0.5 .*below min=0.9.*6 of 6 mutations rejected"
          values ${check_data}/a.json --tolerances ${check_data}/mutate_add_set.toml --mutate)
check_run(mutate.add_accepted 0 "ACCEPTED D_xz +add:1e-6 +value=-4e-06 "
          values ${check_data}/a.json --tolerances ${check_data}/mutate_add_accepted.toml --mutate)
check_run(mutate.expect 1 "REJECTED verdict +string +value=\"mutated\" expect=\"reproduced\" -- differs from expect.*3 of 3 mutations rejected over 2 quantities\nmutation check passed"
          values ${check_data}/verdict.json --tolerances ${check_data}/expect_pass.toml --mutate)
check_run(mutate.unmutated_fails 0 "mutation check not conclusive: the unmutated check fails"
          values ${check_data}/a.json --tolerances ${check_data}/values_fail.toml --mutate)
check_run(mutate.input_error 0 "unusable input.*a.json: no value at 'D.zx.value'"
          compare ${check_data}/a.json ${check_data}/b_close.json
          --tolerances ${check_data}/missing_path.toml --mutate)
check_run(mutate.bad_mutation 0 "unusable input.*mutation 'triple' is not one of"
          values ${check_data}/a.json --tolerances ${check_data}/mutate_bad.toml --mutate)

# ---- importer on hand-written dumps (fast, label quick) -----------------------------------------
if(TARGET granular-analysis)
  granular_chain(import_lammps LABELS quick import_lammps)
  granular_chain_dir(dir import_lammps)
  granular_add_step(CHAIN import_lammps STEP tiny OUTPUT_DIR ${dir}/tiny TIMEOUT 60
    COMMAND ${granular_analysis_exe} import-lammps ${import_data}/tiny.dump
            --stress ${import_data}/tiny_stress.txt --deck ${import_data}/tiny_deck.lmp --out .)
  foreach(bad IN ITEMS malformed missing_column different_n)
    set(expect_malformed "tiny_malformed.dump: line [0-9]+: malformed atom line")
    set(expect_missing_column "tiny_missing_column.dump: line [0-9]+: missing column 'f_vpa'")
    set(expect_different_n "tiny_different_n.dump: frame at timestep 110 .*3 atoms, the first frame has 2")
    add_test(NAME import_lammps.${bad}
             COMMAND ${granular_analysis_exe} import-lammps ${import_data}/tiny_${bad}.dump
                     --stress ${import_data}/tiny_stress.txt --deck ${import_data}/tiny_deck.lmp
                     --out ${dir}/${bad})
    set_tests_properties(import_lammps.${bad} PROPERTIES
      PASS_REGULAR_EXPRESSION "${expect_${bad}}" LABELS "quick;import_lammps" TIMEOUT 60)
  endforeach()
  # Damaged inputs (import_faults.cmake, label stability): non-finite or impossible values, an atom
  # count the file cannot hold, a deck of another run; each refused in one line, no trajectory.
  foreach(case IN ITEMS stress_nan negative_mass zero_diameter huge_image fractional_image negative_gdot
                        atom_count_beyond_file mass_not_of_its_diameter deck_of_another_run)
    add_test(NAME import_lammps.refused.${case}
             COMMAND ${CMAKE_COMMAND} -DPROGRAM=${granular_analysis_exe} -DDATA=${import_data}
                     -DDIR=${dir}/refused_${case} -DCASE=${case} -P ${CMAKE_CURRENT_SOURCE_DIR}/import_faults.cmake)
    set_tests_properties(import_lammps.refused.${case} PROPERTIES LABELS "quick;import_lammps;stability" TIMEOUT 60)
  endforeach()
  # The folder form (the folder of an exported deck finds its own files; validation_export's
  # concave import uses it): a folder without the exported dump, and a dump file without --stress.
  add_test(NAME import_lammps.folder_without_dump
           COMMAND ${granular_analysis_exe} import-lammps ${import_data} --out ${dir}/folder)
  add_test(NAME import_lammps.file_without_stress
           COMMAND ${granular_analysis_exe} import-lammps ${import_data}/tiny.dump --out ${dir}/no_stress)
  set_tests_properties(import_lammps.folder_without_dump PROPERTIES
    PASS_REGULAR_EXPRESSION "import_lammps: no dump.meas.lammpstrj: not the folder of a deck of granular-sim export-lammps"
    LABELS "quick;import_lammps" TIMEOUT 60)
  set_tests_properties(import_lammps.file_without_stress PROPERTIES
    PASS_REGULAR_EXPRESSION "tiny.dump: --stress is needed" LABELS "quick;import_lammps" TIMEOUT 60)
endif()

# ---- LAMMPS deck ---------------------------------------------------------------------------
set(lammps_missing_message
    "LAMMPS (lmp) not found: install the Debian package lammps (scripts/install-deps)")

# Arguments of one LAMMPS run of the deck in the step's output folder (the cwd).
function(granular_lammps_command var)
  set(${var} ${LAMMPS_EXECUTABLE} -in ${GRANULAR_LAMMPS_DECK} -log log.lammps -screen none
             -var outdir . ${ARGN} PARENT_SCOPE)
endfunction()

# Smoke chain (about 10 s): the deck runs through compression, preparation and a short
# measuring window, and the importer converts its output.
granular_chain(lammps_smoke LABELS validation lammps)
if(LAMMPS_EXECUTABLE)
  granular_chain_dir(dir lammps_smoke)
  granular_lammps_command(cmd -var N 300 -var L 7 -var phi 0.5 -var strain_compress 0.2
                          -var strain_prepare 0.2 -var strain_measure 0.5 -var sample_every 0.05)
  granular_add_step(CHAIN lammps_smoke STEP run OUTPUT_DIR ${dir} LOG log.lammps TIMEOUT 300
                    COMMAND ${cmd})
  if(TARGET granular-analysis)
    granular_add_step(CHAIN lammps_smoke STEP import OUTPUT_DIR ${dir} REQUIRES run TIMEOUT 120
      COMMAND ${granular_analysis_exe} import-lammps dump.meas.lammpstrj --stress stress.txt
              --deck ${GRANULAR_LAMMPS_DECK} --out .)
  endif()
else()
  granular_add_skip(lammps_smoke run "${lammps_missing_message}")
endif()

# ---- validation chain: granular-sim against LAMMPS ----------------------------------------
# The same homogeneous shear in both engines, then granular-analysis diffusion on each, then
# granular-check compare with validation_homogeneous.toml. Strains are chosen for a run of a few
# minutes per engine on one core (LAMMPS: about 3.3 s per strain unit at N = 1040).
set(GRANULAR_VALIDATION_PHI 0.55 CACHE STRING "validation chain: solid fraction")
set(GRANULAR_VALIDATION_CELL 10 CACHE STRING "validation chain: cubic cell edge (d)")
set(GRANULAR_VALIDATION_N 1040 CACHE STRING "validation chain: LAMMPS particle count (phi*V/(pi/6*1.01))")
set(GRANULAR_VALIDATION_SHEAR_RATE 1.0e-3 CACHE STRING "validation chain: shear rate")
set(GRANULAR_VALIDATION_DT 0.0447142515 CACHE STRING "validation chain: LAMMPS timestep (t_c/50)")
set(GRANULAR_VALIDATION_STRAIN_PREPARE 10 CACHE STRING "validation chain: preparation strain")
set(GRANULAR_VALIDATION_STRAIN_MEASURE 40 CACHE STRING "validation chain: measuring strain")
set(GRANULAR_VALIDATION_SAMPLE_EVERY 0.1 CACHE STRING "validation chain: strain between frames")
set(GRANULAR_VALIDATION_SEED 12345 CACHE STRING "validation chain: LAMMPS seed")

granular_chain(validation LABELS validation)
set(cell ${GRANULAR_VALIDATION_CELL})
# The LAMMPS side is the longest step of the suite (about 100 s on a fast core, 325 s on a 2-GHz
# Xeon): its analysis is stored in data-small/validation/lammps/diffusion.json and compared with
# a live granular-sim run, while lammps_smoke above keeps running the deck itself. Refresh the
# stored side after a change of the deck or of the analysis with `make lammps-reference`
# (GRANULAR_VALIDATION_LAMMPS_LIVE=ON runs LAMMPS here and stores its analysis).
option(GRANULAR_VALIDATION_LAMMPS_LIVE
       "validation chain: run LAMMPS and store its analysis in data-small/validation/lammps/" OFF)
set(lammps_stored ${granular_root}/data-small/validation/lammps/diffusion.json)
set(lammps_live OFF)
if(LAMMPS_EXECUTABLE AND (GRANULAR_VALIDATION_LAMMPS_LIVE OR NOT EXISTS ${lammps_stored}))
  set(lammps_live ON)
endif()
if(lammps_live OR EXISTS ${lammps_stored})
  granular_chain_dir(lammps_dir validation lammps)
  granular_chain_dir(sim_dir validation granular-sim)
  if(lammps_live)
    granular_lammps_command(cmd
      -var N ${GRANULAR_VALIDATION_N} -var L ${cell} -var phi ${GRANULAR_VALIDATION_PHI}
      -var seed ${GRANULAR_VALIDATION_SEED} -var gdot ${GRANULAR_VALIDATION_SHEAR_RATE}
      -var dt ${GRANULAR_VALIDATION_DT}
      -var strain_prepare ${GRANULAR_VALIDATION_STRAIN_PREPARE}
      -var strain_measure ${GRANULAR_VALIDATION_STRAIN_MEASURE}
      -var sample_every ${GRANULAR_VALIDATION_SAMPLE_EVERY})
    granular_add_step(CHAIN validation STEP lammps.run OUTPUT_DIR ${lammps_dir} LOG log.lammps
                      TIMEOUT 3600 COST 5000 COMMAND ${cmd})
    granular_add_step(CHAIN validation STEP lammps.import OUTPUT_DIR ${lammps_dir}
                      REQUIRES lammps.run TIMEOUT 600
      COMMAND ${granular_analysis_exe} import-lammps dump.meas.lammpstrj --stress stress.txt
              --deck ${GRANULAR_LAMMPS_DECK} --out .)
    granular_add_step(CHAIN validation STEP lammps.analysis OUTPUT_DIR ${lammps_dir}
                      REQUIRES lammps.import TIMEOUT 1200
      COMMAND ${granular_analysis_exe} diffusion trajectory.h5 --out .)
    set(lammps_json ${lammps_dir}/diffusion.json)
    set(lammps_ready lammps.analysis)
    if(GRANULAR_VALIDATION_LAMMPS_LIVE)
      granular_add_step(CHAIN validation STEP lammps.store OUTPUT_DIR ${lammps_dir}
                        REQUIRES lammps.analysis TIMEOUT 60
        COMMAND ${CMAKE_COMMAND} -E copy diffusion.json ${lammps_stored})
    endif()
  else()
    set(lammps_json ${lammps_stored})
    set(lammps_ready)
  endif()

  granular_add_step(CHAIN validation STEP granular-sim.run OUTPUT_DIR ${sim_dir} TIMEOUT 3600 COST 3000
    COMMAND ${granular_sim_exe} run ${granular_root}/sim/scenes/homogeneous_shear.toml
            --out . --quiet --overwrite
            --set "cell.size=[${cell},${cell},${cell}]"
            --set particles.phi=${GRANULAR_VALIDATION_PHI}
            --set flow.shear_rate=${GRANULAR_VALIDATION_SHEAR_RATE}
            --set run.strain_prepare=${GRANULAR_VALIDATION_STRAIN_PREPARE}
            --set run.strain_measure=${GRANULAR_VALIDATION_STRAIN_MEASURE}
            --set run.sample_every=${GRANULAR_VALIDATION_SAMPLE_EVERY})
  granular_add_step(CHAIN validation STEP granular-sim.analysis OUTPUT_DIR ${sim_dir}
                    REQUIRES granular-sim.run TIMEOUT 1200
    COMMAND ${granular_analysis_exe} diffusion trajectory.h5 --out .)

  granular_chain_dir(dir validation)
  granular_add_check(CHAIN validation STEP compare OUTPUT_DIR ${dir}
                     REQUIRES ${lammps_ready} granular-sim.analysis
                     MODE compare JSON ${lammps_json} ${sim_dir}/diffusion.json
                     TOLERANCES ${CMAKE_CURRENT_SOURCE_DIR}/validation_homogeneous.toml)
else()
  granular_add_skip(validation lammps "${lammps_missing_message}")
endif()

# ---- validation_export: the export path (granular-sim export-lammps -> LAMMPS on 2 MPI ranks ->
# import-lammps -> analysis) against granular-sim -> analysis, on a small homogeneous shear and a
# small concave flow. Both at gdot = 1e-2, ten times the paper's rate, so that a strain costs a
# tenth of the steps (a 2-rank run of this size is bound by the per-step message latency, not by
# the force loop). Tolerances: validation_export_*.toml beside this file.
find_program(GRANULAR_MPIRUN NAMES mpirun mpiexec)
granular_chain(validation_export LABELS validation lammps)
if(LAMMPS_EXECUTABLE AND GRANULAR_MPIRUN AND TARGET granular-analysis)
  # OpenMPI's root and oversubscription settings and yield_when_idle (a rank that waits for a
  # message does not spin on a core the other rank needs) are set by figures/lammps_run.cmake.
  set(lammps_engine ${CMAKE_COMMAND} -DSIM=${granular_sim_exe} -DANALYSIS=${granular_analysis_exe}
      -DLAMMPS=${LAMMPS_EXECUTABLE} "-DLAUNCH=${GRANULAR_MPIRUN} -np 2"
      -P ${granular_root}/figures/lammps_run.cmake --)
  set(hom_scene ${granular_root}/sim/scenes/homogeneous_shear.toml)
  set(con_scene ${granular_root}/sim/scenes/concave_flow.toml)

  # Homogeneous shear: independent seeds, compared on T, pressure, mu and the diffusivities.
  set(hom_set --set "cell.size=[8,8,8]" --set flow.shear_rate=1e-2 --set run.strain_prepare=5
              --set run.strain_measure=30 --set run.sample_every=0.1)
  granular_chain_dir(hom_sim validation_export homogeneous granular-sim)
  granular_chain_dir(hom_lmp validation_export homogeneous lammps)
  granular_add_step(CHAIN validation_export STEP homogeneous.granular-sim.run OUTPUT_DIR ${hom_sim}
                    TIMEOUT 900
    COMMAND ${granular_sim_exe} run ${hom_scene} --out . --quiet --overwrite ${hom_set} --set particles.seed=1)
  granular_add_step(CHAIN validation_export STEP homogeneous.granular-sim.analysis OUTPUT_DIR ${hom_sim}
                    REQUIRES homogeneous.granular-sim.run TIMEOUT 300
    COMMAND ${granular_analysis_exe} diffusion trajectory.h5 --out .)
  # The LAMMPS side through the figure chains' engine step (figures/lammps_run.cmake: export,
  # LAMMPS on 2 ranks, import), as `make figures ENGINE=lammps` runs every case.
  granular_add_step(CHAIN validation_export STEP homogeneous.lammps.run OUTPUT_DIR ${hom_lmp}
                    LOG log.lammps TIMEOUT 1800 PROCESSORS 2
    COMMAND ${lammps_engine} run ${hom_scene} --out . --quiet --overwrite ${hom_set} --set particles.seed=2)
  granular_add_step(CHAIN validation_export STEP homogeneous.lammps.analysis OUTPUT_DIR ${hom_lmp}
                    REQUIRES homogeneous.lammps.run TIMEOUT 300
    COMMAND ${granular_analysis_exe} diffusion trajectory.h5 --out .)
  granular_chain_dir(hom_dir validation_export homogeneous)
  granular_add_check(CHAIN validation_export STEP homogeneous.compare OUTPUT_DIR ${hom_dir}
                     REQUIRES homogeneous.lammps.analysis homogeneous.granular-sim.analysis
                     MODE compare JSON ${hom_lmp}/diffusion.json ${hom_sim}/diffusion.json
                     TOLERANCES ${CMAKE_CURRENT_SOURCE_DIR}/validation_export_homogeneous.toml)

  # Concave flow: one homogeneous state (granular-sim) is the initial state of both engines.
  set(con_cell --set "cell.size=[6,6,12]" --set flow.shear_rate=1e-2)
  granular_chain_dir(con_init validation_export concave initial)
  granular_chain_dir(con_sim validation_export concave granular-sim)
  granular_chain_dir(con_lmp validation_export concave lammps)
  set(con_set ${con_cell} --set flow.g=2e-4 --set run.strain_prepare=5 --set run.strain_measure=30
              --set run.sample_every=0.05 --set initial.from=${con_init}/trajectory.h5)
  granular_add_step(CHAIN validation_export STEP concave.initial OUTPUT_DIR ${con_init} TIMEOUT 300
    COMMAND ${granular_sim_exe} run ${hom_scene} --out . --quiet --overwrite ${con_cell} --set run.strain_prepare=5
            --set run.strain_measure=0.1 --set run.sample_every=0.05)
  granular_add_step(CHAIN validation_export STEP concave.granular-sim.run OUTPUT_DIR ${con_sim}
                    REQUIRES concave.initial TIMEOUT 900
    COMMAND ${granular_sim_exe} run ${con_scene} --out . --quiet --overwrite ${con_set})
  granular_add_step(CHAIN validation_export STEP concave.lammps.run OUTPUT_DIR ${con_lmp}
                    REQUIRES concave.initial LOG log.lammps TIMEOUT 1800 PROCESSORS 2
    COMMAND ${lammps_engine} run ${con_scene} --out . --quiet --overwrite ${con_set})
  # diffusion runs after profiles: both write into the same folder.
  foreach(engine IN ITEMS granular-sim lammps)
    if(engine STREQUAL "lammps")
      set(ready concave.lammps.run)
      set(dir ${con_lmp})
    else()
      set(ready concave.granular-sim.run)
      set(dir ${con_sim})
    endif()
    granular_add_step(CHAIN validation_export STEP concave.${engine}.profiles OUTPUT_DIR ${dir}
                      REQUIRES ${ready} TIMEOUT 300
      COMMAND ${granular_analysis_exe} profiles trajectory.h5 --out . --snapshot-every 0)
    granular_add_step(CHAIN validation_export STEP concave.${engine}.diffusion OUTPUT_DIR ${dir}
                      REQUIRES concave.${engine}.profiles TIMEOUT 300
      COMMAND ${granular_analysis_exe} diffusion trajectory.h5 --out . --min-segments 200)
  endforeach()
  granular_chain_dir(con_dir validation_export concave)
  foreach(what IN ITEMS profiles diffusion)
    granular_add_check(CHAIN validation_export STEP concave.compare.${what} OUTPUT_DIR ${con_dir}
                       REQUIRES concave.lammps.${what} concave.granular-sim.${what}
                       MODE compare JSON ${con_lmp}/${what}.json ${con_sim}/${what}.json
                       TOLERANCES ${CMAKE_CURRENT_SOURCE_DIR}/validation_export_concave_${what}.toml)
  endforeach()
  # The figure chains' LAMMPS engine continuing LAMMPS's own concave run (ENGINE=lammps: the g
  # continuation and the window extensions), its walls kept (ctest/lammps_continuation.cmake).
  granular_chain_dir(con_next validation_export concave continuation)
  granular_add_step(CHAIN validation_export STEP concave.lammps.continuation OUTPUT_DIR ${con_next}
                    REQUIRES concave.lammps.run TIMEOUT 600 PROCESSORS 2
    COMMAND ${CMAKE_COMMAND} -DSIM=${granular_sim_exe} -DANALYSIS=${granular_analysis_exe}
            -DLAMMPS=${LAMMPS_EXECUTABLE} "-DLAUNCH=${GRANULAR_MPIRUN} -np 2" -DFROM=${con_lmp}
            -DSCENE=${con_scene} "-DCELL=[6,6,12]" -P ${CMAKE_CURRENT_SOURCE_DIR}/lammps_continuation.cmake)
else()
  granular_add_skip(validation_export lammps
    "LAMMPS (lmp), mpirun or the importer not found: install lammps and openmpi-bin (scripts/install-deps)")
endif()
# The cluster job scripts of this build (scripts/cluster_jobs.cmake; `make cluster-jobs`): valid
# bash, every case after the cases it needs; the mutation moves a case before one it needs.
foreach(mutate 0 1)
  set(suffix "")
  if(mutate)
    set(suffix ".mutation")
  endif()
  set(check ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DOUT=${CMAKE_BINARY_DIR}/cluster-jobs-check${suffix}
            -DMUTATE=${mutate} -P ${CMAKE_CURRENT_SOURCE_DIR}/cluster_jobs_check.cmake)
  if(mutate)
    # It must fail for that reason, not any other.
    set(check ${CMAKE_COMMAND} -DEXPECT_RC=1 "-DEXPECT_REGEX=cluster jobs: case [^ ]+ \\(level 0\\) needs [^:]+: not an earlier level"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake -- ${check})
  endif()
  add_test(NAME cluster_jobs.check${suffix} COMMAND ${check})
  set_tests_properties(cluster_jobs.check${suffix} PROPERTIES LABELS "quick;check" TIMEOUT 120)
endforeach()
add_subdirectory(paraview)  # optional ParaView test, label paraview (ctest/paraview/CMakeLists.txt)
