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
