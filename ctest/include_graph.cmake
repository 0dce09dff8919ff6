# The house rule of ARCHITECTURE.md: no include runs from a lower library to a higher one, and in
# analysis/ no room includes a room above it.
#   cmake -DROOT=<source tree> -P include_graph.cmake
# prints each library's and room's arrows (the folders of the package's headers it includes) and
# fails, naming the file and the line, on an include the table below does not allow.
cmake_minimum_required(VERSION 3.25)
if(NOT ROOT)
  message(FATAL_ERROR "include_graph.cmake: ROOT (the source tree) is required")
endif()

# <source folders> : <header folders they may include>. Private headers ("x.hpp", beside the
# sources) are the folder's own. Tests and programs (apps/, */tests/) sit above every library.
set(rules
  "trajectory/src trajectory/include:granular_trajectory"
  "sim/src sim/include:granular_trajectory granular_sim"
  "lammps/src lammps/include:granular_trajectory granular_sim granular_lammps"
  "analysis/src analysis/include:granular_trajectory granular_analysis")
# The analysis's rooms, lowest first: core <- concave <- homogeneous (the layer control reuses the
# concave layer code); core <- claims <- tier.
set(rooms
  "core:core"
  "concave:core concave"
  "homogeneous:core concave homogeneous"
  "claims:core claims"
  "tier:core claims tier")

set(violations "")
function(check_folders folders allowed what)
  set(found "")
  foreach(folder IN LISTS folders)
    file(GLOB_RECURSE sources ${ROOT}/${folder}/*.cpp ${ROOT}/${folder}/*.hpp)
    foreach(source IN LISTS sources)
      file(STRINGS ${source} lines REGEX "^#include \"granular")
      foreach(line IN LISTS lines)
        string(REGEX MATCH "^#include \"(granular[a-z_]*)/([a-z_]+/)?" _ "${line}")
        set(target ${CMAKE_MATCH_1})
        if(what STREQUAL "room")
          if(NOT target STREQUAL "granular_analysis" OR CMAKE_MATCH_2 STREQUAL "")
            continue()
          endif()
          string(REPLACE "/" "" target "${CMAKE_MATCH_2}")
        endif()
        list(APPEND found ${target})
        if(NOT target IN_LIST allowed)
          file(RELATIVE_PATH rel ${ROOT} ${source})
          set(violations "${violations}\n  ${rel}: ${line} (may include: ${allowed})" PARENT_SCOPE)
        endif()
      endforeach()
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES found)
  list(JOIN found ", " shown)
  list(JOIN folders " " where)
  message("${where} -> ${shown}")
endfunction()

foreach(rule IN LISTS rules)
  string(REPLACE ":" ";" parts "${rule}")
  list(GET parts 0 folders)
  list(GET parts 1 allowed)
  separate_arguments(folders)
  separate_arguments(allowed)
  check_folders("${folders}" "${allowed}" library)
endforeach()
foreach(rule IN LISTS rooms)
  string(REPLACE ":" ";" parts "${rule}")
  list(GET parts 0 room)
  list(GET parts 1 allowed)
  separate_arguments(allowed)
  set(folders analysis/src/${room})
  if(EXISTS ${ROOT}/analysis/include/granular_analysis/${room})
    list(APPEND folders analysis/include/granular_analysis/${room})
  endif()
  check_folders("${folders}" "${allowed}" room)
endforeach()

if(violations)
  message(FATAL_ERROR "includes that run up the house:${violations}")
endif()
message("include graph: no arrow runs up")
