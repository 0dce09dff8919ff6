# Tests of figures/run_case.cmake with fake_sim.sh in place of granular-sim:
#   cmake -DCASE=<split|resume> -DWORK=<scratch folder> -DFAKE_SIM=<fake_sim.sh> -P run_case_test.cmake
#   split   exit 4 with ALLOW_SPLIT=1 passes and leaves the marker `split_into_blocks` and
#           run_case.json with "split_into_blocks": true; without ALLOW_SPLIT it fails and leaves
#           neither;
#   resume  with RESUME=1 a second identical call does not run the simulation again, a call with
#           a changed argument does; without RESUME every call runs it;
#   extend  with EXTEND=2 and windows that are never stationary (fake_analysis.sh), the run is
#           continued twice, each time from the last frame of the window before and with one
#           sampling interval of preparation (with none, the first frame's stresses would be NaN).
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/check_common.cmake)
foreach(v CASE WORK FAKE_SIM)
  if(NOT ${v})
    message(FATAL_ERROR "run_case_test.cmake: ${v} is required")
  endif()
endforeach()
set(run_case_script ${CMAKE_CURRENT_LIST_DIR}/../run_case.cmake)
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

# run_case(<-D option>... -- <command>...): runs run_case.cmake in WORK; rc and output in
# run_rc and run_out.
function(run_case)
  set(options)
  set(cmd)
  set(after FALSE)
  foreach(a IN LISTS ARGN)
    if(after)
      list(APPEND cmd "${a}")
    elseif(a STREQUAL "--")
      set(after TRUE)
    else()
      list(APPEND options "${a}")
    endif()
  endforeach()
  execute_process(COMMAND ${CMAKE_COMMAND} ${options} -P ${run_case_script} -- ${cmd}
                  WORKING_DIRECTORY ${WORK} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "run_case ${options} -- ${cmd}: exit ${rc}\n${out}${err}")
  set(run_rc "${rc}" PARENT_SCOPE)
  set(run_out "${out}${err}" PARENT_SCOPE)
endfunction()

# The number of times the fake simulation ran (lines of calls.txt).
function(calls var)
  set(n 0)
  if(EXISTS ${WORK}/calls.txt)
    file(STRINGS ${WORK}/calls.txt lines)
    list(LENGTH lines n)
  endif()
  set(${var} ${n} PARENT_SCOPE)
endfunction()

set(sim_args run scene.toml --out . --overwrite)

if(CASE STREQUAL "split")
  run_case(-DALLOW_SPLIT=1 -- ${FAKE_SIM} ${sim_args} --set exit=4)
  if(NOT run_rc STREQUAL "0")
    check_fail("ALLOW_SPLIT=1, exit 4: run_case exits ${run_rc}, expected 0")
  endif()
  calls(n)
  if(NOT n EQUAL 1)
    check_fail("ALLOW_SPLIT=1, exit 4: the simulation ran ${n} times, expected 1")
  endif()
  # The marker holds the command and the simulation's message.
  check_file_matches(${WORK}/split_into_blocks "fake_sim.sh run scene.toml --out \\. --overwrite --set exit=4"
                     "split marker names the command")
  check_file_matches(${WORK}/split_into_blocks "the flow has split into two solid blocks"
                     "split marker holds the simulation's message")
  check_file_matches(${WORK}/run_case.json "\"split_into_blocks\": true" "run_case.json records the split")
  check_json_equal(${WORK}/run_case.json ON "run_case.json is JSON with split_into_blocks true" split_into_blocks)
  check_json_equal(${WORK}/run_case.json 0 "no extension" extensions)

  # Without ALLOW_SPLIT exit 4 is a failure, and the marker and run_case.json of the earlier
  # call are gone.
  run_case(-- ${FAKE_SIM} ${sim_args} --set exit=4)
  if(run_rc STREQUAL "0")
    check_fail("without ALLOW_SPLIT, exit 4: run_case passes")
  endif()
  # CMake wraps a long message at about 80 columns: white space folded before matching.
  string(REGEX REPLACE "[ \n]+" " " run_out_line "${run_out}")
  if(NOT run_out_line MATCHES "exit 4: [^ ]*fake_sim.sh run scene.toml")
    check_fail("without ALLOW_SPLIT, exit 4: no 'exit 4: <command>' in the output:\n${run_out}")
  endif()
  foreach(f split_into_blocks run_case.json)
    if(EXISTS ${WORK}/${f})
      check_fail("without ALLOW_SPLIT, exit 4: ${f} is left")
    endif()
  endforeach()

  # Any other failure is one with ALLOW_SPLIT too.
  run_case(-DALLOW_SPLIT=1 -- ${FAKE_SIM} ${sim_args} --set exit=3)
  if(run_rc STREQUAL "0")
    check_fail("ALLOW_SPLIT=1, exit 3: run_case passes")
  endif()
  if(EXISTS ${WORK}/split_into_blocks)
    check_fail("ALLOW_SPLIT=1, exit 3: split_into_blocks is written")
  endif()
