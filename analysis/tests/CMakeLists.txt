add_library(granular_analysis_synthetic STATIC synthetic_trajectory.cpp)
target_include_directories(granular_analysis_synthetic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(granular_analysis_synthetic PUBLIC granular_analysis)

add_executable(granular_analysis_tests
  test_diffusion.cpp test_fit.cpp test_statistics.cpp test_trajectory.cpp)
target_link_libraries(granular_analysis_tests PRIVATE granular_analysis_synthetic GTest::gtest_main)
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
analysis_cli_test(unsupported_flow ${cli_dir}/concave.h5 2 "concave.h5: .*not supported yet")
analysis_cli_test(homogeneous ${cli_dir}/good.h5 0)
