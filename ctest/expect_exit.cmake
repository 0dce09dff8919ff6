# A command's exit code and output, for the checker's own tests:
#   cmake -DEXPECT_RC=<n> [-DEXPECT_REGEX=<re>] -P expect_exit.cmake -- <cmd> <arg>...
# runs the command, prints its output, and fails unless it exits with EXPECT_RC and (if given)
# its stdout followed by its stderr matches EXPECT_REGEX.
cmake_minimum_required(VERSION 3.25)

include(${CMAKE_CURRENT_LIST_DIR}/command_after_separator.cmake)
if("${command}" STREQUAL "")
  message(FATAL_ERROR "expect_exit.cmake: no command after --")
endif()
if("${EXPECT_RC}" STREQUAL "")
  message(FATAL_ERROR "expect_exit.cmake: EXPECT_RC is required")
endif()

execute_process(COMMAND ${command} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
list(JOIN command " " shown)
if(NOT rc STREQUAL "${EXPECT_RC}")
  message(FATAL_ERROR "exit ${rc}, expected ${EXPECT_RC}: ${shown}")
endif()
if(DEFINED EXPECT_REGEX AND NOT "${out}${err}" MATCHES "${EXPECT_REGEX}")
  message(FATAL_ERROR "output does not match '${EXPECT_REGEX}': ${shown}")
endif()
