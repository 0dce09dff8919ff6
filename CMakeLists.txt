cmake_minimum_required(VERSION 3.25)
project(granular-diffusion VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Reproduction of Artoni, Larcher, Jenkins, Richard: Self-Diffusion in Inhomogeneous Granular Shearing Flows")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
# Release builds target x86-64-v3 (AVX2, FMA) where the build machine has it, x86-64-v2 otherwise.
set(granular_default_march "x86-64-v2")
if(EXISTS /proc/cpuinfo)
  file(READ /proc/cpuinfo granular_cpuinfo)
  if(granular_cpuinfo MATCHES " avx2" AND granular_cpuinfo MATCHES " fma" AND granular_cpuinfo MATCHES " bmi2")
    set(granular_default_march "x86-64-v3")
  endif()
endif()
set(GRANULAR_MARCH "${granular_default_march}" CACHE STRING "Target ISA for Release builds (-march)")
# Link-time optimisation is off by default: with it every executable that links the analysis
# or the engine library re-optimises the whole library at link time, which makes the build
# slower, while granular-sim with and without it writes bit-identical trajectories at the same
# speed (homogeneous shear, phi 0.55, 10 d, 2.45e7 and 2.47e7 particle-steps/s, AMD EPYC).
option(GRANULAR_LTO "link-time optimisation of Release builds" OFF)
if(GRANULAR_LTO AND CMAKE_BUILD_TYPE STREQUAL "Release")
  include(CheckIPOSupported)
  check_ipo_supported(RESULT granular_ipo OUTPUT granular_ipo_message LANGUAGES CXX)
  if(granular_ipo)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
  endif()
endif()
# No errno from sqrt and no trapping floating-point exceptions (none is ever enabled): the force
# loop has selects on sqrt and division, which the vectoriser may then evaluate on both sides.
# Neither flag changes a computed value.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -march=${GRANULAR_MARCH} -fno-math-errno -fno-trapping-math -DNDEBUG")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Unity builds for the analysis library and the test programs (not the engine, whose force
# loop is compiled on its own): same objects' results, about half the compile time.
option(GRANULAR_UNITY_BUILD "Compile the analysis library and the tests in batches" ON)
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)  # Boost.Math: Student t quantiles for real degrees of freedom
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(GTest REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(VTK 9 REQUIRED COMPONENTS IOXML CommonCore CommonDataModel)
find_program(GNUPLOT gnuplot REQUIRED)
find_program(LAMMPS_EXECUTABLE NAMES lmp lmp_serial)

# Run-wide configuration of the figure pipeline (see README "Tiers").
set(GRANULAR_TIER "small" CACHE STRING "Figure tier: small or paper")
set_property(CACHE GRANULAR_TIER PROPERTY STRINGS small paper)

enable_testing()
include(GoogleTest)

add_subdirectory(trajectory)
add_subdirectory(sim)
add_subdirectory(lammps)
add_subdirectory(analysis)
add_subdirectory(apps)
add_subdirectory(ctest)

add_subdirectory(figures)
