# flock-fit-leader (python/flock/fit_leader.py): a known chain recovered from LCM, DataFlash and CSV logs,
# bad logs refused, a flock-bench log fitted, flockgen reading the fragment. The fuzz target of
# its readers (tests/fuzz/fuzz_fit_leader.py, atheris) runs here too, bounded (8 s, fixed seed,
# from a copy of its seed corpus); scripts/fuzz.sh runs it longer.
include(${CMAKE_CURRENT_SOURCE_DIR}/../python.cmake)
set(fit_env "FIT_LEADER=${FLOCK_PYTHON_BUILD_DIR}/flock-fit-leader"
  "PYTHONPATH=${FLOCK_PYTHONPATH}:${PROJECT_SOURCE_DIR}/tests/rollid")  # dflog.py, the DataFlash writer
if(TARGET flockgen)
  list(APPEND fit_env "FLOCKGEN=$<TARGET_FILE:flockgen>")
endif()
if(TARGET flock-bench)
  list(APPEND fit_env "FLOCK_BENCH=$<TARGET_FILE:flock-bench>")
endif()
flock_python_test(fit-leader.fit ${CMAKE_CURRENT_SOURCE_DIR}/test_fit_leader.py LABELS "unit;python" ENV "${fit_env}")
set(corpus ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus)
file(MAKE_DIRECTORY ${corpus})
file(GLOB seeds ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/fuzz_fit_leader/*)
file(COPY ${seeds} DESTINATION ${corpus})
flock_python_test(fit-leader.fuzz ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_fit_leader.py LABELS "unit;python;slow"
  ARGS -max_total_time=8 -seed=1 -timeout=5 -rss_limit_mb=2048 -max_len=65536
       -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/fuzz- ${corpus})
