# The scaling refuses runs analysed by different versions of the analysis (their documents'
# analysis_commit; paper/methods.md, section 9), and this is its test:
#   cmake -DANALYSIS=<granular-analysis> -DWORK=<scratch folder> -DRUNS=<run a>,<run b>
#         -P one_analysis_check.cmake
# Copies the documents of two homogeneous runs of the tier (one version), then: the scaling of the
# two passes; with b's analysis_commit changed it must exit 2 naming b's diffusion.json, both
# commits and a's file; with b's analysis_commit removed it must exit 2 naming the key.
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

function(scaling out expect_rc regex)
  execute_process(COMMAND ${ANALYSIS} scaling --out ${WORK}/${out} --homogeneous ${WORK}/a ${WORK}/b
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  if(NOT rc STREQUAL "${expect_rc}")
    message(FATAL_ERROR "${out}: scaling exited ${rc}, expected ${expect_rc}: ${stderr}")
  endif()
  if(regex AND NOT stderr MATCHES "${regex}")
    message(FATAL_ERROR "${out}: the refusal does not match '${regex}': ${stderr}")
  endif()
  message(STATUS "${out}: exit ${rc} ${stderr}")
endfunction()

file(READ ${WORK}/b/diffusion.json original)
string(JSON commit GET "${original}" analysis_commit)
scaling(one_version 0 "")

set(other 0000000000000000000000000000000000000000)
string(JSON changed SET "${original}" analysis_commit "\"${other}\"")
file(WRITE ${WORK}/b/diffusion.json "${changed}")
string(REGEX REPLACE "([][+.*()^$?|\\\\])" "\\\\\\1" commit_re "${commit}")
scaling(two_versions 2 "b/diffusion.json: analysis_commit ${other} differs from ${commit_re} of [^\n]*a/diffusion.json[^\n]*one version[^\n]*\n$")

string(JSON removed REMOVE "${original}" analysis_commit)
file(WRITE ${WORK}/b/diffusion.json "${removed}")
scaling(no_version 2 "b/diffusion.json: analysis_commit: missing")
