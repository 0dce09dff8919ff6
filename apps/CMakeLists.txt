# The two command-line programs, above every library they use: granular-sim (the engine and the
# export of a scene as a LAMMPS deck) and granular-analysis (the analysis and the import of
# LAMMPS output). No library includes anything of here.
add_executable(granular-sim granular-sim/main.cpp)
target_link_libraries(granular-sim PRIVATE granular_sim granular_lammps_export CLI11::CLI11)

add_executable(granular-analysis granular-analysis/main.cpp)
target_link_libraries(granular-analysis PRIVATE granular_analysis granular_lammps_import CLI11::CLI11)
