# The companion computer's service (tools/mavlink/systemd; flock-launch: python/flock/launch.py).
#   systemd.verify       systemd-analyze verify: both instances (with flock-launch's drop-in) and the target
#   systemd.security     systemd-analyze security --offline=yes: each instance's exposure at most 2.5
#   systemd.launch_paths flock-launch refuses keys, tables and replay states the service cannot use
# Own command, not in the default run: scripts/systemd-e2e.sh (e2e_systemd.sh), both instances
# under a real systemd booted in private namespaces (~45 s, root).
include(${CMAKE_CURRENT_SOURCE_DIR}/../python.cmake)
set(_launch ${FLOCK_PYTHON_BUILD_DIR}/flock-launch)  # the wrapper python/CMakeLists.txt makes
set(_units ${PROJECT_SOURCE_DIR}/tools/mavlink/systemd)
flock_python_test(systemd.launch_paths ${CMAKE_CURRENT_SOURCE_DIR}/test_launch_paths.py
  ARGS ${_launch} ${CMAKE_CURRENT_BINARY_DIR}/launch_paths LABELS "unit;python")
find_program(FLOCK_SYSTEMD_ANALYZE systemd-analyze)
if(NOT FLOCK_SYSTEMD_ANALYZE)
  message(STATUS "flock: no systemd-analyze: systemd.verify and systemd.security are not registered")
  return()
endif()
foreach(mode verify security)
  flock_python_test(systemd.${mode} ${CMAKE_CURRENT_SOURCE_DIR}/check_units.py
    ARGS ${mode} ${_launch} ${_units} ${PROJECT_SOURCE_DIR}/tools/mavlink/flock.example.toml
         ${CMAKE_CURRENT_BINARY_DIR}/${mode} LABELS "unit;python")
endforeach()
