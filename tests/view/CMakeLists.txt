# flock-view (python/flock/view) in headless Chromium (Debian's chromium, driven over the DevTools
# protocol by tests/view/browser.py):
#   view.log   a short recorded bench log: connect, aircraft at their logged positions, play,
#              end, seek, undecodable/unknown counts, a truncated log said so
#   view.live  flock-bench run --realtime --view 0 in a network namespace of the test's own;
#              flock-bench finds the build tree's python/flock-view itself (no FLOCK_VIEW)
#   view.burst 20 aircraft x 300 states at once on live LCM: responsive, coalesced, last state shown
#   view.server the server without a browser: a slow page skips frames and then gets the whole
#              state, deltas add up; the log player's clock, seek and end; the exit codes of refusals
#   view.fuzz  the fuzz target of the intake (tests/fuzz/fuzz_view.py), bounded
include(${CMAKE_CURRENT_SOURCE_DIR}/../python.cmake)
if(NOT TARGET flock-bench)
  return()
endif()
# flock_python_test gives every test PYTHONPATH=${FLOCK_PYTHONPATH} (the package and the build's
# generated modules); FLOCK_VIEW is the build's wrapper.
set(_view_env "FLOCK_BENCH=$<TARGET_FILE:flock-bench>" "FLOCK_VIEW=${FLOCK_PYTHON_BUILD_DIR}/flock-view"
    "TABLE=${FLOCK_TEST_TINY_TABLE}")
flock_python_test(view.log ${CMAKE_CURRENT_SOURCE_DIR}/test_view.py ARGS log LABELS "e2e;python"
  ENV ${_view_env} "WORK=${CMAKE_CURRENT_BINARY_DIR}/log")
flock_python_test(view.live ${CMAKE_CURRENT_SOURCE_DIR}/test_view.py ARGS live LABELS "e2e;python"
  ENV ${_view_env} "WORK=${CMAKE_CURRENT_BINARY_DIR}/live")
flock_python_test(view.server ${CMAKE_CURRENT_SOURCE_DIR}/test_server.py LABELS "unit;python")
flock_python_test(view.burst ${CMAKE_CURRENT_SOURCE_DIR}/test_view.py ARGS burst LABELS "e2e;python"
  ENV ${_view_env} "WORK=${CMAKE_CURRENT_BINARY_DIR}/burst")
set_tests_properties(view.log view.live view.burst PROPERTIES FIXTURES_REQUIRED tiny_table TIMEOUT 90 SKIP_RETURN_CODE 77)
# The fuzz target of the intake, bounded (8 s, fixed seed, from a copy of its seed corpus);
# scripts/fuzz.sh runs it longer.
set(_corpus ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus)
file(MAKE_DIRECTORY ${_corpus})
file(GLOB _seeds ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/fuzz_view/*)
file(COPY ${_seeds} DESTINATION ${_corpus})
flock_python_test(view.fuzz ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_view.py LABELS "unit;python;slow"
  ARGS -max_total_time=8 -seed=1 -timeout=5 -rss_limit_mb=2048 -max_len=65536
       -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/fuzz- ${_corpus})
