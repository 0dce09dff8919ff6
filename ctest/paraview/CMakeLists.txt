# The optional ParaView test (label paraview): ParaView's GUI opens the particle snapshots
# (snapshots.pvd) and layer profiles (profiles.vtp) of one concave run of the figure chain with
# the state file a reader gets (run_view.pvsm.in, paper/paraview/README.md), renders them under
# Xvfb, saves a screenshot and quits; granular-paraview check then requires the picture to show
# the particles with both ends of the v_x colour map. The GUI is used because it needs no Python:
# Debian 12's python3-paraview (pvpython, pvbatch) conflicts with python3-vtk9, which the build's
# libvtk9-dev pulls in, while the package paraview alone installs beside it
# (scripts/install-deps --paraview).
#
#   paraview.view        the run's view: must pass the check
#   paraview.empty_view  the same view with every representation hidden: the check must reject it
#
# Both require the figure chain's profiles step of the run (no extra simulation), and are
# reported as skipped, with the reason, without ParaView or xvfb-run, or with the runs restored
# from an archive (no particle snapshots there).

find_program(GRANULAR_PARAVIEW_EXECUTABLE paraview DOC "ParaView GUI for the test of label paraview")
find_program(GRANULAR_XVFB_RUN xvfb-run DOC "xvfb-run (package xvfb) for the test of label paraview")
set(GRANULAR_PARAVIEW_CASE concave_phi550_g1e-06 CACHE STRING
    "concave case of the figure chain (runs/figdata/<case>) that the ParaView test opens")

granular_chain(paraview LABELS paraview)
granular_chain_dir(paraview_dir paraview)
granular_chain_dir(paraview_run figdata ${GRANULAR_PARAVIEW_CASE})

set(paraview_skip "")
set(paraview_install "install ParaView and Xvfb with scripts/install-deps --paraview, then re-run cmake")
if(GRANULAR_FROM_ARCHIVE)
  set(paraview_skip "the runs are restored from ${GRANULAR_FROM_ARCHIVE}, which keeps no particle snapshots")
elseif(NOT GRANULAR_PARAVIEW_EXECUTABLE)
  set(paraview_skip "ParaView (paraview) not found: ${paraview_install}")
elseif(NOT EXISTS "${GRANULAR_PARAVIEW_EXECUTABLE}")
  set(paraview_skip "GRANULAR_PARAVIEW_EXECUTABLE=${GRANULAR_PARAVIEW_EXECUTABLE} does not exist: ${paraview_install}")
elseif(NOT GRANULAR_XVFB_RUN)
  set(paraview_skip "xvfb-run (package xvfb) not found: ${paraview_install}")
elseif(NOT EXISTS "${GRANULAR_XVFB_RUN}")
  set(paraview_skip "GRANULAR_XVFB_RUN=${GRANULAR_XVFB_RUN} does not exist: ${paraview_install}")
endif()

if(paraview_skip)
  message(STATUS "ParaView test (ctest -L paraview) skipped: ${paraview_skip}")
  foreach(step IN ITEMS view empty_view)
    granular_add_skip(paraview ${step} "paraview test skipped: ${paraview_skip}")
  endforeach()
else()
  # The state-file writer and the screenshot check; built only where ParaView is, to be used.
  find_package(VTK 9 REQUIRED COMPONENTS IOImage)
  add_executable(granular-paraview src/granular_paraview.cpp)
  target_link_libraries(granular-paraview PRIVATE
    granular_input_error CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus
    VTK::IOImage VTK::CommonDataModel VTK::CommonCore)
  target_compile_definitions(granular-paraview PRIVATE
    GRANULAR_PARAVIEW_TEMPLATE="${CMAKE_CURRENT_SOURCE_DIR}/run_view.pvsm.in")
  foreach(step IN ITEMS view empty_view)
    set(step_args -DNAME=${step})
    if(step STREQUAL "empty_view")
      list(APPEND step_args -DHIDE_DATA=ON -DEXPECT=reject)
    endif()
    # RESOURCE_LOCK: xvfb-run -a picks a free display number, but two starting at the same moment
    # can pick the same one.
    granular_add_step(CHAIN paraview STEP ${step} OUTPUT_DIR ${paraview_dir} TIMEOUT 300
                      RESOURCE_LOCK xvfb SKIP_REGULAR_EXPRESSION "paraview test skipped: "
      COMMAND ${CMAKE_COMMAND} -DPARAVIEW=${GRANULAR_PARAVIEW_EXECUTABLE} -DXVFB_RUN=${GRANULAR_XVFB_RUN}
              -DTOOL=$<TARGET_FILE:granular-paraview> -DRUN_DIR=${paraview_run} ${step_args}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/screenshot.cmake)
    set_tests_properties(paraview.${step} PROPERTIES FIXTURES_REQUIRED figdata.${GRANULAR_PARAVIEW_CASE}.profiles)
  endforeach()
endif()
