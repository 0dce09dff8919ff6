# Runs a concave-flow step that may legitimately find the flow split into two solid blocks:
#   cmake [-DSKIP_IF_SPLIT=1] -P allow_split.cmake -- <cmd> <arg>...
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
