# Fig. 1: the two flow configurations, particles coloured by v_x (see README.md); the VTK
# snapshots of the same runs are listed for ParaView by the `vtk` step.
fig_plot(fig1)
# An archive keeps the profiles, not the particle snapshots.
if(fig_archive_mode)
  set(fig1_vtk ${fig1_concave}/profiles.vtp)
else()
  set(fig1_vtk ${fig1_concave}/snapshots.pvd|${fig1_concave}/profiles.vtp)
endif()
granular_add_step(CHAIN fig1 STEP vtk TIMEOUT 60
  COMMAND ${CMAKE_COMMAND} -DFILES=${fig1_vtk} -P ${CMAKE_CURRENT_SOURCE_DIR}/list_vtk.cmake)
fig_requires_scaling(fig1.vtk)
