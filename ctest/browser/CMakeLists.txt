# The reproduction document in a real browser (label browser): headless Chromium opens
# paper.build's reproduction.html and reproduction.pdf (check_page.cmake says what is checked).
#   browser.page                        the page's own checks, from the browser's view of it
#   browser.page.broken_image           a copy with a figure's data replaced by a missing file:
#                                       the check must fail, naming the image
#   browser.page.missing_claim_row      a copy without the first claim's row: must fail, naming it
#   browser.render                      the first screen and the PDF's first page not blank, the
#                                       PDF's page count
#   browser.blank_screen                granular-image-check must call a blank screenshot blank
# Reported as skipped, with the reason, where Chromium or pdfinfo/pdftoppm (poppler-utils) is
# missing (scripts/install-deps installs them).

find_program(GRANULAR_PDFINFO pdfinfo DOC "pdfinfo (poppler-utils) for the browser tests")
find_program(GRANULAR_PDFTOPPM pdftoppm DOC "pdftoppm (poppler-utils) for the browser tests")
find_package(VTK 9 REQUIRED COMPONENTS IOImage)
add_executable(granular-image-check src/image_check.cpp)
target_link_libraries(granular-image-check PRIVATE CLI11::CLI11 fmt::fmt VTK::IOImage VTK::CommonDataModel
                                                   VTK::CommonCore)

granular_chain(browser LABELS browser)
granular_chain_dir(browser_dir browser)
set(browser_skip "")
if(NOT GRANULAR_CHROMIUM)
  set(browser_skip "Chromium not found: install it with scripts/install-deps, then re-run cmake")
elseif(NOT GRANULAR_PDFINFO OR NOT GRANULAR_PDFTOPPM)
  set(browser_skip "pdfinfo/pdftoppm (poppler-utils) not found: install them with scripts/install-deps, then re-run cmake")
endif()
set(browser_steps page page.broken_image page.missing_claim_row render blank_screen)
if(browser_skip)
  message(STATUS "browser tests (ctest -L browser) skipped: ${browser_skip}")
  foreach(step IN LISTS browser_steps)
    granular_add_skip(browser ${step} "browser test skipped: ${browser_skip}")
  endforeach()
  return()
endif()
set(check ${CMAKE_COMMAND} -DCHROMIUM=${GRANULAR_CHROMIUM} -DPAPER=${CMAKE_BINARY_DIR}/paper
    -DRUNS=${CMAKE_BINARY_DIR}/runs -DIMAGE_CHECK=$<TARGET_FILE:granular-image-check>
    -DPDFINFO=${GRANULAR_PDFINFO} -DPDFTOPPM=${GRANULAR_PDFTOPPM})
foreach(step IN ITEMS page page.broken_image page.missing_claim_row render)
  set(args -DMODE=page)
  if(step STREQUAL "render")
    set(args -DMODE=render)
  elseif(step MATCHES "^page[.](.+)$")
    set(args -DMODE=page -DMUTATE=${CMAKE_MATCH_1})
  endif()
  granular_add_step(CHAIN browser STEP ${step} OUTPUT_DIR ${browser_dir}/${step} TIMEOUT 300
                    SKIP_REGULAR_EXPRESSION "browser test skipped: "
    COMMAND ${check} ${args} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_page.cmake)
  set_tests_properties(browser.${step} PROPERTIES FIXTURES_REQUIRED paper.build)
endforeach()
# The image check's twin: an empty page's screenshot must be called blank.
granular_add_step(CHAIN browser STEP blank_screen OUTPUT_DIR ${browser_dir}/blank_screen TIMEOUT 120
  COMMAND ${CMAKE_COMMAND} -DCHROMIUM=${GRANULAR_CHROMIUM} -DIMAGE_CHECK=$<TARGET_FILE:granular-image-check>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/blank_screen.cmake)
