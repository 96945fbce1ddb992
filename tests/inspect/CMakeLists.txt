# flock-inspect tests: each subcommand on small generated tables (flockgen --preset tiny),
# with expected values read from the generator's policy.h5 (h5py); corrupt, truncated, empty
# and non-table files; the PNG read back with libpng (png_probe). Python: /usr/bin/python3
# with numpy and h5py (Debian packages, scripts/setup.sh); unittest, no pytest.
find_package(PNG REQUIRED)
find_program(FLOCK_SYSTEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

add_executable(png_probe png_probe.c)
set_target_properties(png_probe PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(png_probe PRIVATE PNG::PNG)

if(NOT TARGET flockgen)
  message(STATUS "flock: flock-inspect tests skipped (they need flockgen: FLOCK_BUILD_GENERATOR=ON)")
  return()
endif()
if(NOT FLOCK_SYSTEM_PYTHON3)
  message(STATUS "flock: flock-inspect tests skipped (need /usr/bin/python3 with numpy and h5py)")
  return()
endif()

set(work ${CMAKE_CURRENT_BINARY_DIR}/work)
set(env
  FLOCK_INSPECT=$<TARGET_FILE:flock-inspect>
  FLOCKGEN=$<TARGET_FILE:flockgen>
  PNG_PROBE=$<TARGET_FILE:png_probe>
  FLOCK_WORK=${work})
set(script ${CMAKE_CURRENT_SOURCE_DIR}/test_inspect.py)

add_test(NAME inspect.setup COMMAND ${FLOCK_SYSTEM_PYTHON3} ${script} --setup)
# eight tiny solves: about 90 s under ASan on 2 idle cores; the bound holds at 8 times that
set_tests_properties(inspect.setup PROPERTIES ENVIRONMENT "${env}" FIXTURES_SETUP inspect_tables COST 90
  LABELS e2e TIMEOUT 900)

foreach(group Usage Info InfoSlot InfoLeader Verify Query Slice Stats Diff Export BadFiles Codec2)
  string(TOLOWER ${group} name)
  add_test(NAME inspect.${name} COMMAND ${FLOCK_SYSTEM_PYTHON3} ${script} Test${group})
  set_tests_properties(inspect.${name} PROPERTIES ENVIRONMENT "${env}" FIXTURES_REQUIRED inspect_tables
    LABELS e2e TIMEOUT 300)
endforeach()
