# One case's simulation step with LAMMPS as the engine (`make figures ENGINE=lammps`): the same
# arguments as `granular-sim run`, the run made by LAMMPS under an MPI launcher.
#   cmake -DSIM=<granular-sim> -DANALYSIS=<granular-analysis> -DLAMMPS=<lmp> "-DLAUNCH=mpirun -np 2"
#         -P lammps_run.cmake -- run <scene> --out . [--quiet] [--overwrite|--resume] [--set k=v]...
# in the case's folder: granular-sim export-lammps writes the deck of the scene and its --set values
# (initial.from may name an imported LAMMPS trajectory: the g continuation and the window
# extensions of figures/run_case.cmake start from LAMMPS's own states), LAMMPS runs it under LAUNCH,
# granular-analysis import-lammps converts the dumps into trajectory.h5, and the dumps are removed.
# lammps_run.json and timing.txt name the engine, its version, the launcher, the rank count and the
# wall time. LAMMPS cannot resume a killed run: --resume runs the case again from its start. A run
# of LAMMPS has no split detection of its own; the analysis's (profiles.json split_into_blocks)
# sets such a run apart, as it does for granular-sim's.
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/../ctest/command_after_separator.cmake)
foreach(v SIM ANALYSIS LAMMPS LAUNCH)
  if("${${v}}" STREQUAL "")
    message(FATAL_ERROR "lammps_run.cmake: -D${v}=... is required")
  endif()
endforeach()
list(LENGTH command n)
if(n LESS 2)
  message(FATAL_ERROR "lammps_run.cmake: expected `-- run <scene> --out <dir> [--set k=v]...`")
endif()
list(GET command 0 verb)
list(GET command 1 scene)
if(NOT verb STREQUAL "run")
  message(FATAL_ERROR "lammps_run.cmake: only `run` is supported, not '${verb}'")
endif()

# The deck's arguments: the scene, the output folder, every --set (and --allow-long).
set(out ".")
set(export_args)
set(i 2)
while(i LESS n)
  list(GET command ${i} arg)
  math(EXPR next "${i} + 1")
  if(arg STREQUAL "--out" AND next LESS n)
    list(GET command ${next} out)
    set(i ${next})
  elseif(arg STREQUAL "--set" AND next LESS n)
    list(GET command ${next} value)
    list(APPEND export_args --set "${value}")
    set(i ${next})
  elseif(arg STREQUAL "--allow-long")
    list(APPEND export_args --allow-long)
  elseif(arg MATCHES "^--(quiet|overwrite|resume)$")
    # granular-sim's own: the deck is always written afresh, LAMMPS's screen output goes to its log.
  else()
    message(FATAL_ERROR "lammps_run.cmake: argument '${arg}' has no LAMMPS equivalent")
  endif()
  math(EXPR i "${i} + 1")
endwhile()
file(MAKE_DIRECTORY ${out})
file(REMOVE ${out}/trajectory.h5 ${out}/lammps_run.json ${out}/timing.txt)

execute_process(COMMAND ${SIM} export-lammps ${scene} --out ${out} --overwrite ${export_args}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc STREQUAL "0")
  message(FATAL_ERROR "${err}granular-sim export-lammps exited ${rc}")
endif()

# The launcher: a command line (`mpirun -np 8`, `srun -n 64`), split on spaces; its rank count is
# the number after -np, -n or --ntasks (1 without a launcher).
separate_arguments(launch UNIX_COMMAND "${LAUNCH}")
set(ranks 1)
if(LAUNCH MATCHES "(-np|-n|--ntasks)[ =]+([0-9]+)")
  set(ranks ${CMAKE_MATCH_2})
endif()
set(env)
if(LAUNCH MATCHES "mpirun|mpiexec")
  # OpenMPI refuses root without the two variables (CI containers); yield_when_idle keeps a rank
  # that waits for a message from spinning on a core another rank needs.
  set(env ${CMAKE_COMMAND} -E env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
      OMPI_MCA_mpi_yield_when_idle=1 OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_hwloc_base_binding_policy=none)
endif()
string(TIMESTAMP t0 "%s%f")
execute_process(COMMAND ${env} ${launch} ${LAMMPS} -in in.lammps -log log.lammps -screen none
                WORKING_DIRECTORY ${out} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE lmp_out)
string(TIMESTAMP t1 "%s%f")
if(NOT rc STREQUAL "0")
  message(FATAL_ERROR "${lmp_out}${err}LAMMPS exited ${rc} under '${LAUNCH}' (${out}/log.lammps)")
endif()

execute_process(COMMAND ${ANALYSIS} import-lammps . --out . WORKING_DIRECTORY ${out}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc STREQUAL "0")
  message(FATAL_ERROR "${err}granular-analysis import-lammps exited ${rc}")
endif()
file(GLOB dumps ${out}/dump.*.lammpstrj)
if(dumps)
  file(REMOVE ${dumps})
endif()

# What ran: LAMMPS's version line, its steps and atoms (the log's "Loop time of ... steps with N
# atoms" lines, summed over the runs of the deck), and the wall time of the launcher.
file(READ ${out}/log.lammps log)
string(REGEX MATCH "^LAMMPS \\(([^)]*)\\)" m "${log}")
set(version "${CMAKE_MATCH_1}")
string(REGEX MATCHALL "Loop time of [0-9.eE+-]+ on [0-9]+ procs for [0-9]+ steps with [0-9]+ atoms" loops "${log}")
set(steps 0)
set(atoms 0)
foreach(loop IN LISTS loops)
  string(REGEX MATCH "for ([0-9]+) steps with ([0-9]+) atoms" m "${loop}")
  math(EXPR steps "${steps} + ${CMAKE_MATCH_1}")
  set(atoms ${CMAKE_MATCH_2})
endforeach()
# Microseconds since the epoch, as wall seconds with three decimals.
math(EXPR wall_ms "(${t1} - ${t0}) / 1000")
math(EXPR wall_whole "${wall_ms} / 1000")
math(EXPR wall_frac "1000 + ${wall_ms} % 1000")
string(SUBSTRING "${wall_frac}" 1 3 wall_frac)
set(wall "${wall_whole}.${wall_frac}")
file(WRITE ${out}/timing.txt
     "timing phase=lammps steps=${steps} particles=${atoms} wall_s=${wall} threads=1 ranks=${ranks} engine=lammps\n")
string(REPLACE "\"" "\\\"" launch_json "${LAUNCH}")
file(WRITE ${out}/lammps_run.json "{
  \"engine\": \"lammps\",
  \"version\": \"${version}\",
  \"launcher\": \"${launch_json}\",
  \"ranks\": ${ranks},
  \"steps\": ${steps},
  \"particles\": ${atoms},
  \"wall_s\": ${wall}
}
")
message(STATUS "LAMMPS (${version}) on ${ranks} ranks: ${steps} steps of ${atoms} particles in ${wall} s")
