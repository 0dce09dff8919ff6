add_library(granular_sim STATIC
  src/checkpoint.cpp
  src/contact_law.cpp
  src/h5md.cpp
  src/hdf5_util.cpp
  src/lammps_export.cpp
  src/neighbours.cpp
  src/packing.cpp
  src/particles.cpp
  src/progress.cpp
  src/run.cpp
  src/scene.cpp
  src/system.cpp)
target_include_directories(granular_sim PUBLIC include ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(granular_sim PUBLIC Eigen3::Eigen fmt::fmt OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES}
                                     PRIVATE tomlplusplus::tomlplusplus)
target_compile_definitions(granular_sim PRIVATE GRANULAR_VERSION="${PROJECT_VERSION}")

add_executable(granular-sim app/main.cpp)
target_link_libraries(granular-sim PRIVATE granular_sim CLI11::CLI11)

add_subdirectory(tests)
