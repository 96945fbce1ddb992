# flock-view (python/flock/view) in headless Chromium (Debian's chromium, driven over the DevTools
# protocol by tests/view/browser.py):
#   view.log   a short recorded bench log: connect, aircraft at their logged positions, play,
#              end, seek, undecodable/unknown counts, a truncated log said so
#   view.live  flock-bench run --realtime --view 0 in a network namespace of the test's own
#   view.fuzz  the fuzz target of the intake (tests/fuzz/fuzz_view.py), bounded
include(${CMAKE_CURRENT_SOURCE_DIR}/../python.cmake)
if(NOT TARGET flock-bench)
  return()
endif()
set(_view_env "FLOCK_BENCH=$<TARGET_FILE:flock-bench>" "FLOCK_VIEW=${PROJECT_BINARY_DIR}/tools/view/flock-view"
    "FLOCK_LCM_PYTHON=${PROJECT_BINARY_DIR}/tools/view" "TABLE=${FLOCK_TEST_TINY_TABLE}")
flock_python_test(view.log ${CMAKE_CURRENT_SOURCE_DIR}/test_view.py ARGS log LABELS "e2e;python"
  ENV ${_view_env} "WORK=${CMAKE_CURRENT_BINARY_DIR}/log")
flock_python_test(view.live ${CMAKE_CURRENT_SOURCE_DIR}/test_view.py ARGS live LABELS "e2e;python"
  ENV ${_view_env} "WORK=${CMAKE_CURRENT_BINARY_DIR}/live")
set_tests_properties(view.log view.live PROPERTIES FIXTURES_REQUIRED tiny_table TIMEOUT 90 SKIP_RETURN_CODE 77)
