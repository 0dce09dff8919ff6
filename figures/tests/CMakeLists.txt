# Quick tests of the resolved tier's case scripts, figures/run_case.cmake and
# figures/store_case.cmake, with a stand-in for granular-sim (fake_sim.sh) and a fake repository:
# well under a second each.
set(case_tests_work ${CMAKE_CURRENT_BINARY_DIR}/work)
# Copied with the execute permission, whatever the checkout's file modes.
configure_file(fake_sim.sh ${CMAKE_CURRENT_BINARY_DIR}/fake_sim.sh COPYONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
set(case_tests_fake_sim ${CMAKE_CURRENT_BINARY_DIR}/fake_sim.sh)
configure_file(fake_analysis.sh ${CMAKE_CURRENT_BINARY_DIR}/fake_analysis.sh COPYONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)

add_test(NAME figures.run_case.allow_split
  COMMAND ${CMAKE_COMMAND} -DCASE=split -DWORK=${case_tests_work}/allow_split -DFAKE_SIM=${case_tests_fake_sim}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_case_test.cmake)
add_test(NAME figures.run_case.resume
  COMMAND ${CMAKE_COMMAND} -DCASE=resume -DWORK=${case_tests_work}/resume -DFAKE_SIM=${case_tests_fake_sim}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_case_test.cmake)
add_test(NAME figures.run_case.extend
  COMMAND ${CMAKE_COMMAND} -DCASE=extend -DWORK=${case_tests_work}/extend -DFAKE_SIM=${case_tests_fake_sim}
          -DFAKE_ANALYSIS=${CMAKE_CURRENT_BINARY_DIR}/fake_analysis.sh -P ${CMAKE_CURRENT_SOURCE_DIR}/run_case_test.cmake)
# Exit 4 without ALLOW_SPLIT is a failure of the step.
file(MAKE_DIRECTORY ${case_tests_work}/split_not_allowed)
add_test(NAME figures.run_case.split_not_allowed
  COMMAND ${CMAKE_COMMAND} -P ${PROJECT_SOURCE_DIR}/figures/run_case.cmake --
          ${case_tests_fake_sim} run scene.toml --out . --overwrite --set exit=4
  WORKING_DIRECTORY ${case_tests_work}/split_not_allowed)
set_tests_properties(figures.run_case.split_not_allowed PROPERTIES WILL_FAIL TRUE)
add_test(NAME figures.store_case
  COMMAND ${CMAKE_COMMAND} -DWORK=${case_tests_work}/store_case -P ${CMAKE_CURRENT_SOURCE_DIR}/store_case_test.cmake)

set_tests_properties(figures.run_case.allow_split figures.run_case.resume figures.run_case.extend
                     figures.run_case.split_not_allowed
                     figures.store_case PROPERTIES LABELS quick TIMEOUT 60)
