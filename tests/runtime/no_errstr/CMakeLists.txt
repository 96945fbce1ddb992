# A project using a runtime that was built and installed with -DFLOCK_NO_ERRSTR=ON, through
# find_package and through pkg-config (tests/runtime/no_errstr.cmake builds both).
cmake_minimum_required(VERSION 3.21)
project(flock_no_errstr LANGUAGES C)
find_package(flock 0.1 REQUIRED)
add_executable(no_errstr main.c)
target_link_libraries(no_errstr PRIVATE flock::runtime)

find_package(PkgConfig REQUIRED)
pkg_check_modules(FLOCK_PC REQUIRED IMPORTED_TARGET flock)
add_executable(no_errstr_pc main.c)
target_link_libraries(no_errstr_pc PRIVATE PkgConfig::FLOCK_PC)
