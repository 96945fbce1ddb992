# flock-rollid (python/flock/rollid.py): families from synthetic CSV and DataFlash logs, bad inputs, the
# JSBSim Monte Carlo source, and flockgen solving with its output (FLOCKGEN). The fuzz targets
# of its three parsers (tests/fuzz/fuzz_rollid_*.py and fuzz_drift_dataflash.py, atheris) run
# here too, bounded (8 s each, fixed seed, from a copy of their seed corpus); scripts/fuzz.sh
# runs them longer.
include(${CMAKE_CURRENT_SOURCE_DIR}/../python.cmake)
set(rollid_env "")
if(TARGET flockgen)
  set(rollid_env "FLOCKGEN=$<TARGET_FILE:flockgen>")
endif()
flock_python_test(rollid.identify ${CMAKE_CURRENT_SOURCE_DIR}/test_rollid.py LABELS "unit;python" ENV "${rollid_env}")
set_tests_properties(rollid.identify PROPERTIES COST 30)  # tests/CMakeLists.txt, "COST"
# flock-rollid drift --dataflash: real-format logs of a flight with a known drift (about 6 s of CPU).
flock_python_test(rollid.drift_dataflash ${CMAKE_CURRENT_SOURCE_DIR}/test_drift_dataflash.py LABELS "unit;python")
foreach(target rollid_csv rollid_dataflash drift_dataflash)
  string(REGEX REPLACE "^rollid_" "" kind ${target})
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus-${kind})
  file(MAKE_DIRECTORY ${corpus})
  file(GLOB seeds ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/fuzz_${target}/*)
  file(COPY ${seeds} DESTINATION ${corpus})
  flock_python_test(rollid.fuzz_${kind} ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_${target}.py LABELS "unit;python;slow"
    ARGS -max_total_time=8 -seed=1 -timeout=5 -rss_limit_mb=2048 -max_len=65536
         -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/fuzz-${kind}- ${corpus})
endforeach()