elseif(CASE STREQUAL "extend")
  if(NOT FAKE_ANALYSIS)
    message(FATAL_ERROR "run_case_test.cmake: CASE=extend needs FAKE_ANALYSIS")
  endif()
  run_case(-DEXTEND=2 -DANALYSIS=${FAKE_ANALYSIS} -- ${FAKE_SIM} ${sim_args} --set run.sample_every=0.05)
  calls(n)
  if(NOT run_rc STREQUAL "0" OR NOT n EQUAL 3)
    check_fail("EXTEND=2, never stationary: exit ${run_rc} and ${n} runs, expected exit 0 and 3 runs")
  endif()
  file(STRINGS ${WORK}/calls.txt lines)
  list(GET lines 1 second)
  list(GET lines 2 third)
  if(NOT second MATCHES "initial\\.from=attempt0/trajectory\\.h5 --set run\\.strain_prepare=0\\.05( |$)")
    check_fail("EXTEND=2: the first extension is not prepared over one sampling interval from attempt0: ${second}")
  endif()
  if(NOT third MATCHES "initial\\.from=attempt1/trajectory\\.h5 --set run\\.strain_prepare=0\\.05( |$)")
    check_fail("EXTEND=2: the second extension is not prepared over one sampling interval from attempt1: ${third}")
  endif()
  check_json_equal(${WORK}/run_case.json 2 "extend: the extensions" extensions)
  # Resumed: the last attempt, recorded as finished by another command, is run again; the ones
  # before it (kept in attempt0/, attempt1/) are not.
  file(REMOVE ${WORK}/run_case.json)
  file(WRITE ${WORK}/.run_case_attempt2_done "another command\n")
  run_case(-DRESUME=1 -DEXTEND=2 -DANALYSIS=${FAKE_ANALYSIS} -- ${FAKE_SIM} ${sim_args} --set run.sample_every=0.05)
  calls(n)
  if(NOT run_rc STREQUAL "0" OR NOT n EQUAL 4)
    check_fail("EXTEND=2, resumed with attempt 2 finished by another command: exit ${run_rc} and ${n} runs in all, expected exit 0 and 4")
  endif()
  # Resumed again: everything matches, nothing runs.
  file(REMOVE ${WORK}/run_case.json)
  run_case(-DRESUME=1 -DEXTEND=2 -DANALYSIS=${FAKE_ANALYSIS} -- ${FAKE_SIM} ${sim_args} --set run.sample_every=0.05)
  calls(n)
  if(NOT run_rc STREQUAL "0" OR NOT n EQUAL 4)
    check_fail("EXTEND=2, resumed with every attempt finished by this command: exit ${run_rc} and ${n} runs in all, expected 4")
  endif()
elseif(CASE STREQUAL "resume")
  # First call: runs.
  run_case(-DRESUME=1 -- ${FAKE_SIM} ${sim_args} --set run.strain_measure=2)
  calls(n)
  if(NOT run_rc STREQUAL "0" OR NOT n EQUAL 1)
    check_fail("RESUME=1, first call: exit ${run_rc} and ${n} runs, expected exit 0 and 1 run")
  endif()
  check_json_equal(${WORK}/run_case.json OFF "first call: not split" split_into_blocks)
  check_json_equal(${WORK}/run_case.json 2 "first call: the window strain" extension_strain_each)
  check_file_matches(${WORK}/run_case.json "\"command\": \"[^\"]*fake_sim.sh run scene.toml --out \\. --overwrite --set run.strain_measure=2\""
                     "first call: the command")

  # Second identical call: kept, not run again.
  run_case(-DRESUME=1 -- ${FAKE_SIM} ${sim_args} --set run.strain_measure=2)
  calls(n)
  if(NOT run_rc STREQUAL "0" OR NOT n EQUAL 1)
    check_fail("RESUME=1, identical second call: exit ${run_rc} and ${n} runs in all, expected exit 0 and 1 run")
  endif()
  if(NOT run_out MATCHES "finished earlier with this command")
    check_fail("RESUME=1, identical second call: no 'finished earlier' message")
  endif()

  # A changed argument: runs again, and run_case.json records the new command.
  run_case(-DRESUME=1 -- ${FAKE_SIM} ${sim_args} --set run.strain_measure=3)
  calls(n)
  if(NOT run_rc STREQUAL "0" OR NOT n EQUAL 2)
    check_fail("RESUME=1, changed argument: exit ${run_rc} and ${n} runs in all, expected exit 0 and 2 runs")
  endif()
  check_file_matches(${WORK}/calls.txt "run.strain_measure=3" "changed argument: the simulation saw the new argument")
  check_json_equal(${WORK}/run_case.json 3 "changed argument: the new window strain" extension_strain_each)

  # Without RESUME an identical call runs again.
  calls(before)
  run_case(-- ${FAKE_SIM} ${sim_args} --set run.strain_measure=3)
  calls(n)
  math(EXPR ran "${n} - ${before}")
  if(NOT run_rc STREQUAL "0" OR NOT ran EQUAL 1)
    check_fail("no RESUME, identical call: exit ${run_rc} and ${ran} runs, expected exit 0 and 1 run")
  endif()
else()
  message(FATAL_ERROR "run_case_test.cmake: unknown CASE '${CASE}'")
endif()
check_done()
