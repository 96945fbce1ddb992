# The Python tests: run with the project's Python environment (cmake/FlockPython.cmake) and the
# package flock from this tree (its source and the modules the build generated). Where the
# environment or the generated modules (python/, built with the tools) are missing the tests are
# registered as skipped with a message saying so.
# A unittest script that found no test fails ("Ran 0 tests" exits 0 on Python 3.11).
include_guard(GLOBAL)
include(${PROJECT_SOURCE_DIR}/cmake/FlockPython.cmake)
# flock_python_test(NAME script.py [LABELS labels] [ENV var=value...] [ARGS args...])
function(flock_python_test name script)
  cmake_parse_arguments(T "" "" "LABELS;ENV;ARGS" ${ARGN})
  if(EXISTS "${FLOCK_PYTHON}" AND TARGET flock_python)
    add_test(NAME ${name} COMMAND ${FLOCK_PYTHON} ${script} ${T_ARGS} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  else()
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E echo
      "SKIPPED: no Python environment at ${FLOCK_PYTHON} (run scripts/setup.sh) or no generated modules (FLOCK_BUILD_TOOLS)")
    set_tests_properties(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: no Python")
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT 300 FAIL_REGULAR_EXPRESSION "Ran 0 tests"
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${FLOCK_PYTHONPATH};${T_ENV}")
endfunction()
