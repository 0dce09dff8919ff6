# Runs the simulation of one case of the resolved tier:
#   cmake [-DALLOW_SPLIT=1] [-DEXTEND=<n> -DANALYSIS=<granular-analysis>] [-DRESUME=1]
#         -P run_case.cmake -- <granular-sim> run <scene> --out . --overwrite [--set k=v]...
# in the case's folder (the step's working directory).
#
# ALLOW_SPLIT: exit 4 of granular-sim (the concave flow split into two solid blocks) leaves the
#   marker `split_into_blocks` and passes, as figures/allow_split.cmake does.
# EXTEND=<n>: a concave run is prepared longer until it is stationary. After the run,
#   `granular-analysis profiles` tests its measuring window (the halves and trend rules,
#   paper/methods.md section 3); a window that fails is kept as attempt<k>/ and counts as
#   preparation: the run goes on from its last frame (initial.from = attempt<k>/trajectory.h5,
#   run.strain_prepare = 0, initial.tile = [1, 1]) with a new window of the same length, at most
#   n times. `run_case.json` records the attempts and the preparation strain they add.
# RESUME: the case is not run again if its folder holds a finished run of the same command and
#   the same granular-sim (run_case.json), and a killed run continues from its checkpoint
#   (--resume instead of --overwrite); used when the resolved tier's cases are refreshed into the
#   archive (`make figures TIER=resolved STORE=archive`), so that the same command picks up where
#   a killed one stopped.
cmake_minimum_required(VERSION 3.25)

include(${CMAKE_CURRENT_LIST_DIR}/../ctest/command_after_separator.cmake)
if("${command}" STREQUAL "")
  message(FATAL_ERROR "run_case.cmake: no command after --")
endif()
list(GET command 0 sim)
file(SHA256 ${sim} sim_hash)
list(JOIN command " " shown)
string(SHA256 signature "${shown} ${sim_hash} EXTEND=${EXTEND}")
if(NOT EXTEND)
  set(EXTEND 0)
endif()

if(RESUME AND EXISTS run_case.json)
  file(READ run_case.json done)
  string(JSON done_signature ERROR_VARIABLE err GET "${done}" signature)
  if(NOT err AND done_signature STREQUAL signature AND EXISTS trajectory.h5)
    message(STATUS "finished earlier with this command and this granular-sim (run_case.json): kept")
    return()
  endif()
endif()
file(REMOVE run_case.json split_into_blocks)
# What a killed call of the same command and binary left (the finished attempts, the checkpoint)
# is continued; anything else is started afresh.
set(previous "")
if(EXISTS .run_case_signature)
  file(READ .run_case_signature previous)
endif()
if(NOT RESUME OR NOT previous STREQUAL signature)
  file(GLOB stale .run_case_attempt*_done attempt*)
  if(stale)
    file(REMOVE_RECURSE ${stale})
  endif()
  file(REMOVE checkpoint.h5)
endif()
file(WRITE .run_case_signature "${signature}")

# The attempts a killed case had finished, when resuming; otherwise a fresh start.
set(attempt 0)
while(EXISTS attempt${attempt}/trajectory.h5)
  math(EXPR attempt "${attempt} + 1")
endwhile()

# The value of `--set <key>=<value>` in the command, or <default> where it sets none.
function(command_setting var key default)
  set(value ${default})
  string(REPLACE "." "\\." pattern "${key}")
  foreach(arg IN LISTS command)
    if(arg MATCHES "^${pattern}=(.*)$")
      set(value ${CMAKE_MATCH_1})
    endif()
  endforeach()
  set(${var} ${value} PARENT_SCOPE)
endfunction()

# The command of attempt k: the first as given, the later ones from the last frame of the one
# before.
function(attempt_command var k)
  set(cmd ${command})
  if(k GREATER 0)
    math(EXPR previous "${k} - 1")
    # One sampling interval of preparation, so that the first frame's interval averages (the
    # stresses) have steps to average: with no preparation they would be NaN, which the analysis
    # refuses.
    command_setting(prepare run.sample_every 0.1)
    list(APPEND cmd --set initial.from=attempt${previous}/trajectory.h5 --set run.strain_prepare=${prepare}
                    --set "initial.tile=[1,1]")
  endif()
  if(RESUME AND EXISTS checkpoint.h5)
    list(TRANSFORM cmd REPLACE "^--overwrite$" "--resume")
  endif()
  set(${var} ${cmd} PARENT_SCOPE)
