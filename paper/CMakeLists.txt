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
# One tally: the document's count of verdicts equals its claims' (one per claim), and the README's
# those of the claims it reports (ctest/tally.cmake); each with its twin that raises one count and
# must fail.
foreach(mutate 0 1)
  set(suffix "")
  set(tally_labels check)
  if(mutate)
    set(suffix ".mutation")
    list(APPEND tally_labels mutation)
  endif()
  granular_add_step(CHAIN paper STEP tally${suffix} OUTPUT_DIR ${paper_out} REQUIRES build TIMEOUT 60
                    LABELS ${tally_labels}
    COMMAND ${CMAKE_COMMAND} -DCLAIMS=${fig_scaling_dir}/claims.json -DDOC=${paper_out}/reproduction.md
            "-DLABEL=This tier:" -DMUTATE=${mutate} -P ${PROJECT_SOURCE_DIR}/ctest/tally.cmake)
  if(mutate)
    set_tests_properties(paper.tally.mutation PROPERTIES WILL_FAIL TRUE)
  endif()
  set(answer_claims ${PROJECT_SOURCE_DIR}/data-resolved/figdata/scaling/claims.json)
  if(EXISTS ${answer_claims})
    add_test(NAME readme.tally.resolved${suffix}
             COMMAND ${CMAKE_COMMAND} -DCLAIMS=${answer_claims} -DDOC=${PROJECT_SOURCE_DIR}/README.md
                     "-DLABEL=Resolved tier:" -DMUTATE=${mutate} -P ${PROJECT_SOURCE_DIR}/ctest/tally.cmake)
    set_tests_properties(readme.tally.resolved${suffix} PROPERTIES LABELS "quick;${tally_labels}" WILL_FAIL ${mutate})
  endif()
  if(GRANULAR_TIER STREQUAL "small")
    granular_add_step(CHAIN paper STEP readme.tally.small${suffix} OUTPUT_DIR ${paper_out} REQUIRES build TIMEOUT 60
                      LABELS ${tally_labels}
      COMMAND ${CMAKE_COMMAND} -DCLAIMS=${fig_scaling_dir}/claims.json -DDOC=${PROJECT_SOURCE_DIR}/README.md
              "-DLABEL=Small tier:" -DMUTATE=${mutate} -P ${PROJECT_SOURCE_DIR}/ctest/tally.cmake)
    if(mutate)
      set_tests_properties(paper.readme.tally.small.mutation PROPERTIES WILL_FAIL TRUE)
    endif()
  endif()
endforeach()
# `make paper` (top-level Makefile): ctest --test-dir $(BUILD) -j $(JOBS) -R '^paper\.build$$'
add_custom_target(paper
  COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${CMAKE_BINARY_DIR} -R "^paper[.]build$" --output-on-failure
  USES_TERMINAL)
# The document in a real browser (label browser): ctest/browser/CMakeLists.txt.
add_subdirectory(${PROJECT_SOURCE_DIR}/ctest/browser ${CMAKE_BINARY_DIR}/browser-build)
