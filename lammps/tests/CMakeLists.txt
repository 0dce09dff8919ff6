# The LAMMPS link's own tests (label quick): the export of scenes as decks (test_export.cpp) and
# the import of LAMMPS output (test_import.cpp, test_import_values.cpp: the hand-written dumps of
# ctest/data/import_lammps/). The import tests read the written trajectory.h5 back with the
# analysis's reader.
add_executable(lammps_tests test_export.cpp test_import.cpp test_import_values.cpp)
target_link_libraries(lammps_tests PRIVATE granular_lammps_export granular_lammps_import granular_analysis
                                           GTest::gtest_main)
target_include_directories(lammps_tests PRIVATE ${PROJECT_SOURCE_DIR}/analysis/tests)  # temporary_path.hpp
target_compile_definitions(lammps_tests PRIVATE
  GRANULAR_SCENES="${PROJECT_SOURCE_DIR}/sim/scenes"
  GRANULAR_TEST_OUT="${CMAKE_BINARY_DIR}/test-out/lammps"
  GRANULAR_VERSION="${PROJECT_VERSION}"
  GRANULAR_IMPORT_DATA="${PROJECT_SOURCE_DIR}/ctest/data/import_lammps")
gtest_discover_tests(lammps_tests TEST_PREFIX lammps. PROPERTIES LABELS quick)