endfunction()

set(split false)
set(stationary "not tested")
while(TRUE)
  attempt_command(cmd ${attempt})
  list(JOIN cmd " " cmd_shown)
  # An attempt finished by another command (an earlier version of this script) is run again.
  set(done_command "")
  if(EXISTS .run_case_attempt${attempt}_done)
    file(READ .run_case_attempt${attempt}_done done_command)
    string(STRIP "${done_command}" done_command)
    string(REPLACE " --resume" " --overwrite" done_plain "${done_command}")
    string(REPLACE " --resume" " --overwrite" cmd_plain "${cmd_shown}")
    if(NOT done_plain STREQUAL cmd_plain)
      message(STATUS "attempt ${attempt} was finished by another command: run again")
      file(REMOVE .run_case_attempt${attempt}_done checkpoint.h5 trajectory.h5)
      attempt_command(cmd ${attempt})
      list(JOIN cmd " " cmd_shown)
    endif()
  endif()
  if(RESUME AND EXISTS .run_case_attempt${attempt}_done)
    message(STATUS "attempt ${attempt} finished earlier: ${cmd_shown}")
    set(rc 0)
    set(err "")
  else()
    message(STATUS "attempt ${attempt}: ${cmd_shown}")
    execute_process(COMMAND ${cmd} RESULT_VARIABLE rc ERROR_VARIABLE err)
    if(err)
      message("${err}")
    endif()
    if(rc STREQUAL "0")
      file(WRITE .run_case_attempt${attempt}_done "${cmd_shown}\n")
    endif()
  endif()
  if(rc STREQUAL "4" AND ALLOW_SPLIT)
    file(WRITE split_into_blocks "${cmd_shown}\n${err}")
    message(STATUS "split into two solid blocks: recorded (split_into_blocks), left out of the scalings")
    set(split true)
    break()
  elseif(NOT rc STREQUAL "0")
    message(FATAL_ERROR "exit ${rc}: ${cmd_shown}")
  endif()
  if(EXTEND EQUAL 0)
    break()
  endif()
  execute_process(COMMAND ${ANALYSIS} profiles trajectory.h5 --out . RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(rc STREQUAL "4" AND ALLOW_SPLIT)
    file(WRITE split_into_blocks "${ANALYSIS} profiles trajectory.h5\n${err}")
    set(split true)
    break()
  elseif(NOT rc STREQUAL "0")
    message(FATAL_ERROR "exit ${rc}: ${ANALYSIS} profiles trajectory.h5\n${err}")
  endif()
  file(READ profiles.json profiles)
  string(JSON stationary GET "${profiles}" stationary)
  if(stationary STREQUAL "ON" OR stationary STREQUAL "true")
    set(stationary true)
    break()
  endif()
  set(stationary false)
  string(JSON worst ERROR_VARIABLE err GET "${profiles}" stationarity worst)
  if(attempt GREATER_EQUAL EXTEND)
    message(STATUS "attempt ${attempt} is not stationary (${worst}); no extension left (EXTEND=${EXTEND})")
    break()
  endif()
  message(STATUS "attempt ${attempt} is not stationary (${worst}): its window becomes preparation")
  file(MAKE_DIRECTORY attempt${attempt})
  foreach(f trajectory.h5 checkpoint.h5 timing.txt profiles.json profiles.dat profiles.h5 profiles.vtp)
    if(EXISTS ${f})
      file(RENAME ${f} attempt${attempt}/${f})
    endif()
  endforeach()
  math(EXPR attempt "${attempt} + 1")
endwhile()

# The strain that the failed windows added to the preparation.
command_setting(window run.strain_measure 0)
string(TIMESTAMP now "%Y-%m-%dT%H:%M:%SZ" UTC)
file(WRITE run_case.json "{\n  \"signature\": \"${signature}\",\n  \"command\": \"${shown}\",\n  \"extensions\": ${attempt},\n  \"extension_strain_each\": ${window},\n  \"max_extensions\": ${EXTEND},\n  \"stationary\": \"${stationary}\",\n  \"split_into_blocks\": ${split},\n  \"finished\": \"${now}\"\n}\n")
