# Stores the analysed outputs of one finished case of the resolved tier in the archive, as soon as
# the case ends (`make figures TIER=resolved STORE=archive`):
#   cmake -DFROM=<run folder> -DTO=<archive>/figdata/<case> -DSOURCE=<repository> [-DFILES=<a,b,...>]
#         -P store_case.cmake
# Copies the outputs the figures and the claims are recomputed from (no trajectory): the JSON of
# every analysis, the per-lag MSD tables, the ParaView profiles, timing.txt, the markers of a
# split and of the runs that had to be prepared longer (run_case.json, and the profiles and
# timing of each window that was not stationary, attempt<k>_profiles.json and
# attempt<k>_timing.txt). Paths inside the repository are written relative to it, so that the
# archive means the same on every machine. provenance.json names the commit (at storing), the
# analysis_commit of the case's documents, the date, the
# machine (lscpu model name, family, model) and the wall time of the case's runs.
cmake_minimum_required(VERSION 3.25)
if(NOT FROM OR NOT TO OR NOT SOURCE)
  message(FATAL_ERROR "usage: cmake -DFROM=<run folder> -DTO=<archive case folder> -DSOURCE=<repository> -P store_case.cmake")
endif()
if(NOT EXISTS ${FROM})
  message(FATAL_ERROR "${FROM}: no such run folder")
endif()

# Written into a fresh folder beside the target, which replaces it only once complete.
set(staging ${TO}.storing)
file(REMOVE_RECURSE ${staging})
file(MAKE_DIRECTORY ${staging})

set(text_files diffusion.json profiles.json layer_control.json run_case.json timing.txt lammps_run.json
               layer_control_msd.dat msd_layers.dat msd.dat split_into_blocks)
set(binary_files profiles.vtp)
# -DFILES=a,b,...: these text files instead (the scaling folder).
if(FILES)
  string(REPLACE "," ";" text_files "${FILES}")
  set(binary_files)
endif()
set(copied)
foreach(f IN LISTS text_files)
  if(EXISTS ${FROM}/${f})
    file(READ ${FROM}/${f} text)
    string(REPLACE "${SOURCE}/" "" text "${text}")
    file(WRITE ${staging}/${f} "${text}")
    list(APPEND copied ${f})
  endif()
endforeach()
foreach(f IN LISTS binary_files)
  if(EXISTS ${FROM}/${f})
    file(COPY ${FROM}/${f} DESTINATION ${staging})
    list(APPEND copied ${f})
  endif()
endforeach()

# The windows that were not stationary, and the wall time of every run of the case.
set(wall 0)
file(GLOB attempts LIST_DIRECTORIES true ${FROM}/attempt*)
set(timing_files ${FROM}/timing.txt)
foreach(dir IN LISTS attempts)
  get_filename_component(name ${dir} NAME)
  foreach(f profiles.json timing.txt)
    if(EXISTS ${dir}/${f})
      file(READ ${dir}/${f} text)
      string(REPLACE "${SOURCE}/" "" text "${text}")
      file(WRITE ${staging}/${name}_${f} "${text}")
      list(APPEND copied ${name}_${f})
    endif()
  endforeach()
  list(APPEND timing_files ${dir}/timing.txt)
endforeach()
# CMake's math is integer-only: the wall times (wall_s=<seconds>.<fraction>) are summed in ms.
foreach(t IN LISTS timing_files)
  if(NOT EXISTS ${t})
    continue()
  endif()
  file(STRINGS ${t} lines REGEX "wall_s=")
  foreach(line IN LISTS lines)
    if(line MATCHES "wall_s=([0-9]+)\\.?([0-9]*)")
      set(whole ${CMAKE_MATCH_1})
      set(frac "${CMAKE_MATCH_2}000")
      string(SUBSTRING "${frac}" 0 3 frac)
      math(EXPR wall "${wall} + ${whole} * 1000 + 1${frac} - 1000")
    endif()
  endforeach()
endforeach()
math(EXPR wall_s "${wall} / 1000")
math(EXPR wall_ms "1000 + ${wall} % 1000")
string(SUBSTRING "${wall_ms}" 1 3 wall_ms)

execute_process(COMMAND git -C ${SOURCE} rev-parse HEAD OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
# The archive itself (data-resolved/, which the cases stored before this one change) is not code.
execute_process(COMMAND git -C ${SOURCE} status --porcelain --untracked-files=no -- . ":(exclude)data-resolved"
                OUTPUT_VARIABLE dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(dirty)
  set(commit "${commit} (with uncommitted changes)")
endif()
execute_process(COMMAND lscpu OUTPUT_VARIABLE lscpu ERROR_QUIET)
set(model "unknown")
set(family "?")
set(cpu_model "?")
string(REGEX MATCH "Model name:[ \t]*([^\n]*)" m "${lscpu}")
if(m)
  set(model "${CMAKE_MATCH_1}")
endif()
string(REGEX MATCH "CPU family:[ \t]*([^\n]*)" m "${lscpu}")
if(m)
  set(family "${CMAKE_MATCH_1}")
endif()
string(REGEX MATCH "\nModel:[ \t]*([^\n]*)" m "${lscpu}")
if(m)
  set(cpu_model "${CMAKE_MATCH_1}")
endif()
cmake_host_system_information(RESULT cores QUERY NUMBER_OF_LOGICAL_CORES)
# The analysis that wrote the case's documents (their analysis_commit), "none recorded" before
# the documents carried it.
set(analysis_commit "none recorded")
foreach(f diffusion.json profiles.json layer_control.json)
  if(EXISTS ${staging}/${f})
    file(READ ${staging}/${f} text)
    string(JSON found ERROR_VARIABLE err GET "${text}" analysis_commit)
    if(NOT err)
      set(analysis_commit "${found}")
      break()
    endif()
  endif()
endforeach()
string(TIMESTAMP now "%Y-%m-%dT%H:%M:%SZ" UTC)
get_filename_component(case ${TO} NAME)
list(JOIN copied "\", \"" copied_json)
file(WRITE ${staging}/provenance.json
"{
  \"case\": \"${case}\",
  \"commit\": \"${commit}\",
  \"analysis_commit\": \"${analysis_commit}\",
  \"stored\": \"${now}\",
  \"machine\": \"${model}, cpu family ${family}, model ${cpu_model}, ${cores} cores\",
  \"run_wall_s\": ${wall_s}.${wall_ms},
  \"run_wall_note\": \"sum of the wall_s of every phase in the case's timing files (failed windows included), one core each\",
  \"files\": [\"${copied_json}\"]
}
")
file(REMOVE_RECURSE ${TO})
file(RENAME ${staging} ${TO})
message(STATUS "stored ${case}: ${copied}")
