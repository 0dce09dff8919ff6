# Test of figures/store_case.cmake on a fake repository (not the real one):
#   cmake -DWORK=<scratch folder> -P store_case_test.cmake
# A run folder <root>/build-resolved/runs/x whose JSON name absolute paths inside <root>, with a
# timing.txt of two phases (1.500 s and 2.250 s) and a window that was not stationary
# (attempt0/, 0.250 s), stored into <WORK>/archive/figdata/x: the stored JSON names the paths
# relative to <root>, provenance.json sums the wall time to 4.000 s, the attempt's files are
# stored as attempt0_<file>, the trajectory is not copied, and an earlier content of the target
# folder is replaced.
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/check_common.cmake)
if(NOT WORK)
  message(FATAL_ERROR "store_case_test.cmake: WORK is required")
endif()
set(store_case_script ${CMAKE_CURRENT_LIST_DIR}/../store_case.cmake)
file(REMOVE_RECURSE ${WORK})
set(root ${WORK}/fake_repository)
set(run ${root}/build-resolved/runs/x)
set(to ${WORK}/archive/figdata/x)
file(MAKE_DIRECTORY ${run}/attempt0)
file(WRITE ${run}/diffusion.json
  "{\n  \"trajectory\": \"${root}/build-resolved/runs/x/trajectory.h5\",\n  \"D\": 0.125\n}\n")
file(WRITE ${run}/profiles.json
  "{\n  \"trajectory\": \"${root}/build-resolved/runs/x/trajectory.h5\",\n  \"scene\": \"${root}/sim/scenes/concave.toml\",\n  \"stationary\": true\n}\n")
file(WRITE ${run}/timing.txt "phase=prepare wall_s=1.500\nphase=measure wall_s=2.250\n")
file(WRITE ${run}/attempt0/timing.txt "phase=measure wall_s=0.250\n")
file(WRITE ${run}/attempt0/profiles.json
  "{\n  \"trajectory\": \"${root}/build-resolved/runs/x/attempt0/trajectory.h5\",\n  \"stationary\": false\n}\n")
file(WRITE ${run}/trajectory.h5 "not to be stored\n")
# An earlier store of the case, to be replaced.
file(WRITE ${to}/stale.txt "from an earlier store\n")

# git must not find the real repository above the fake one.
execute_process(COMMAND ${CMAKE_COMMAND} -E env GIT_CEILING_DIRECTORIES=${WORK}
                        ${CMAKE_COMMAND} -DFROM=${run} -DTO=${to} -DSOURCE=${root} -P ${store_case_script}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "store_case: exit ${rc}\n${out}${err}")
if(NOT rc STREQUAL "0")
  check_fail("store_case exits ${rc}")
endif()

foreach(f diffusion.json profiles.json attempt0_profiles.json)
  check_file_lacks(${to}/${f} "${root}" "${f}: no absolute path into the repository")
endforeach()
check_json_equal(${to}/diffusion.json "build-resolved/runs/x/trajectory.h5" "diffusion.json: relative path" trajectory)
check_json_equal(${to}/diffusion.json "0.125" "diffusion.json: values kept" D)
check_json_equal(${to}/profiles.json "build-resolved/runs/x/trajectory.h5" "profiles.json: relative path" trajectory)
check_json_equal(${to}/profiles.json "sim/scenes/concave.toml" "profiles.json: relative scene" scene)
check_json_equal(${to}/attempt0_profiles.json "build-resolved/runs/x/attempt0/trajectory.h5"
                 "attempt0_profiles.json: relative path" trajectory)
check_file_matches(${to}/timing.txt "^phase=prepare wall_s=1\\.500\nphase=measure wall_s=2\\.250\n$" "timing.txt copied")
check_file_matches(${to}/attempt0_timing.txt "^phase=measure wall_s=0\\.250\n$" "attempt0_timing.txt stored")
check_file_matches(${to}/provenance.json "\"run_wall_s\": 4\\.000," "provenance.json: 1.500 + 2.250 + 0.250 s")
check_json_equal(${to}/provenance.json "x" "provenance.json is JSON naming the case" case)
check_file_matches(${to}/provenance.json "\"files\": \\[[^\n]*\"attempt0_timing.txt\"" "provenance.json lists the attempt's files")
foreach(f trajectory.h5 stale.txt)
  if(EXISTS ${to}/${f})
    check_fail("${f} is in the stored folder")
  endif()
endforeach()
if(EXISTS ${to}.storing)
  check_fail("the staging folder ${to}.storing is left")
endif()
# The run folder is left as it was.
file(READ ${run}/diffusion.json text)
string(FIND "${text}" "${root}/build-resolved" at)
if(at EQUAL -1)
  check_fail("the run folder's diffusion.json lost its absolute path")
endif()
check_done()
