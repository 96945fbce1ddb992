# The package flock (python/flock): its generated modules, the table-header reader, the angle
# helper, and every Python program's refusal of a bad command line (one line, exit status 2).
include(${CMAKE_CURRENT_SOURCE_DIR}/../python.cmake)
flock_python_test(python.package ${CMAKE_CURRENT_SOURCE_DIR}/test_package.py LABELS "unit;python"
  ENV "FLOCK_PYTHON_BUILD_DIR=${FLOCK_PYTHON_BUILD_DIR}")
