# The literate reproduction document: build/paper/reproduction.md, .html (pandoc) and .pdf
# (Chromium), filled from scaling.json by build_paper.cmake after every figure.
find_program(PANDOC_EXECUTABLE pandoc)
find_program(GRANULAR_CHROMIUM NAMES chromium chromium-browser DOC "Chromium: the PDF of the document, the browser tests")
granular_chain(paper LABELS figure)
set(paper_out ${CMAKE_BINARY_DIR}/paper)
granular_add_step(CHAIN paper STEP build OUTPUT_DIR ${paper_out} TIMEOUT 300
  COMMAND ${CMAKE_COMMAND} -DSCALING=${fig_scaling_dir}/scaling.json
          -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/reproduction.md.in
          -DRUNS=${CMAKE_BINARY_DIR}/runs -DOUT=${paper_out} -DTIER=${GRANULAR_TIER}
          -DSPEED=${CMAKE_BINARY_DIR}/runs/speed_vs_error/speed_vs_error.json
          -DPANDOC=${PANDOC_EXECUTABLE} -DCHROMIUM=${GRANULAR_CHROMIUM} -DSOURCE=${PROJECT_SOURCE_DIR}
          -DVERSION=${PROJECT_VERSION} -DFROM=${GRANULAR_FROM_ARCHIVE}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_paper.cmake)
set_property(TEST paper.build APPEND PROPERTY FIXTURES_REQUIRED
             figdata.scaling figdata.hs_phi550.layer_control fig1.plot fig2.plot fig3.plot fig4.plot figS.plot figE.plot
             speed_vs_error.summary speed_vs_error.plot)
if(TEST figB.plot)
  set_property(TEST paper.build APPEND PROPERTY FIXTURES_REQUIRED figB.plot)
endif()
if(TEST figD.plot)
  set_property(TEST paper.build APPEND PROPERTY FIXTURES_REQUIRED figD.plot)
endif()
# `make paper` (top-level Makefile): ctest --test-dir $(BUILD) -j $(JOBS) -R '^paper\.build$$'
add_custom_target(paper
  COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${CMAKE_BINARY_DIR} -R "^paper[.]build$" --output-on-failure
  USES_TERMINAL)
# The document in a real browser (label browser): ctest/browser/CMakeLists.txt.
add_subdirectory(${PROJECT_SOURCE_DIR}/ctest/browser ${CMAKE_BINARY_DIR}/browser-build)
