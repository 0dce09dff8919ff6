# The check that a tier's claims come from one analysis (figdata.one_analysis):
#   cmake -DSCALING=<scaling.json> -P one_analysis.cmake
# passes when every document of every run the scaling read names one analysis_commit
# (scaling.json case_analysis_commit; paper/methods.md, section 9, "One analysis for a tier"),
# and fails in one line naming the first document that differs, the commits and their counts.
# An archive analysed by several versions (data-resolved/ while it is refreshed) fails here: its
# runs must be analysed again, or run again where no trajectory is kept
# (`make figures TIER=resolved STORE=archive`).
cmake_minimum_required(VERSION 3.25)
if(NOT SCALING OR NOT EXISTS "${SCALING}")
  message(FATAL_ERROR "usage: cmake -DSCALING=<scaling.json> -P one_analysis.cmake")
endif()
file(READ ${SCALING} doc)
string(JSON commit ERROR_VARIABLE err GET "${doc}" case_analysis_commit)
if(err)
  message(FATAL_ERROR "${SCALING}: case_analysis_commit: missing (written by a scaling before it recorded the analyses of its runs)")
endif()
if(NOT commit STREQUAL "mixed")
  message(STATUS "one analysis: every document of the tier's runs names ${commit}")
  return()
endif()
string(JSON documents GET "${doc}" case_analyses documents)
string(JSON n LENGTH "${documents}")
set(parts)
math(EXPR last "${n} - 1")
foreach(i RANGE ${last})
  string(JSON key MEMBER "${documents}" ${i})
  string(JSON count GET "${documents}" "${key}")
  list(APPEND parts "${count} by ${key}")
endforeach()
list(JOIN parts ", " parts)
string(JSON other GET "${doc}" case_analyses first_other)
# The refusal as one unwrapped line, then the failure.
message(NOTICE "${SCALING}: case_analysis_commit: mixed, the runs' documents name more than one analysis (${parts}); first: ${other}")
message(FATAL_ERROR "one analysis: the tier's runs were analysed by more than one version")
