# The LAMMPS link, the independent reference engine: the reference deck (decks/), the export of
# a scene as a deck (granular-sim export-lammps), the import of LAMMPS output as trajectory.h5
# (granular-analysis import-lammps), and the params line through which a deck tells the importer
# its run parameters (include/granular_lammps/params.hpp). See README.md.
add_library(granular_lammps_params STATIC src/params.cpp)
target_include_directories(granular_lammps_params PUBLIC include)

# Export: needs the scene and the packing of the engine.
add_library(granular_lammps_export STATIC src/export.cpp)
target_link_libraries(granular_lammps_export PUBLIC granular_sim granular_lammps_params PRIVATE fmt::fmt)
target_compile_definitions(granular_lammps_export PRIVATE GRANULAR_VERSION="${PROJECT_VERSION}")

# Import: writes trajectory.h5 through the trajectory library; malformed input is reported as
# the trajectory library's InputError, which granular-analysis maps to exit code 2.
add_library(granular_lammps_import STATIC src/import.cpp)
target_link_libraries(granular_lammps_import PUBLIC granular_trajectory granular_lammps_params PRIVATE fmt::fmt)

add_subdirectory(tests)
