# Lists the VTK files of Fig. 1 for ParaView and fails if one is missing:
#   cmake -DFILES=a.pvd|b.vtp -P list_vtk.cmake
string(REPLACE "|" ";" files "${FILES}")
foreach(file IN LISTS files)
  if(NOT EXISTS "${file}")
    message(FATAL_ERROR "missing ${file}")
  endif()
  message(STATUS "for ParaView: ${file}")
endforeach()
message(STATUS "open them with: paraview ${files}")
