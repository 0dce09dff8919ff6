add_library(granular_sim STATIC
  src/checkpoint.cpp
  src/concave.cpp
  src/contact_law.cpp
  src/gap_kernels.cpp
  src/initial_state.cpp
  src/monitors.cpp
  src/neighbours.cpp
  src/packing.cpp
  src/particles.cpp
  src/progress.cpp
  src/run.cpp
  src/run_folder.cpp
  src/scene.cpp
  src/system.cpp)
target_include_directories(granular_sim PUBLIC include)
target_link_libraries(granular_sim PUBLIC granular_trajectory Eigen3::Eigen fmt::fmt OpenMP::OpenMP_CXX
                                     PRIVATE tomlplusplus::tomlplusplus)
target_compile_definitions(granular_sim PRIVATE GRANULAR_VERSION="${PROJECT_VERSION}")

add_subdirectory(tests)
