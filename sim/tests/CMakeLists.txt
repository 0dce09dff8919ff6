add_executable(sim_tests test_contact_law.cpp test_lees_edwards.cpp test_energy_budget.cpp test_run.cpp
                         test_concave.cpp test_threads.cpp test_force_kernel.cpp)
target_link_libraries(sim_tests PRIVATE granular_sim GTest::gtest_main)
set_target_properties(sim_tests PROPERTIES UNITY_BUILD ${GRANULAR_UNITY_BUILD})
# In a unity source the test files are included, and GCC takes the fixtures in their anonymous
# namespaces for types of a header.
target_compile_options(sim_tests PRIVATE -Wno-subobject-linkage)
target_compile_definitions(sim_tests PRIVATE GRANULAR_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/../scenes"
                                             GRANULAR_TEST_OUT="${CMAKE_BINARY_DIR}/test-out/sim"
                                             GRANULAR_VERSION="${PROJECT_VERSION}")
gtest_discover_tests(sim_tests PROPERTIES LABELS quick)

# Bad input: one-line error naming the file and key (and range), exit code 2, nothing run.
set(scene ${CMAKE_CURRENT_SOURCE_DIR}/../scenes/homogeneous_shear.toml)
set(bad_out ${CMAKE_BINARY_DIR}/test-out/sim/bad)
function(granular_bad_input name regex)
  add_test(NAME sim.bad_input.${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:granular-sim>;${ARGN}" -DCODE=2 "-DREGEX=${regex}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_error.cmake)
  set_tests_properties(sim.bad_input.${name} PROPERTIES LABELS quick)
endfunction()
granular_bad_input(unknown_kernel "--kernel: sse2 not in \\{auto,generic,fma128,avx2,avx2lut,avx512\\}"
                   run ${scene} --out ${bad_out}/unknown_kernel --kernel sse2)
granular_bad_input(threads_range "--threads: 0 is neither auto nor a count from 1 to 64"
                   run ${scene} --out ${bad_out}/threads_range --threads 0)
# The same from the environment variable that stands for --kernel.
add_test(NAME sim.bad_input.unknown_kernel_from_environment
         COMMAND ${CMAKE_COMMAND} "-DCMD=${CMAKE_COMMAND};-E;env;GRANULAR_KERNEL=bogus;$<TARGET_FILE:granular-sim>;run;${scene};--out;${bad_out}/unknown_kernel_env"
                 -DCODE=2 "-DREGEX=--kernel: bogus not in" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_error.cmake)
set_tests_properties(sim.bad_input.unknown_kernel_from_environment PROPERTIES LABELS quick)
granular_bad_input(unknown_key "homogeneous_shear.toml: unknown key contact.stiffness"
                   run ${scene} --out ${bad_out} --set contact.stiffness=1)
granular_bad_input(wrong_type "particles.phi must be a number in \\(0, 0.7\\]"
                   run ${scene} --out ${bad_out} --set particles.phi=\"dense\")
granular_bad_input(restitution_range "contact.restitution = 1.5 is outside \\(0, 1\\]"
                   run ${scene} --out ${bad_out} --set contact.restitution=1.5)
granular_bad_input(negative_stiffness "contact.k_n = -1 is outside \\(0, inf\\)"
                   run ${scene} --out ${bad_out} --set contact.k_n=-1)
granular_bad_input(negative_friction "contact.friction = -0.1 is outside \\[0, 10\\]"
                   run ${scene} --out ${bad_out} --set contact.friction=-0.1)
granular_bad_input(bad_choice "contact.damping = \"viscous\" is not one of \"lammps\" \"exact\""
                   run ${scene} --out ${bad_out} --set contact.damping=viscous)
granular_bad_input(bad_set_syntax "--set phi: expected section.key=value"
                   run ${scene} --out ${bad_out} --set phi=0.5)
granular_bad_input(missing_key "missing_keys.toml: missing key cell.size"
                   run ${CMAKE_CURRENT_SOURCE_DIR}/bad/missing_keys.toml --out ${bad_out})
granular_bad_input(syntax_error "syntax.toml: line 3"
                   run ${CMAKE_CURRENT_SOURCE_DIR}/bad/syntax.toml --out ${bad_out})
granular_bad_input(missing_file "nonexistent.toml: cannot open the scene file"
                   run ${CMAKE_CURRENT_SOURCE_DIR}/bad/nonexistent.toml --out ${bad_out})
granular_bad_input(window "run.sample_every = 5 must not exceed run.strain_measure = 1"
                   run ${scene} --out ${bad_out} --set run.strain_measure=1 --set run.sample_every=5)

granular_bad_input(sample_below_timesteps
                   "run.sample_every = 1e-09 is 0 timestep\\(s\\) of this scene .*it must be at least 10 timesteps: run.sample_every >= 0.000447"
                   run ${scene} --out ${bad_out} --set run.sample_every=1e-9)
granular_bad_input(too_many_frames "gives 2000001 frames, more than 1000000: run.sample_every >= 0.001"
                   run ${scene} --out ${bad_out} --set run.strain_measure=1000 --set run.sample_every=0.0005)
granular_bad_input(disk_space "the trajectory's 980001 frames of about 28081 particles need about 2.2e\\+03 GB, .* has .* GB free"
                   run ${scene} --out ${bad_out} --set cell.size=[30,30,30] --set run.strain_measure=49000
                   --set run.sample_every=0.05 --allow-long)

# A folder holding a run: refused without --overwrite or --resume; --overwrite replaces it only
# once the new run has written its first frame.
add_test(NAME sim.run_folder
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_folder.sh $<TARGET_FILE:granular-sim> ${scene}
                 ${CMAKE_BINARY_DIR}/test-out/sim/run_folder)
set_tests_properties(sim.run_folder PROPERTIES LABELS "quick;stability" TIMEOUT 120)

# A concave run from initial.from with no preparation is refused (its first frame's stresses
# would average no step); one sampling interval of preparation gives finite ones.
add_test(NAME sim.bad_input.concave_no_preparation
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/concave_no_preparation.sh $<TARGET_FILE:granular-sim> ${scene}
                 ${CMAKE_CURRENT_SOURCE_DIR}/../scenes/concave_flow.toml
                 ${CMAKE_BINARY_DIR}/test-out/sim/concave_no_preparation)
set_tests_properties(sim.bad_input.concave_no_preparation PROPERTIES LABELS "quick;stability" TIMEOUT 120)

add_test(NAME sim.resume_after_kill
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/resume_after_kill.sh $<TARGET_FILE:granular-sim>
                 $<TARGET_FILE:granular-analysis> ${scene} ${CMAKE_BINARY_DIR}/test-out/sim/resume
                 $<TARGET_FILE:granular-trajectory-compare>)
set_tests_properties(sim.resume_after_kill PROPERTIES LABELS "quick;stability" TIMEOUT 120)

# A timestep far too large (t_c/2) blows up; the run must stop early with a clear message.
add_test(NAME sim.stability.large_timestep
         COMMAND ${CMAKE_COMMAND}
                 "-DCMD=$<TARGET_FILE:granular-sim>;run;${scene};--out;${CMAKE_BINARY_DIR}/test-out/sim/large_dt;--quiet;--overwrite;--set;cell.size=[8,8,8];--set;run.dt_over_tc=0.5"
                 -DCODE=3 "-DREGEX=unstable dynamics at step [0-9]+ .*reduce run.dt_over_tc \\(now 0.5\\)"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_error.cmake)
set_tests_properties(sim.stability.large_timestep PROPERTIES LABELS stability TIMEOUT 120)

set(concave_scene ${CMAKE_CURRENT_SOURCE_DIR}/../scenes/concave_flow.toml)
granular_bad_input(concave_negative_g "concave_flow.toml: flow.g = -1e-06 is outside \\[0, 0.01\\]"
                   run ${concave_scene} --out ${bad_out} --set flow.g=-1e-6)
granular_bad_input(concave_key_in_homogeneous_scene
                   "unknown key flow.g for flow.kind = \"homogeneous_shear\""
                   run ${scene} --out ${bad_out} --set flow.g=1e-6)
granular_bad_input(concave_missing_initial_state "initial.from = \"/nonexistent/trajectory.h5\": no such file"
                   run ${concave_scene} --out ${bad_out} --set initial.from=\"/nonexistent/trajectory.h5\")
granular_bad_input(concave_walls_too_thick "leaves a flow height 0 < 4 d"
                   run ${concave_scene} --out ${bad_out} --set flow.wall_thickness=10)

# Hard cases (label stability): see the "Hard cases" section of sim/README.md.
add_executable(sim_stability_tests test_initial_state.cpp test_checkpoint_damage.cpp)
target_link_libraries(sim_stability_tests PRIVATE granular_sim GTest::gtest_main)
target_compile_definitions(sim_stability_tests PRIVATE GRANULAR_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/../scenes"
                                                       GRANULAR_TEST_OUT="${CMAKE_BINARY_DIR}/test-out/sim/stability")
add_test(NAME sim.stability.initial_state COMMAND sim_stability_tests)
set_tests_properties(sim.stability.initial_state PROPERTIES LABELS "quick;stability" TIMEOUT 120)

function(granular_bad_contact name regex)
  granular_bad_input(${name} "${regex}" ${ARGN})
  set_tests_properties(sim.bad_input.${name} PROPERTIES LABELS "quick;stability")
endfunction()
granular_bad_contact(zero_stiffness "homogeneous_shear.toml: contact.k_n = 0 is outside \\(0, inf\\)"
                     run ${scene} --out ${bad_out} --set contact.k_n=0)
granular_bad_contact(zero_restitution "homogeneous_shear.toml: contact.restitution = 0 is outside \\(0, 1\\]"
                     run ${scene} --out ${bad_out} --set contact.restitution=0)
granular_bad_contact(negative_restitution "contact.restitution = -0.5 is outside \\(0, 1\\]"
                     run ${scene} --out ${bad_out} --set contact.restitution=-0.5)
granular_bad_contact(negative_tangential_stiffness "contact.kt_over_kn = -0.1 is outside \\[0, 10\\]"
                     run ${scene} --out ${bad_out} --set contact.kt_over_kn=-0.1)
granular_bad_contact(concave_negative_friction "concave_flow.toml: contact.friction = -0.5 is outside \\[0, 10\\]"
                     run ${concave_scene} --out ${bad_out} --set contact.friction=-0.5)
granular_bad_contact(energy_tolerance_range "run.energy_tolerance = 0 is outside \\(0, 1\\]"
                     run ${scene} --out ${bad_out} --set run.energy_tolerance=0)

set(stability_dir ${CMAKE_CURRENT_SOURCE_DIR}/stability)
set(stability_out ${CMAKE_BINARY_DIR}/test-out/sim/stability)
add_test(NAME sim.stability.truncated_files
         COMMAND ${stability_dir}/truncated_files.sh $<TARGET_FILE:granular-sim> $<TARGET_FILE:granular-analysis>
                 ${scene} ${stability_out}/truncated)
set_tests_properties(sim.stability.truncated_files PROPERTIES LABELS "quick;stability" TIMEOUT 120)

# A timestep of t_c/5, t_c/4, t_c/3: stable (no overlap beyond 0.08 d) but the energy budget
# fails to close by 2 to 8 % of the work; stopped at the first frame of the measuring window.
foreach(case IN ITEMS "tc5;0.2;t_c/5" "tc4;0.25;t_c/4" "tc3;0.3333333333;t_c/3")
  list(GET case 0 name)
  list(GET case 1 ratio)
  list(GET case 2 text)
  add_test(NAME sim.stability.timestep_${name}
           COMMAND ${stability_dir}/large_timestep.sh $<TARGET_FILE:granular-sim> $<TARGET_FILE:granular-analysis>
                   ${scene} ${stability_out}/timestep_${name} ${ratio}
                   "energy budget does not close at step [0-9]+ .*dt = ${text} is too large"
                   --set cell.size=[8,8,8] --set run.strain_compress=0.3 --set run.strain_prepare=0.3)
  set_tests_properties(sim.stability.timestep_${name} PROPERTIES LABELS "quick;stability" TIMEOUT 120)
endforeach()

# Frames a few timesteps apart (a frame every 11 steps, as the Green-Kubo runs of the figures
# take them): at t_c/25 the budget is judged once the energy turned over reaches 10 times the
# elastic energy (monitors.hpp, budget_settled), so velocity Verlet's bounded error at the first
# frames (2% of the elastic energy; the former rule stopped this run at 0.001 strain) does not stop
# a sound run; at t_c/5 the same dense frames are still stopped by the budget.
add_test(NAME sim.stability.dense_frames_budget
         COMMAND $<TARGET_FILE:granular-sim> run ${scene} --out ${stability_out}/dense_frames --quiet --overwrite
                 --set cell.size=[8,8,8] --set run.strain_compress=0.3 --set run.strain_prepare=0.3
                 --set run.strain_measure=0.05 --set run.sample_every=0.001)
set_tests_properties(sim.stability.dense_frames_budget PROPERTIES LABELS "quick;stability" TIMEOUT 120)
add_test(NAME sim.stability.dense_frames_timestep_tc5
         COMMAND ${stability_dir}/large_timestep.sh $<TARGET_FILE:granular-sim> $<TARGET_FILE:granular-analysis>
                 ${scene} ${stability_out}/dense_frames_tc5 0.2
                 "energy budget does not close at step [0-9]+ .*dt = t_c/5 is too large"
                 --set cell.size=[8,8,8] --set run.strain_compress=0.3 --set run.strain_prepare=0.3
                 --set run.strain_measure=0.1 --set run.sample_every=0.0045)
set_tests_properties(sim.stability.dense_frames_timestep_tc5 PROPERTIES LABELS "quick;stability" TIMEOUT 120)
# The same monitor in the concave flow (walls, body force and its potential in the budget):
# t_c/5 in a 6 x 6 x 12 cell at phi 0.55, g = 2e-6 is stopped at the first frame (residual -0.02;
# t_c/10 closes to 5e-3, t_c/25 to 9e-4).
set(concave_scene ${CMAKE_CURRENT_SOURCE_DIR}/../scenes/concave_flow.toml)
add_test(NAME sim.stability.concave_timestep_tc5
         COMMAND ${stability_dir}/large_timestep.sh $<TARGET_FILE:granular-sim> $<TARGET_FILE:granular-analysis>
                 ${concave_scene} ${stability_out}/concave_timestep_tc5 0.2
                 "energy budget does not close at step [0-9]+ .*dt = t_c/5 is too large"
                 --set cell.size=[6,6,12] --set flow.g=2e-06 --set run.strain_homogeneous=1
                 --set run.strain_prepare=1 --set run.strain_measure=1)
set_tests_properties(sim.stability.concave_timestep_tc5 PROPERTIES LABELS "quick;stability" TIMEOUT 120)

# A concave flow that has set into two blocks carried by the walls turns over almost nothing
# (work 1e-15, dissipation 1e-18 per frame): the budget monitor stays on and must not take the
# round-off of its sums for a failure. phi 0.45, g = 2e-4, 6 x 6 x 12, 20 strain of preparation,
# 3 measured at t_c/25: exit 4 (split) and a residual below 1e-6 of the energy turned over
# (measured 5.5e-11; relative to the work and dissipation alone it was -0.40 and stopped the run).
add_test(NAME sim.stability.split_flow_budget
         COMMAND ${stability_dir}/split_flow_budget.sh $<TARGET_FILE:granular-sim> ${concave_scene}
                 ${stability_out}/split_flow_budget 1e-6)
set_tests_properties(sim.stability.split_flow_budget PROPERTIES LABELS stability TIMEOUT 120)

# A solid fraction the compression cannot reach (above random close packing) is refused before
# the run, naming the limit, instead of stopping later on an overlap blamed on the timestep.
granular_bad_contact(phi_above_random_close_packing
                     "homogeneous_shear.toml: particles.phi = 0.7 is above random close packing, about 0.64 .*allowed: particles.phi <= 0.64"
                     run ${scene} --out ${bad_out} --set particles.phi=0.70)

# A full disk or a file-size limit in the middle of a run (stability/full_disk.sh): exit 5 with one
# line, the last complete checkpoint and the trajectory up to its last frame kept, and --resume
# ends bit for bit as an uninterrupted run; the analysis, import-lammps and export-lammps leave
# nothing half written. `checkpoint` mounts a tmpfs (root, as CI runs; skipped otherwise).
foreach(case IN ITEMS frame last_frame checkpoint analysis import export)
  add_test(NAME sim.stability.full_disk_${case}
           COMMAND ${stability_dir}/full_disk.sh ${case} $<TARGET_FILE:granular-sim> $<TARGET_FILE:granular-analysis>
                   ${scene} ${stability_out}/full_disk_${case} ${PROJECT_SOURCE_DIR}/ctest/data/import_lammps
                   $<TARGET_FILE:granular-trajectory-compare>)
  set_tests_properties(sim.stability.full_disk_${case} PROPERTIES LABELS stability TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()

# Dense homogeneous shear around phi_c = 0.587: labels as measured (sim/README.md, Hard cases).
foreach(case IN ITEMS "0.58;inertial;5e-4" "0.59;quasi-static or jammed;" "0.60;quasi-static or jammed;5e-4")
  list(GET case 0 phi)
  list(GET case 1 label)
  list(GET case 2 gdot2)
  add_test(NAME sim.stability.dense_phi_${phi}
           COMMAND ${stability_dir}/jammed.sh $<TARGET_FILE:granular-sim> ${scene} ${stability_out}/dense_${phi}
                   ${phi} "${label}" ${gdot2})
  set_tests_properties(sim.stability.dense_phi_${phi} PROPERTIES LABELS stability TIMEOUT 300)
endforeach()
# export-lammps: bad input is refused the same way (the deck is built before anything is written).
set(bad_deck ${CMAKE_BINARY_DIR}/test-out/sim/bad_deck)
granular_bad_input(export_lammps_unknown_key "homogeneous_shear.toml: unknown key run.strain_total"
                   export-lammps ${scene} --out ${bad_deck} --set run.strain_total=3)
granular_bad_input(export_lammps_range "particles.phi = 0.8 is outside \\(0, 0.7\\]"
                   export-lammps ${scene} --out ${bad_deck} --set particles.phi=0.8)
granular_bad_input(export_lammps_exact_damping
                   "homogeneous_shear.toml: contact.damping = \"exact\" cannot be exported.*allowed for export-lammps: \"lammps\""
                   export-lammps ${scene} --out ${bad_deck} --set contact.damping=exact)
granular_bad_input(export_lammps_concave_without_state
                   "concave_flow.toml: initial.from = \"\": export-lammps of a concave scene needs"
                   export-lammps ${concave_scene} --out ${bad_deck})

# In-range values that cannot make a run, refused up front in one line naming the key and what
# would work (check_scene_feasible, the same rules for run and export-lammps), and the messages
# that misled (issue 34, items 3 and 7). Label stability: the fault-injection suite.
function(granular_refused name regex)
  granular_bad_input(${name} "${regex}" ${ARGN})
  set_tests_properties(sim.bad_input.${name} PROPERTIES LABELS "quick;stability")
endfunction()
set(small_cell --set cell.size=[6,6,6])
granular_refused(compression_without_a_step
  "run.strain_compress = 1e-09 is 2.24e-05 timesteps: the compression .* must take at least one step"
  run ${scene} --out ${bad_out}/c1 --set run.strain_compress=1e-9)
granular_refused(compression_too_fast
  "run.strain_compress = 0.0001 compresses the cell .* so fast that neighbouring particles close by 8.97 d within a contact time .*run.strain_compress >= 0.00448"
  run ${scene} --out ${bad_out}/c2 --set run.strain_compress=1e-4)
granular_refused(step_count_overflow
  "run.strain_compress = 0.5 is 2.24e\\+19 timesteps .*more than the 9.01e\\+15 \\(2\\^53\\) the engine counts: raise run.dt_over_tc \\(now 1e-17\\)"
  run ${scene} --out ${bad_out}/c3 --set run.dt_over_tc=1e-17)
granular_refused(tiny_timestep_message
  "run.strain_compress = 0.5 is 2.24e\\+302 timesteps .*raise run.dt_over_tc \\(now 1e-300\\)"
  run ${scene} --out ${bad_out}/c4 --set run.dt_over_tc=1e-300)
granular_refused(long_run_needs_allow_long
  "the run takes 2.26e\\+13 timesteps of about 225 particles .*more than the 1e\\+12, about 14 h on one core, allowed without --allow-long"
  run ${scene} --out ${bad_out}/c5 ${small_cell} --set run.dt_over_tc=1e-9)
granular_refused(insertion_too_loose
  "particles.phi_insert = 1e-09 inserts the particles in a cell 819 times cell.size .*need about .* GB of memory, more than this machine's .*: raise particles.phi_insert"
  run ${scene} --out ${bad_out}/c6 ${small_cell} --set particles.phi_insert=1e-9 --set run.strain_compress=1e4)
granular_refused(insertion_too_loose_to_compress
  "run.strain_compress = 0.5 compresses the cell from particles.phi_insert = 1e-09 .*or a larger particles.phi_insert"
  run ${scene} --out ${bad_out}/c7 --set particles.phi_insert=1e-9)
granular_refused(layers_too_thin
  "flow.layer_thickness = 1e-09 makes 2e\\+10 layers of the cell height 20, whose stress sums need about .* of memory, more than this machine's"
  run ${concave_scene} --out ${bad_out}/c8 --set flow.layer_thickness=1e-9)
granular_refused(particle_larger_than_half_the_cell
  "particles.diameter_range = \\[10, 10\\] with neighbour.skin = 0.2 in cell.size \\[10, 10, 10\\]: .*would touch its own periodic image \\(allowed: particles.diameter_range up to 4.8\\)"
  run ${scene} --out ${bad_out}/c9 --set cell.size=[10,10,10] --set particles.diameter_range=[10,10])
granular_refused(target_phi_out_of_reach
  "particles.phi = 0.55 cannot be reached in cell.size \\[6.4, 6.4, 6.4\\] .*the nearest particle count \\(10\\) gives phi = 0.5393, 1.9% off"
  run ${scene} --out ${bad_out}/c10 --set cell.size=[6.4,6.4,6.4] --set particles.diameter_range=[3,3])
granular_refused(cell_beyond_memory
  "cell.size \\[1000, 1000, 1000\\] at particles.phi = 0.55 holds about 1.04e\\+09 particles, which need about .* of memory, more than this machine's"
  run ${scene} --out ${bad_out}/c11 --set cell.size=[1000,1000,1000])
granular_refused(infinite_stiffness "contact.k_n = inf is outside \\(0, inf\\)$"
  run ${scene} --out ${bad_out}/c12 --set contact.k_n=inf)
granular_refused(folder_as_scene "tests/bad: is a folder, not a scene file"
  run ${CMAKE_CURRENT_SOURCE_DIR}/bad --out ${bad_out}/c13)
granular_refused(export_cell_beyond_memory
  "cell.size \\[1000, 1000, 1000\\] at particles.phi = 0.55 holds about 1.04e\\+09 particles"
  export-lammps ${scene} --out ${bad_out}/e1 --set cell.size=[1000,1000,1000])
granular_refused(export_step_count_overflow "is 2.24e\\+19 timesteps .*more than the 9.01e\\+15 \\(2\\^53\\)"
  export-lammps ${scene} --out ${bad_out}/e2 --set run.dt_over_tc=1e-17)
granular_refused(export_long_run_needs_allow_long "allowed without --allow-long"
  export-lammps ${scene} --out ${bad_out}/e3 ${small_cell} --set run.dt_over_tc=1e-9)
add_test(NAME sim.bad_input.too_few_open_files
         COMMAND ${CMAKE_COMMAND} "-DCMD=bash;-c;ulimit -n 6 && exec $0 run ${scene} --out ${bad_out}/c14;$<TARGET_FILE:granular-sim>"
                 -DCODE=2 "-DREGEX=ulimit -n: the limit of open files is 6, fewer than the 16 a command needs"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_error.cmake)
set_tests_properties(sim.bad_input.too_few_open_files PROPERTIES LABELS "quick;stability")

# The fault-injection suite's runs (label stability, sim/README.md "Hard cases"): one run per
# folder, whole analysis outputs or none, a resume continues its own run or nothing, an exported
# deck is replaced only when asked.
add_test(NAME sim.stability.one_run_per_folder
         COMMAND ${stability_dir}/one_run_per_folder.sh $<TARGET_FILE:granular-sim> $<TARGET_FILE:granular-analysis>
                 ${scene} ${stability_out}/one_run_per_folder $<TARGET_FILE:granular-trajectory-compare>)
add_test(NAME sim.stability.analysis_output_set
         COMMAND ${stability_dir}/analysis_output_set.sh $<TARGET_FILE:granular-analysis>
                 ${CMAKE_BINARY_DIR}/analysis/tests/cli/concave.h5 ${stability_out}/analysis_output_set)
set_tests_properties(sim.stability.analysis_output_set PROPERTIES FIXTURES_REQUIRED analysis_cli_files)
add_test(NAME sim.stability.resume_foreign
         COMMAND ${stability_dir}/resume_foreign.sh $<TARGET_FILE:granular-sim> ${scene} ${stability_out}/resume_foreign)
add_test(NAME sim.stability.export_existing_deck
         COMMAND ${stability_dir}/export_existing_deck.sh $<TARGET_FILE:granular-sim> ${scene} ${stability_out}/export_deck)
set_tests_properties(sim.stability.one_run_per_folder sim.stability.analysis_output_set sim.stability.resume_foreign
                     sim.stability.export_existing_deck PROPERTIES LABELS "quick;stability" TIMEOUT 120)

# --threads auto: the count and its reason printed and recorded; a resume keeps the run's count.
add_test(NAME sim.threads_auto
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/threads_auto.sh $<TARGET_FILE:granular-sim> ${scene}
                 ${CMAKE_BINARY_DIR}/test-out/sim/threads_auto $<TARGET_FILE:granular-trajectory-compare>)
set_tests_properties(sim.threads_auto PROPERTIES LABELS "quick;stability" TIMEOUT 180)
