# The literate reproduction document: build/paper/reproduction.md (and .html with pandoc, .pdf
# with pandoc and LaTeX), filled from scaling.json by build_paper.cmake after every figure.
find_program(PANDOC_EXECUTABLE pandoc)
granular_chain(paper LABELS figure)
set(paper_out ${CMAKE_BINARY_DIR}/paper)
granular_add_step(CHAIN paper STEP build OUTPUT_DIR ${paper_out} TIMEOUT 300
  COMMAND ${CMAKE_COMMAND} -DSCALING=${fig_scaling_dir}/scaling.json
          -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/reproduction.md.in
          -DRUNS=${CMAKE_BINARY_DIR}/runs -DOUT=${paper_out} -DTIER=${GRANULAR_TIER}
          -DSPEED=${CMAKE_BINARY_DIR}/runs/speed_vs_error/speed_vs_error.json
          -DPANDOC=${PANDOC_EXECUTABLE}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_paper.cmake)
set_property(TEST paper.build APPEND PROPERTY FIXTURES_REQUIRED
             figdata.scaling figdata.hs_phi550.layer_control fig1.plot fig2.plot fig3.plot fig4.plot figS.plot
             speed_vs_error.summary speed_vs_error.plot)
if(TEST figB.plot)
  set_property(TEST paper.build APPEND PROPERTY FIXTURES_REQUIRED figB.plot)
endif()
# `make paper` (top-level Makefile): ctest --test-dir $(BUILD) -j $(JOBS) -R '^paper\.build$$'
add_custom_target(paper
  COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${CMAKE_BINARY_DIR} -R "^paper[.]build$" --output-on-failure
  USES_TERMINAL)
