# The project's Python environment: the venv scripts/setup.sh makes at the repository root,
# with the package python/flock on its path. FLOCK_PYTHON overrides it. Used by python/ (the
# program wrappers), tools/mavlink (mavgen) and tests/python.cmake.
include_guard(GLOBAL)
set(FLOCK_PYTHON "${PROJECT_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH "Python of the project's venv (scripts/setup.sh)")
if(NOT EXISTS "${FLOCK_PYTHON}")
  message(STATUS "flock: no Python environment at ${FLOCK_PYTHON}: the Python tools will not run and their tests are skipped (run scripts/setup.sh)")
endif()
# Where the package's modules are found in the build tree: its source, then the modules the
# build generates (python/CMakeLists.txt) in ${PROJECT_BINARY_DIR}/python/flock.
set(FLOCK_PYTHON_BUILD_DIR "${PROJECT_BINARY_DIR}/python")
set(FLOCK_PYTHONPATH "${PROJECT_SOURCE_DIR}/python:${FLOCK_PYTHON_BUILD_DIR}")
