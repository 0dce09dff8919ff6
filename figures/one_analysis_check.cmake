# The test of the one-analysis check (figures/one_analysis.cmake; paper/methods.md, section 9):
#   cmake -DANALYSIS=<granular-analysis> -DWORK=<scratch folder> -DRUNS=<run a>,<run b>
#         -P one_analysis_check.cmake
# Copies the documents of two homogeneous runs of the tier (one version) and runs the scaling of
# the two: the check passes; with b's analysis_commit changed, and again with it removed, the
# scaling still runs but records "mixed", and the check must fail naming b's diffusion.json.
cmake_minimum_required(VERSION 3.25)
if(NOT ANALYSIS OR NOT WORK OR NOT RUNS)
  message(FATAL_ERROR "usage: cmake -DANALYSIS=<granular-analysis> -DWORK=<dir> -DRUNS=<a>,<b> -P one_analysis_check.cmake")
endif()
string(REPLACE "," ";" runs "${RUNS}")
list(GET runs 0 run_a)
list(GET runs 1 run_b)
file(REMOVE_RECURSE ${WORK})
foreach(pair "a;${run_a}" "b;${run_b}")
  list(GET pair 0 name)
  list(GET pair 1 from)
  file(GLOB docs ${from}/*.json ${from}/*.dat)
  file(MAKE_DIRECTORY ${WORK}/${name})
  file(COPY ${docs} DESTINATION ${WORK}/${name})
endforeach()

# The scaling of a and b, then the check on its scaling.json: expect_pass 1 or 0.
function(scaling_then_check out expect_pass regex)
  execute_process(COMMAND ${ANALYSIS} scaling --out ${WORK}/${out} --homogeneous ${WORK}/a ${WORK}/b
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE stderr)
  if(NOT rc STREQUAL "0")
    message(FATAL_ERROR "${out}: scaling exited ${rc}: ${stderr}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -DSCALING=${WORK}/${out}/scaling.json
                          -P ${CMAKE_CURRENT_LIST_DIR}/one_analysis.cmake
                  RESULT_VARIABLE rc OUTPUT_VARIABLE check_out ERROR_VARIABLE check_err)
  if(expect_pass AND NOT rc STREQUAL "0")
    message(FATAL_ERROR "${out}: the check failed on one version: ${check_err}")
  elseif(NOT expect_pass AND rc STREQUAL "0")
    message(FATAL_ERROR "${out}: the check passed two versions: ${check_out}")
  endif()
  if(regex AND NOT "${check_err}" MATCHES "${regex}")
    message(FATAL_ERROR "${out}: the failure does not match '${regex}': ${check_err}")
  endif()
  message(STATUS "${out}: check exit ${rc} ${check_out}${check_err}")
endfunction()

file(READ ${WORK}/b/diffusion.json original)
scaling_then_check(one_version 1 "")

set(other 0000000000000000000000000000000000000000)
string(JSON changed SET "${original}" analysis_commit "\"${other}\"")
file(WRITE ${WORK}/b/diffusion.json "${changed}")
scaling_then_check(two_versions 0 "case_analysis_commit: mixed[^\n]*1 by ${other}[^\n]*b/diffusion.json \\(${other}; ")

string(JSON removed REMOVE "${original}" analysis_commit)
file(WRITE ${WORK}/b/diffusion.json "${removed}")
scaling_then_check(no_version 0 "case_analysis_commit: mixed[^\n]*1 by none recorded")
