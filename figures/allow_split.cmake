# Runs a concave-flow step that may legitimately find the flow split into two solid blocks:
#   cmake [-DSKIP_IF_SPLIT=1] [-DSKIP_IF_NOT_STATIONARY=profiles.json] -P allow_split.cmake -- <cmd> <arg>...
# Exit 0 passes; exit 4 (granular-sim and granular-analysis: split into two solid blocks) writes
# the marker file `split_into_blocks` in the working directory and passes too, so that the run
# is recorded and left out of the scalings instead of failing the figures; anything else fails.
cmake_minimum_required(VERSION 3.25)

include(${CMAKE_CURRENT_LIST_DIR}/../ctest/command_after_separator.cmake)
if("${command}" STREQUAL "")
  message(FATAL_ERROR "allow_split.cmake: no command after --")
endif()

# -DSKIP_IF_SPLIT=1: a check of a flow property, which means nothing once the run has split.
if(SKIP_IF_SPLIT AND EXISTS split_into_blocks)
  message(STATUS "the run split into two solid blocks: nothing to check")
  return()
endif()
# -DSKIP_IF_NOT_STATIONARY=<profiles.json>: a check of a steady-state balance, which does not
# apply to a run whose profiles fail the stationarity rules (their accelerations are not zero).
if(SKIP_IF_NOT_STATIONARY AND EXISTS ${SKIP_IF_NOT_STATIONARY})
  file(READ ${SKIP_IF_NOT_STATIONARY} profiles)
  string(JSON stationary ERROR_VARIABLE err GET "${profiles}" stationary)
  if(NOT err AND stationary STREQUAL "OFF")
    message(STATUS "the run is not stationary over its measuring window (${SKIP_IF_NOT_STATIONARY}): "
                   "the steady-state balance does not apply, nothing to check")
    return()
  endif()
endif()

execute_process(COMMAND ${command} RESULT_VARIABLE rc ERROR_VARIABLE err)
if(err)
  message("${err}")
endif()
list(JOIN command " " shown)
if(rc STREQUAL "4")
  file(WRITE split_into_blocks "${shown}\n${err}")
  message(STATUS "split into two solid blocks: recorded (split_into_blocks), left out of the scalings")
elseif(NOT rc STREQUAL "0")
  message(FATAL_ERROR "exit ${rc}: ${shown}")
endif()
