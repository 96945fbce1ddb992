# Test tree: one folder per component. Tests are registered with ctest; labels:
#   unit (fast), e2e (processes, LCM in a private namespace), slow (excluded from sanitizer runs).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

add_subdirectory(runtime)
if(FLOCK_BUILD_GENERATOR)
  add_subdirectory(generator)
endif()
if(FLOCK_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

# find_package(flock) and pkg-config work from an outside project against an installed tree.
if(FLOCK_INSTALL)
  add_test(NAME install.find_package
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install/consumer
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-check -DGENERATOR=${CMAKE_GENERATOR}
            "-DCONSUMER_C_FLAGS=${CMAKE_C_FLAGS}" "-DCONSUMER_LINK_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run.cmake)
  set_tests_properties(install.find_package PROPERTIES LABELS unit)
endif()

option(FLOCK_BUILD_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; see scripts/fuzz.sh)" OFF)
if(FLOCK_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
