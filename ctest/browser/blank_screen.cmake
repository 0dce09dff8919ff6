# The twin of the render check: a screenshot of an empty page must be rejected by
# granular-image-check (exit 1, "blank"); the test passes only then.
#   cmake -DCHROMIUM=<chromium> -DIMAGE_CHECK=<granular-image-check> -P blank_screen.cmake
cmake_minimum_required(VERSION 3.25)
set(work ${CMAKE_CURRENT_BINARY_DIR})
file(WRITE ${work}/empty.html "<!DOCTYPE html><html><head><title>empty</title></head><body></body></html>\n")
file(REMOVE ${work}/empty.png)
execute_process(COMMAND ${CHROMIUM} --headless --no-sandbox --disable-gpu --hide-scrollbars
                        --user-data-dir=${work}/profile --window-size=1280,900 --screenshot=${work}/empty.png
                        file://${work}/empty.html
                OUTPUT_QUIET ERROR_QUIET TIMEOUT 120)
if(NOT EXISTS ${work}/empty.png)
  message(FATAL_ERROR "Chromium wrote no screenshot of the empty page")
endif()
execute_process(COMMAND ${IMAGE_CHECK} ${work}/empty.png RESULT_VARIABLE rc)
if(NOT rc STREQUAL "1")
  message(FATAL_ERROR "granular-image-check did not call the empty page's screenshot blank (exit ${rc})")
endif()
message("granular-image-check calls the empty page blank, as it must")
