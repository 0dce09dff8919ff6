# granular_analysis: readers and statistics for trajectory.h5 (trajectory/TRAJECTORY.md); its
# command line, granular-analysis, is in apps/.

# Rooms that follow the data flow (analysis/README.md): core (trajectory access, MSD, fits,
# statistics, output, provenance), homogeneous (homogeneous shear, the layer control), concave
# (layers, profiles, layer diffusion, ParaView output), tier (a tier's runs together: the scaling,
# one file of tables per figure, speed against error), claims (the verdict rule, the shared
# estimators, one file per figure with exactly that figure's claims, kinetic theory, the tables,
# what the verdicts rest on).
set(granular_analysis_sources
  src/core/cluster_robust.cpp
  src/core/fit.cpp
  src/core/green_kubo.cpp
  src/core/msd.cpp
  src/core/output.cpp
  src/core/provenance.cpp
  src/core/scene_values.cpp
  src/core/statistics.cpp
  src/core/trajectory.cpp
  src/homogeneous/diffusion.cpp
  src/homogeneous/cell_green_kubo.cpp
  src/homogeneous/layer_control.cpp
  src/concave/concave_diffusion.cpp
  src/concave/layer_fluctuation.cpp
  src/concave/eddies.cpp
  src/concave/layer_green_kubo.cpp
  src/concave/profiles.cpp
  src/concave/profiles_output.cpp
  src/tier/design.cpp
  src/tier/fig1_tables.cpp
  src/tier/fig2_tables.cpp
  src/tier/fig3_fig4_tables.cpp
  src/tier/figE_tables.cpp
  src/tier/figS_tables.cpp
  src/tier/scaling.cpp
  src/tier/speed_error.cpp
  src/tier/tier_cases.cpp
  src/claims/basis.cpp
  src/claims/claims.cpp
  src/claims/estimators.cpp
  src/claims/fig2_claims.cpp
  src/claims/fig3_claims.cpp
  src/claims/fig4_claims.cpp
  src/claims/figE_claims.cpp
  src/claims/figS_claims.cpp
  src/claims/kinetic_theory.cpp
  src/claims/regime_claims.cpp
  src/claims/scaling_claims.cpp
  src/claims/slope_claims.cpp
  src/claims/power.cpp
  src/claims/tables.cpp
  src/claims/verdict.cpp)

# analysis_commit(): the commit of the analysis sources, regenerated at every build
# (analysis_commit.cmake); the file changes, and the library relinks, only when the commit does.
set(analysis_commit_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/analysis_commit.cpp)
add_custom_target(granular_analysis_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DOUT=${analysis_commit_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/analysis_commit.cmake
  BYPRODUCTS ${analysis_commit_cpp}
  COMMENT "analysis_commit: the commit of the analysis sources"
  VERBATIM)
add_library(granular_analysis STATIC ${granular_analysis_sources} ${analysis_commit_cpp})
add_dependencies(granular_analysis granular_analysis_commit)
set_source_files_properties(${analysis_commit_cpp} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# One compiler run per batch of sources: the JSON, Eigen and fmt headers are parsed once per
# batch instead of once per file (GRANULAR_UNITY_BUILD, top-level CMakeLists.txt).
set_target_properties(granular_analysis PROPERTIES UNITY_BUILD ${GRANULAR_UNITY_BUILD})
target_include_directories(granular_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(granular_analysis PUBLIC GRANULAR_VERSION="${PROJECT_VERSION}")
target_link_libraries(granular_analysis PUBLIC
  Eigen3::Eigen Boost::headers fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
# ParaView output (profiles.vtp, particle snapshots) through VTK's own XML writers.
target_link_libraries(granular_analysis PRIVATE VTK::IOXML VTK::CommonCore VTK::CommonDataModel)
# The HDF5 layer (trajectory/); not the engine.
target_link_libraries(granular_analysis PUBLIC granular_trajectory)

add_subdirectory(tests)
