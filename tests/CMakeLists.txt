# Test tree: one folder per component. Tests are registered with ctest; labels:
#   unit (fast), e2e (processes, LCM in a private namespace), slow (excluded from sanitizer runs).
# COST: `ctest -j` starts the costliest ready test first, and a fresh clone has no measured costs
# (Testing/Temporary/CTestCostData.txt) yet; so the long tests and the fixtures others wait for
# carry a COST, about their seconds under ASan + UBSan on 2 cores, and start first.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

# A tiny policy table solved and packed by flockgen, shared by the follower and HIL tests
# (fixture tiny_table; FLOCK_TEST_TINY_TABLE is its path).
set(FLOCK_TEST_WORK ${CMAKE_CURRENT_BINARY_DIR}/work)
set(FLOCK_TEST_TINY_TABLE ${FLOCK_TEST_WORK}/tiny.flkt)
if(TARGET flockgen)
  add_test(NAME fixture.tiny_table
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make_tiny_table.sh $<TARGET_FILE:flockgen> ${FLOCK_TEST_WORK})
  set_tests_properties(fixture.tiny_table PROPERTIES FIXTURES_SETUP tiny_table LABELS unit COST 60)
endif()

add_subdirectory(runtime)          # model core and table reader (CMocka, C99 and C11)
if(TARGET flock_host)
  add_subdirectory(host)           # host layer: clocks, signals, parsing, table files, channels
endif()
if(TARGET flock_policy_files)
  add_subdirectory(policy-files)   # policy.h5 reader/writer, metadata fields, atomic writes
endif()
if(FLOCK_BUILD_GENERATOR)
  add_subdirectory(generator)      # flockgen: units, Bellman audit, CLI
endif()
if(FLOCK_BUILD_TOOLS)
  add_subdirectory(follower)       # LCM messages, the follower's decisions
  add_subdirectory(signing)        # signed state: envelope, keys, replay state, the gate
  add_subdirectory(bench)            # flock-bench end to end, follower processes over LCM
  add_subdirectory(inspect)        # flock-inspect end to end
  add_subdirectory(mavlink)        # flock-mavlink: rules, frames, geodetic, e2e with a simulated ArduPlane
  add_subdirectory(systemd)        # the service: units verified and scored, flock-launch's start checks
  add_subdirectory(fit-leader)      # flock-fit-leader: the leader's command chain from logs (Python, .venv)
  add_subdirectory(python)         # the Python package flock: generated modules, table header, programs' refusals
  add_subdirectory(view)           # flock-view in headless Chromium: a bench log and a live run (Python, .venv)
endif()
add_subdirectory(aircraft)         # JSBSim aircraft, autopilot and plant (Python, .venv)
add_subdirectory(rollid)           # flock-rollid roll-response identification (Python, .venv)

# find_package(flock) and pkg-config work from an outside project against an installed tree.
if(FLOCK_INSTALL)
  add_test(NAME install.find_package
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install/consumer
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-check -DGENERATOR=${CMAKE_GENERATOR}
            "-DCONSUMER_C_FLAGS=${CMAKE_C_FLAGS}" "-DCONSUMER_LINK_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run.cmake)
  set_tests_properties(install.find_package PROPERTIES LABELS unit)
  # the service's files: flock-launch, the units (paths of the prefix) and the example, verified
  find_program(FLOCK_SYSTEMD_ANALYZE systemd-analyze)
  if(FLOCK_SYSTEMD_ANALYZE AND FLOCK_BUILD_TOOLS AND NOT IS_ABSOLUTE "${FLOCK_SYSTEMD_UNITDIR}")
    add_test(NAME install.systemd
      COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-systemd
              -DUNITDIR=${FLOCK_SYSTEMD_UNITDIR} -DSYSTEMD_ANALYZE=${FLOCK_SYSTEMD_ANALYZE}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/install/systemd.cmake)
    set_tests_properties(install.systemd PROPERTIES LABELS unit)
  endif()
endif()

# Every fuzz target lives in fuzz/, its seeds in fuzz/corpus/<target>/.
option(FLOCK_BUILD_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; see scripts/fuzz.sh)" OFF)
if(FLOCK_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
