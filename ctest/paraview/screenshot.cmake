# One screenshot of a concave run taken by ParaView's GUI under Xvfb, and its check:
#   cmake -DPARAVIEW=<paraview> -DXVFB_RUN=<xvfb-run> -DTOOL=<granular-paraview> -DRUN_DIR=<run>
#         -DNAME=<name> [-DHIDE_DATA=ON -DEXPECT=reject] -P screenshot.cmake
# in the working directory (runs/paraview/ of the build):
#   1. <name>.pvsm: `granular-paraview state RUN_DIR` (the view of paper/paraview/README.md);
#   2. <name>.xml: the XML test script (screenshot.xml.in) whose image comparison against a
#      baseline that does not exist makes ParaView save the view as <name>/<name>.png;
#   3. xvfb-run paraview --state=<name>.pvsm --test-script=<name>.xml --exit (output in
#      <name>.log): loads the state, renders, saves the screenshot, quits;
#   4. `granular-paraview check <name>/<name>.png`: the picture must show the particles, with
#      both ends of the v_x colour map. With -DEXPECT=reject (the empty view, HIDE_DATA=ON) the
#      check must reject the picture instead: the test passes only then.
# Without ParaView or xvfb-run, or when the run has split into two solid blocks, the script
# prints "paraview test skipped: <reason>" and exits 0; the test's SKIP_REGULAR_EXPRESSION reports
# it as skipped.
cmake_minimum_required(VERSION 3.25)

foreach(var IN ITEMS PARAVIEW XVFB_RUN TOOL RUN_DIR NAME)
  if("${${var}}" STREQUAL "")
    message(FATAL_ERROR "screenshot.cmake: -D${var}=... is required")
  endif()
endforeach()
foreach(program IN ITEMS PARAVIEW XVFB_RUN)
  if(NOT EXISTS "${${program}}" OR IS_DIRECTORY "${${program}}")
    message("paraview test skipped: ${${program}} not found (${program}); "
            "install ParaView and Xvfb with scripts/install-deps --paraview, then re-run cmake")
    return()
  endif()
endforeach()
# figures/allow_split.cmake leaves this marker when the flow has split into two solid blocks:
# the run then has no profiles to show.
if(EXISTS ${RUN_DIR}/split_into_blocks)
  message("paraview test skipped: ${RUN_DIR} split into two solid blocks (split_into_blocks), no profiles to show")
  return()
endif()

# The screenshot's size: granular-paraview state frames the view for 1.25 times wider than high.
set(WIDTH 1000)
set(HEIGHT 800)
# In script mode CMAKE_CURRENT_BINARY_DIR is the working directory (runs/paraview/).
set(state ${CMAKE_CURRENT_BINARY_DIR}/${NAME}.pvsm)
set(script ${CMAKE_CURRENT_BINARY_DIR}/${NAME}.xml)
set(shot_dir ${CMAKE_CURRENT_BINARY_DIR}/${NAME})
set(shot ${shot_dir}/${NAME}.png)
set(log ${CMAKE_CURRENT_BINARY_DIR}/${NAME}.log)
# A baseline path that never exists: ParaView then writes the captured view under its name.
set(BASELINE ${shot_dir}/no-baseline/${NAME}.png)

# 1. the state file
set(state_args state ${RUN_DIR} --out ${state})
if(HIDE_DATA)
  list(APPEND state_args --hide-data)
endif()
execute_process(COMMAND ${TOOL} ${state_args} RESULT_VARIABLE rc)
if(NOT rc STREQUAL "0")
  message(FATAL_ERROR "granular-paraview state failed (exit ${rc})")
endif()

# 2. the test script; 3. ParaView
configure_file(${CMAKE_CURRENT_LIST_DIR}/screenshot.xml.in ${script} @ONLY)
file(REMOVE_RECURSE ${shot_dir})
file(MAKE_DIRECTORY ${shot_dir}/runtime)
file(CHMOD ${shot_dir}/runtime DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
# --dr: none of the user's settings; XDG_CONFIG_HOME, XDG_RUNTIME_DIR (Qt wants it private): the
# settings file ParaView writes on exit and Qt's runtime files stay in the build tree; TERM=dumb:
# a log without colour codes; --no-mpi: no MPI start-up for a single GUI process.
set(paraview_cmd ${CMAKE_COMMAND} -E env XDG_CONFIG_HOME=${shot_dir}/config
    XDG_RUNTIME_DIR=${shot_dir}/runtime TERM=dumb
    ${XVFB_RUN} -a -e ${shot_dir}/xvfb.log -s "-screen 0 1280x1024x24"
    ${PARAVIEW} --dr --no-mpi --state=${state} --test-script=${script} --test-directory=${shot_dir} --exit)
list(JOIN paraview_cmd " " shown)
message(STATUS "${shown}")
string(TIMESTAMP start "%s")
execute_process(COMMAND ${paraview_cmd} RESULT_VARIABLE rc OUTPUT_FILE ${log} ERROR_FILE ${log} TIMEOUT 120)
string(TIMESTAMP stop "%s")
math(EXPR elapsed "${stop} - ${start}")
# The log as a CMake list of lines, for the messages below: without terminal colour codes, and
# with the characters that CMake lists treat specially ([ ] ;) replaced.
file(READ ${log} log_text)
string(ASCII 27 escape)
string(REGEX REPLACE "${escape}\\[[0-9;]*m" "" log_text "${log_text}")
string(REPLACE "[" "(" log_text "${log_text}")
string(REPLACE "]" ")" log_text "${log_text}")
string(REPLACE ";" "," log_text "${log_text}")
string(REPLACE "\n" ";" log_lines "${log_text}")
list(LENGTH log_lines n)
set(log_tail ${log_lines})
if(n GREATER 40)
  math(EXPR first "${n} - 40")
  list(SUBLIST log_lines ${first} 40 log_tail)
endif()
list(JOIN log_tail "\n  " log_tail)
if(NOT rc STREQUAL "0")
  message(FATAL_ERROR "ParaView failed (${rc}) after ${elapsed} s; last lines of ${log}:\n  ${log_tail}")
endif()
if(NOT EXISTS ${shot})
  message(FATAL_ERROR "ParaView exited after ${elapsed} s without writing ${shot}; last lines of ${log}:\n  ${log_tail}")
endif()
# VTK's errors (a file that cannot be read, a filter that fails) are logged as "ERR|" lines while
# the GUI carries on: any of them fails the test.
set(vtk_errors ${log_lines})
list(FILTER vtk_errors INCLUDE REGEX "ERR\\|")
if(vtk_errors)
  list(JOIN vtk_errors "\n  " vtk_errors)
  message(FATAL_ERROR "ParaView reported errors (${log}):\n  ${vtk_errors}")
endif()
message(STATUS "ParaView wrote ${shot} in ${elapsed} s (the comparison with the missing baseline "
               "is logged as failed in ${log}: that is how the screenshot is saved)")

# 4. the check
execute_process(COMMAND ${TOOL} check ${shot} RESULT_VARIABLE rc)
if(EXPECT STREQUAL "reject")
  if(rc STREQUAL "1")
    message(STATUS "the check rejects the view without data, as it must")
  else()
    message(FATAL_ERROR "the check did not reject the view without data (exit ${rc}, expected 1)")
  endif()
elseif(NOT rc STREQUAL "0")
  message(FATAL_ERROR "the screenshot ${shot} does not show the run (granular-paraview check exit ${rc})")
endif()
