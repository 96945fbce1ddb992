# The project's Python environment for the Python tests (tests/aircraft, tests/rollid): the venv
# scripts/setup.sh makes at the repository root. FLOCK_PYTHON overrides it. Where it is missing
# the tests are registered as skipped (exit 77) with a message saying so.
include_guard(GLOBAL)
set(FLOCK_PYTHON "${PROJECT_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH "Python of the project's venv (scripts/setup.sh)")
if(NOT EXISTS "${FLOCK_PYTHON}")
  message(STATUS "flock: no Python environment at ${FLOCK_PYTHON}: the JSBSim and flock-rollid tests will be skipped (run scripts/setup.sh)")
endif()
# flock_python_test(NAME script.py [LABELS labels] [ENV var=value...] [ARGS args...])
function(flock_python_test name script)
  cmake_parse_arguments(T "" "" "LABELS;ENV;ARGS" ${ARGN})
  if(EXISTS "${FLOCK_PYTHON}")
    add_test(NAME ${name} COMMAND ${FLOCK_PYTHON} ${script} ${T_ARGS} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  else()
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: no Python environment at ${FLOCK_PYTHON} (run scripts/setup.sh)")
    set_tests_properties(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: no Python")
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT 300 ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;${T_ENV}")
endfunction()
