# granular_trajectory: the HDF5 layer (one handle type, typed reads and writes), the writer, the
# plain reader of a starting state and the validating reader of trajectory.h5 in the H5MD layout of TRAJECTORY.md. Used by the engine
# (sim/), the analysis (analysis/), the LAMMPS importer and the tests; depends on HDF5 only.
add_library(granular_trajectory STATIC src/checked_reader.cpp src/disk.cpp src/folder_lock.cpp src/hdf5_util.cpp src/h5md.cpp
                                       src/output_set.cpp src/compare.cpp)
target_include_directories(granular_trajectory PUBLIC include ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(granular_trajectory PUBLIC ${HDF5_C_LIBRARIES} fmt::fmt)

# The package's InputError alone (header only), for programs that read files but not
# trajectories (granular-check).
add_library(granular_input_error INTERFACE)
target_include_directories(granular_input_error INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
add_subdirectory(tests)
