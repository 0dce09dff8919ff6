# The figure chains' LAMMPS engine (figures/lammps_run.cmake) continuing a concave run of LAMMPS
# itself, as the g continuation and the window extensions of `make figures ENGINE=lammps` do:
#   cmake -DSIM=<granular-sim> -DANALYSIS=<granular-analysis> -DLAMMPS=<lmp> -DLAUNCH=<launcher>
#         -DFROM=<folder of an imported concave LAMMPS run> -DSCENE=<concave scene> -DCELL=<size>
#         -P lammps_continuation.cmake
# in the working directory. Passes when the run ends, LAMMPS is named with its version, launcher and
# ranks (lammps_run.json, timing.txt), and the new deck keeps the walls of the run it continues:
# the counts of atom types 1, 2, 3 of its data.lammps equal those of FROM's.
cmake_minimum_required(VERSION 3.25)
foreach(v SIM ANALYSIS LAMMPS LAUNCH FROM SCENE CELL)
  if("${${v}}" STREQUAL "")
    message(FATAL_ERROR "lammps_continuation.cmake: -D${v}= is required")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -DSIM=${SIM} -DANALYSIS=${ANALYSIS} -DLAMMPS=${LAMMPS} "-DLAUNCH=${LAUNCH}"
                        -P ${CMAKE_CURRENT_LIST_DIR}/../figures/lammps_run.cmake --
                        run ${SCENE} --out . --quiet --overwrite --set "cell.size=${CELL}" --set flow.shear_rate=1e-2
                        --set flow.g=4e-4 --set run.strain_prepare=0.05 --set run.strain_measure=1
                        --set run.sample_every=0.05 --set initial.from=${FROM}/trajectory.h5
                        --set "initial.tile=[1,1]"
                RESULT_VARIABLE rc)
if(NOT rc STREQUAL "0")
  message(FATAL_ERROR "lammps_run.cmake exited ${rc}")
endif()
foreach(f trajectory.h5 lammps_run.json timing.txt)
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "no ${f} after the run")
  endif()
endforeach()
file(READ lammps_run.json run)
string(JSON engine GET "${run}" engine)
string(JSON version GET "${run}" version)
string(JSON ranks GET "${run}" ranks)
if(NOT engine STREQUAL "lammps" OR version STREQUAL "" OR ranks LESS 1)
  message(FATAL_ERROR "lammps_run.json does not name the engine, its version and its ranks: ${run}")
endif()
# Atom types of a data file's Atoms section: "<id> <type> <diameter> ..." lines.
function(type_counts var file)
  file(STRINGS ${file} lines REGEX "^[0-9]+ [123] [0-9.eE+-]+ ")
  set(c1 0)
  set(c2 0)
  set(c3 0)
  foreach(line IN LISTS lines)
    string(REGEX MATCH "^[0-9]+ ([123]) " m "${line}")
    math(EXPR c${CMAKE_MATCH_1} "${c${CMAKE_MATCH_1}} + 1")
  endforeach()
  set(${var} "${c1} ${c2} ${c3}" PARENT_SCOPE)
endfunction()
type_counts(before ${FROM}/data.lammps)
type_counts(after data.lammps)
if(NOT before STREQUAL after)
  message(FATAL_ERROR "the continuation's walls differ from those of the run it continues: types 1 2 3 = ${after}, not ${before}")
endif()
message(STATUS "LAMMPS ${version} on ${ranks} ranks continued ${FROM}: atom types 1 2 3 = ${after}")
