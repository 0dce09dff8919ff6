# granular_analysis: readers and statistics for trajectory.h5 (trajectory/TRAJECTORY.md), and the
# granular-analysis command line front end.

set(granular_analysis_sources
  src/basis.cpp
  src/claims.cpp
  src/concave_diffusion.cpp
  src/diffusion.cpp
  src/fit.cpp
  src/kinetic_theory.cpp
  src/layer_control.cpp
  src/msd.cpp
  src/output.cpp
  src/profiles.cpp
  src/profiles_output.cpp
  src/scaling.cpp
  src/scaling_claims.cpp
  src/speed_error.cpp
  src/statistics.cpp
  src/trajectory.cpp)


add_library(granular_analysis STATIC ${granular_analysis_sources})
# One compiler run per batch of sources: the JSON, Eigen and fmt headers are parsed once per
# batch instead of once per file (GRANULAR_UNITY_BUILD, top-level CMakeLists.txt).
set_target_properties(granular_analysis PROPERTIES UNITY_BUILD ${GRANULAR_UNITY_BUILD})
target_include_directories(granular_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(granular_analysis PUBLIC GRANULAR_VERSION="${PROJECT_VERSION}")
target_link_libraries(granular_analysis PUBLIC
  Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
# ParaView output (profiles.vtp, particle snapshots) through VTK's own XML writers.
target_link_libraries(granular_analysis PRIVATE VTK::IOXML VTK::CommonCore VTK::CommonDataModel)
# The HDF5 layer (trajectory/); not the engine.
target_link_libraries(granular_analysis PUBLIC granular_trajectory)

add_executable(granular-analysis src/main.cpp)
target_link_libraries(granular-analysis PRIVATE granular_analysis granular_lammps_import CLI11::CLI11)

add_subdirectory(tests)
