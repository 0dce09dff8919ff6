add_library(granular_analysis_synthetic STATIC synthetic_trajectory.cpp)
target_include_directories(granular_analysis_synthetic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(granular_analysis_synthetic PUBLIC granular_analysis)

add_executable(granular_analysis_tests
  test_bad_values.cpp test_basis.cpp test_claims.cpp test_claims_both_ways.cpp test_cluster_robust.cpp test_concave_diffusion.cpp test_diffusion.cpp test_fit.cpp test_green_kubo.cpp test_profiles.cpp
  test_power.cpp test_profiles_output.cpp test_scaling.cpp test_slope_claims.cpp test_statistics.cpp test_trajectory.cpp)
target_link_libraries(granular_analysis_tests PRIVATE granular_analysis_synthetic GTest::gtest_main
  VTK::IOXML VTK::IOXMLParser VTK::CommonCore VTK::CommonDataModel)
set_target_properties(granular_analysis_tests PROPERTIES UNITY_BUILD ${GRANULAR_UNITY_BUILD})
# In a unity source the test files are included, and GCC takes the fixtures in their anonymous
# namespaces for types of a header.
target_compile_options(granular_analysis_tests PRIVATE -Wno-subobject-linkage)
# Prefixed: sim/ discovers its own GoogleTest suites into the same CTest namespace.
gtest_discover_tests(granular_analysis_tests TEST_PREFIX analysis. PROPERTIES LABELS quick)

# Command line: exit codes and one-line messages on synthetic files written by a fixture.
add_executable(analysis-write-synthetic write_synthetic_main.cpp)
target_link_libraries(analysis-write-synthetic PRIVATE granular_analysis_synthetic)
set(cli_dir ${CMAKE_CURRENT_BINARY_DIR}/cli)
add_test(NAME analysis.cli.write_synthetic COMMAND analysis-write-synthetic ${cli_dir})
set_tests_properties(analysis.cli.write_synthetic PROPERTIES
  LABELS quick FIXTURES_SETUP analysis_cli_files)

function(analysis_cli_test name trajectory expect_rc)
  set(extra)
  if(ARGC GREATER 3)
    set(extra "-DSTDERR_REGEX=${ARGV3}")
  endif()
  add_test(NAME analysis.cli.${name}
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:granular-analysis>
      -DTRAJECTORY=${trajectory} -DOUT=${cli_dir}/out_${name} -DEXPECT_RC=${expect_rc} ${extra}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
  set_tests_properties(analysis.cli.${name} PROPERTIES
    LABELS quick FIXTURES_REQUIRED analysis_cli_files)
endfunction()

analysis_cli_test(not_hdf5 ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake 2
  "^granular-analysis: [^\n]*run_cli.cmake: not an HDF5 file\n$")
analysis_cli_test(no_such_file ${cli_dir}/absent.h5 2
  "^granular-analysis: [^\n]*absent.h5: no such file\n$")
analysis_cli_test(incomplete ${cli_dir}/incomplete.h5 2
  "^granular-analysis: [^\n]*incomplete.h5: incomplete trajectory")
analysis_cli_test(missing_dataset ${cli_dir}/missing_nonaffine.h5 2
  "missing_nonaffine.h5: missing dataset /particles/all/nonaffine_displacement/value")
analysis_cli_test(unsupported_flow ${cli_dir}/other_flow.h5 2 "other_flow.h5: .*not supported yet")
analysis_cli_test(homogeneous ${cli_dir}/good.h5 0)

# Concave flow: `profiles` and `diffusion` (options: SUBCOMMAND, EXPECT_RC, STDERR_REGEX,
# EXPECT_FILES, JSON_FILE + JSON_REGEX, ARGS).
function(analysis_cli_run name)
  cmake_parse_arguments(PARSE_ARGV 1 run "" "TRAJECTORY;SUBCOMMAND;EXPECT_RC;STDERR_REGEX;JSON_FILE;JSON_REGEX"
    "EXPECT_FILES;ARGS")
  set(extra -DSUBCOMMAND=${run_SUBCOMMAND})
  foreach(key STDERR_REGEX JSON_FILE JSON_REGEX)
    if(DEFINED run_${key})
      list(APPEND extra "-D${key}=${run_${key}}")
    endif()
  endforeach()
  if(run_EXPECT_FILES)
    string(REPLACE ";" "|" files "${run_EXPECT_FILES}")
    list(APPEND extra "-DEXPECT_FILES=${files}")
  endif()
  if(run_ARGS)
    string(REPLACE ";" "|" args "${run_ARGS}")
    list(APPEND extra "-DARGS=${args}")
  endif()
  add_test(NAME analysis.cli.${name}
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:granular-analysis>
      -DTRAJECTORY=${cli_dir}/${run_TRAJECTORY} -DOUT=${cli_dir}/out_${name}
      -DEXPECT_RC=${run_EXPECT_RC} ${extra} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
  set_tests_properties(analysis.cli.${name} PROPERTIES
    LABELS quick FIXTURES_REQUIRED analysis_cli_files)
endfunction()

analysis_cli_run(concave_profiles TRAJECTORY concave.h5 SUBCOMMAND profiles EXPECT_RC 0
  EXPECT_FILES profiles.json profiles.dat profiles.h5 profiles.vtp snapshots.pvd
    snapshots/frame_00000.vtp
  JSON_FILE profiles.json JSON_REGEX "\"split_into_blocks\": false")
analysis_cli_run(concave_profiles_from_strain TRAJECTORY concave.h5 SUBCOMMAND profiles
  EXPECT_RC 0 ARGS --from-strain 2 --snapshot-every 0
  EXPECT_FILES profiles.json profiles.vtp
  JSON_FILE profiles.json JSON_REGEX "\"from_strain\": 2\\.0")
analysis_cli_run(concave_diffusion TRAJECTORY concave.h5 SUBCOMMAND diffusion EXPECT_RC 0
  EXPECT_FILES diffusion.json msd_layers.dat
  JSON_FILE diffusion.json JSON_REGEX "\"used_for_scalings\": true")
analysis_cli_run(concave_split TRAJECTORY concave_split.h5 SUBCOMMAND profiles EXPECT_RC 4
  STDERR_REGEX "^granular-analysis: [^\n]*concave_split.h5: the flow has split into two solid blocks \\(emptiest centre layer at solid fraction 0\\); not analysed as a flow\n$"
  EXPECT_FILES profiles.json
  JSON_FILE profiles.json JSON_REGEX "\"split_into_blocks\": true")
analysis_cli_run(concave_split_diffusion TRAJECTORY concave_split.h5 SUBCOMMAND diffusion
  EXPECT_RC 4 STDERR_REGEX "concave_split.h5: the flow has split into two solid blocks"
  EXPECT_FILES diffusion.json JSON_FILE diffusion.json JSON_REGEX "\"split_into_blocks\": true")
analysis_cli_run(concave_no_layer_stress TRAJECTORY concave_no_layer_stress.h5
  SUBCOMMAND profiles EXPECT_RC 2
  STDERR_REGEX "^granular-analysis: [^\n]*concave_no_layer_stress.h5: missing dataset /observables/layer_stress_contact/value\n$")
analysis_cli_run(concave_no_species TRAJECTORY concave_no_species.h5 SUBCOMMAND profiles
  EXPECT_RC 2
  STDERR_REGEX "^granular-analysis: [^\n]*concave_no_species.h5: missing dataset /particles/all/species\n$")
analysis_cli_run(concave_no_species_diffusion TRAJECTORY concave_no_species.h5
  SUBCOMMAND diffusion EXPECT_RC 2 STDERR_REGEX "concave_no_species.h5: missing dataset /particles/all/species\n$")
analysis_cli_run(concave_not_stationary TRAJECTORY concave_nonstationary.h5 SUBCOMMAND profiles
  EXPECT_RC 0 ARGS --snapshot-every 0
  STDERR_REGEX "^granular-analysis: [^\n]*concave_nonstationary.h5: warning: not stationary \\(T (differs|drifts)"
  JSON_FILE profiles.json JSON_REGEX "\"stationary\": false")
analysis_cli_run(profiles_homogeneous TRAJECTORY good.h5 SUBCOMMAND profiles EXPECT_RC 2
  STDERR_REGEX "good.h5: layer profiles need the concave flow")

# Bad values: refused in one line naming the file, the dataset, the frame and the particle.
analysis_cli_test(nan_displacement ${cli_dir}/nan_displacement.h5 2
  "^granular-analysis: [^\n]*nan_displacement.h5: /particles/all/nonaffine_displacement/value: frame 12, particle 34: not finite \\(nan\\)\n$")
analysis_cli_test(huge_time_axis ${cli_dir}/huge_time_axis.h5 2
  "^granular-analysis: [^\n]*huge_time_axis.h5: /particles/all/position/time: declares shape \\[2147483648\\] \\(17.2 GB\\) but stores 3.2 kB; the data is missing")
analysis_cli_test(frozen ${cli_dir}/frozen.h5 2
  "^granular-analysis: [^\n]*frozen.h5: the values cannot be analysed \\(fit_power_law: x and y must be positive\\)\n$")
analysis_cli_run(concave_nan_velocity TRAJECTORY concave_nan_velocity.h5 SUBCOMMAND profiles
  EXPECT_RC 2
  STDERR_REGEX "^granular-analysis: [^\n]*concave_nan_velocity.h5: /particles/all/velocity/value: frame 12, particle 3: not finite \\(nan\\)\n$")
analysis_cli_run(concave_nan_velocity_diffusion TRAJECTORY concave_nan_velocity.h5
  SUBCOMMAND diffusion EXPECT_RC 2
  STDERR_REGEX "concave_nan_velocity.h5: /particles/all/velocity/value: frame 12, particle 3: not finite \\(nan\\)\n$")
analysis_cli_run(concave_zero_diameter TRAJECTORY concave_zero_diameter.h5 SUBCOMMAND profiles
  EXPECT_RC 2
  STDERR_REGEX "^granular-analysis: [^\n]*concave_zero_diameter.h5: /particles/all/diameter: particle 3: not positive \\(0\\)\n$")
analysis_cli_run(concave_nan_angular_velocity TRAJECTORY concave_nan_angular_velocity.h5
  SUBCOMMAND profiles EXPECT_RC 2
  STDERR_REGEX "concave_nan_angular_velocity.h5: /particles/all/angular_velocity/value: frame 0, particle 3: not finite \\(nan\\)\n$")

# The scene keys the analysis reads, against the engine's (scene_keys.cmake), and its twin: a key
# granular-sim does not know must be reported.
set(scene_keys_args -DSIM=$<TARGET_FILE:granular-sim>
    -DHEADER=${PROJECT_SOURCE_DIR}/analysis/include/granular_analysis/core/scene_values.hpp)
add_test(NAME analysis.scene_keys COMMAND ${CMAKE_COMMAND} ${scene_keys_args} -P ${CMAKE_CURRENT_SOURCE_DIR}/scene_keys.cmake)
add_test(NAME analysis.scene_keys.unknown_key
         COMMAND ${CMAKE_COMMAND} ${scene_keys_args} -DEXTRA=flow.shear_rates -P ${CMAKE_CURRENT_SOURCE_DIR}/scene_keys.cmake)
set_tests_properties(analysis.scene_keys PROPERTIES LABELS quick)
set_tests_properties(analysis.scene_keys.unknown_key PROPERTIES LABELS quick)
