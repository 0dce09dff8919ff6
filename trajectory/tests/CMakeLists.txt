# Fault injection into the trajectory library (label stability): damaged trajectories written by
# its own writer against the validating reader, bit flips against the checksums, the resume
# check, the comparison of two trajectories, the folder lock and the output sets.
add_executable(trajectory_fault_tests test_faults.cpp)
target_link_libraries(trajectory_fault_tests PRIVATE granular_trajectory GTest::gmock GTest::gtest_main)
gtest_discover_tests(trajectory_fault_tests TEST_PREFIX trajectory. PROPERTIES LABELS "quick;stability")
