# Helpers to declare chains of CTest tests (simulation -> analysis -> check) joined by fixtures.
#
# A chain is a named group of steps. Each step is one CTest test named <chain>.<step>; it is the
# FIXTURES_SETUP of a fixture of the same name, and lists the steps it needs with REQUIRES, so
# that `ctest -R <chain>.compare` runs the whole chain in order, and a failed step marks the steps
# after it as not run instead of running them on missing data.
#
#   granular_chain_dir(<var> <chain> [<sub>...])
#       sets <var> to ${CMAKE_BINARY_DIR}/runs/<chain>[/<sub>...], the output folder of a chain.
#
#   granular_add_step(CHAIN <chain> STEP <step>
#                     COMMAND <cmd> [<arg>...]
#                     [REQUIRES <step>...]          steps of the same chain that must run first
#                     [OUTPUT_DIR <dir>]             created before the command runs; its cwd
#                     [LOG <file>]                   printed (last lines) if the command fails
#                     [LABELS <label>...]            added to the chain's labels
#                     [TIMEOUT <s>]                  default 1800
#                     [PROCESSORS <n>]               default 1
#                     [RESOURCE_LOCK <name>...]      besides folder:<OUTPUT_DIR>, which a step of
#                                                    granular-sim or granular-analysis takes unless
#                                                    READS_ONLY (the programs hold the folder they
#                                                    write into: one at a time)
#                     [READS_ONLY]                   the step writes nothing into OUTPUT_DIR
#                     [COST <n>]                     CTest starts the costliest ready tests first
#                     [WILL_FAIL] [PASS_REGULAR_EXPRESSION <re>] [FAIL_REGULAR_EXPRESSION <re>]
#                     [SKIP_REGULAR_EXPRESSION <re>])
#       The command runs through ctest/run_step.cmake: the output folder is created, the command
#       runs in it, and a non-zero exit fails the test with the tail of LOG. Arguments are CMake
#       list elements: none may contain a ';' (write a script for shell one-liners).
#
#   granular_add_check(CHAIN <chain> STEP <step> MODE values|compare JSON <a.json> [<b.json>]
#                      TOLERANCES <file.toml>
#                      [REQUIRES <step>...] [LABELS <label>...] [OUTPUT_DIR <dir>] [TIMEOUT <s>]
#                      [LAUNCHER <cmd> <arg>...] [MUTATION_SKIP_REGULAR_EXPRESSION <re>])
#       registers two steps of granular-check (ctest/src/check.cpp), both requiring REQUIRES:
#         <chain>.<step>           `granular-check <mode> <json>... --tolerances <file>`
#         <chain>.<step>.mutation  the same command with --mutate, WILL_FAIL, label `mutation`:
#                                  passes when the checker exits 1, i.e. when the check passes,
#                                  rejects every mutation of every measured value, and each of
#                                  its bounds rejects at least one.
#       MODE values takes one JSON file, MODE compare two (A, B). TIMEOUT defaults to 60.
#       LAUNCHER prefixes both commands (a script that runs the check only when it applies, e.g.
#       figures/allow_split.cmake); a mutation step whose output matches
#       MUTATION_SKIP_REGULAR_EXPRESSION (the launcher's message that the check did not run) is
#       reported as skipped instead of failing for want of a rejected mutation.
#
#   granular_chain(<chain> LABELS <label>...)
#       sets the labels every later step of <chain> gets (e.g. "validation", "figure", "slow").
#
#   granular_add_skip(<chain> <step> <message> [LABELS <label>...])
#       registers <chain>.<step> that prints <message> and is reported as skipped
#       (SKIP_RETURN_CODE), for chains whose prerequisites (e.g. lmp) are missing.

include_guard(GLOBAL)

# Cache entries, so that every directory that uses the helpers sees them (the include guard
# makes later includes no-ops).
set(GRANULAR_RUN_STEP_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/run_step.cmake CACHE INTERNAL "")
set(GRANULAR_SKIP_RETURN_CODE 77 CACHE INTERNAL "")

function(granular_chain_dir var chain)
  set(dir ${CMAKE_BINARY_DIR}/runs/${chain})
  foreach(sub IN LISTS ARGN)
    string(APPEND dir /${sub})
  endforeach()
  set(${var} ${dir} PARENT_SCOPE)
endfunction()

function(granular_chain chain)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LABELS")
  set_property(GLOBAL PROPERTY GRANULAR_CHAIN_LABELS_${chain} "${arg_LABELS}")
endfunction()

function(granular_add_step)
  cmake_parse_arguments(PARSE_ARGV 0 arg "WILL_FAIL;READS_ONLY"
                        "CHAIN;STEP;OUTPUT_DIR;LOG;TIMEOUT;PROCESSORS;COST;PASS_REGULAR_EXPRESSION;FAIL_REGULAR_EXPRESSION;SKIP_REGULAR_EXPRESSION"
                        "COMMAND;REQUIRES;LABELS;RESOURCE_LOCK")
  if("${arg_CHAIN}" STREQUAL "" OR "${arg_STEP}" STREQUAL "" OR "${arg_COMMAND}" STREQUAL "")
    message(FATAL_ERROR "granular_add_step: CHAIN, STEP and COMMAND are required")
  endif()
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "granular_add_step(${arg_CHAIN}.${arg_STEP}): unknown arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
  set(name ${arg_CHAIN}.${arg_STEP})
  if(NOT arg_OUTPUT_DIR)
    granular_chain_dir(arg_OUTPUT_DIR ${arg_CHAIN})
  endif()
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 1800)
  endif()
  if(NOT arg_PROCESSORS)
    set(arg_PROCESSORS 1)
  endif()
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -DGRANULAR_STEP=${name} -DOUTPUT_DIR=${arg_OUTPUT_DIR}
                   -DLOG=${arg_LOG} -P ${GRANULAR_RUN_STEP_SCRIPT} -- ${arg_COMMAND})
  get_property(chain_labels GLOBAL PROPERTY GRANULAR_CHAIN_LABELS_${arg_CHAIN})
  set(labels ${chain_labels} ${arg_LABELS})
  set(required)
  foreach(step IN LISTS arg_REQUIRES)
    list(APPEND required ${arg_CHAIN}.${step})
  endforeach()
  set_tests_properties(${name} PROPERTIES
    FIXTURES_SETUP ${name}
    TIMEOUT ${arg_TIMEOUT}
    PROCESSORS ${arg_PROCESSORS})
  if(labels)
    set_tests_properties(${name} PROPERTIES LABELS "${labels}")
  endif()
  if(required)
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED "${required}")
  endif()
  # One process per folder (granular-sim and granular-analysis hold a lock on the folder they
  # write into and refuse a second process): their steps that write into the same folder, and are
  # not ordered by their fixtures, take turns instead of refusing each other. The checks only read.
  string(REGEX MATCH "granular-(sim|analysis)" runs_a_program "${arg_COMMAND}")
  if(runs_a_program AND NOT arg_READS_ONLY)
    list(APPEND arg_RESOURCE_LOCK "folder:${arg_OUTPUT_DIR}")
  endif()
  if(arg_RESOURCE_LOCK)
    set_tests_properties(${name} PROPERTIES RESOURCE_LOCK "${arg_RESOURCE_LOCK}")
  endif()
  # CTest starts the costliest ready tests first.
  if(arg_COST)
    set_tests_properties(${name} PROPERTIES COST ${arg_COST})
  endif()
  if(arg_WILL_FAIL)
    set_tests_properties(${name} PROPERTIES WILL_FAIL TRUE)
  endif()
  foreach(kind IN ITEMS PASS FAIL SKIP)
    if(arg_${kind}_REGULAR_EXPRESSION)
      set_tests_properties(${name} PROPERTIES ${kind}_REGULAR_EXPRESSION "${arg_${kind}_REGULAR_EXPRESSION}")
    endif()
  endforeach()
endfunction()

function(granular_add_check)
  cmake_parse_arguments(PARSE_ARGV 0 arg ""
                        "CHAIN;STEP;MODE;TOLERANCES;OUTPUT_DIR;TIMEOUT;MUTATION_SKIP_REGULAR_EXPRESSION"
                        "JSON;REQUIRES;LABELS;LAUNCHER")
  if("${arg_CHAIN}" STREQUAL "" OR "${arg_STEP}" STREQUAL "" OR "${arg_TOLERANCES}" STREQUAL "")
    message(FATAL_ERROR "granular_add_check: CHAIN, STEP, MODE, JSON and TOLERANCES are required")
  endif()
  set(name ${arg_CHAIN}.${arg_STEP})
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "granular_add_check(${name}): unknown arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
  list(LENGTH arg_JSON n_json)
  if(arg_MODE STREQUAL "values")
    set(want_json 1)
  elseif(arg_MODE STREQUAL "compare")
    set(want_json 2)
  else()
    message(FATAL_ERROR "granular_add_check(${name}): MODE must be values or compare (is '${arg_MODE}')")
  endif()
  if(NOT n_json EQUAL want_json)
    message(FATAL_ERROR "granular_add_check(${name}): MODE ${arg_MODE} takes ${want_json} JSON file(s), got ${n_json}")
  endif()
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 60)
  endif()
  set(common TIMEOUT ${arg_TIMEOUT})
  if(arg_OUTPUT_DIR)
    list(APPEND common OUTPUT_DIR ${arg_OUTPUT_DIR})
  endif()
  if(arg_REQUIRES)
    list(APPEND common REQUIRES ${arg_REQUIRES})
  endif()
  set(command ${arg_LAUNCHER} $<TARGET_FILE:granular-check> ${arg_MODE} ${arg_JSON}
              --tolerances ${arg_TOLERANCES})
  granular_add_step(CHAIN ${arg_CHAIN} STEP ${arg_STEP} ${common} LABELS ${arg_LABELS} READS_ONLY
                    COMMAND ${command})
  granular_add_step(CHAIN ${arg_CHAIN} STEP ${arg_STEP}.mutation ${common}
                    LABELS ${arg_LABELS} mutation WILL_FAIL READS_ONLY
                    COMMAND ${command} --mutate)
  if(arg_MUTATION_SKIP_REGULAR_EXPRESSION)
    set_tests_properties(${name}.mutation PROPERTIES
      SKIP_REGULAR_EXPRESSION "${arg_MUTATION_SKIP_REGULAR_EXPRESSION}")
  endif()
endfunction()

function(granular_add_skip chain step message)
  cmake_parse_arguments(PARSE_ARGV 3 arg "" "" "LABELS")
  set(name ${chain}.${step})
  # cmake -P cannot choose its exit code before CMake 3.29: use the shell.
  add_test(NAME ${name}
           COMMAND sh -c "printf '%s\\n' \"$1\"; exit ${GRANULAR_SKIP_RETURN_CODE}" sh "${message}")
  get_property(chain_labels GLOBAL PROPERTY GRANULAR_CHAIN_LABELS_${chain})
  set(labels ${chain_labels} ${arg_LABELS})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE ${GRANULAR_SKIP_RETURN_CODE})
  if(labels)
    set_tests_properties(${name} PROPERTIES LABELS "${labels}")
  endif()
endfunction()
