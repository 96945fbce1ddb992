# An outside project that uses an installed flock through find_package and through pkg-config.
cmake_minimum_required(VERSION 3.21)
project(flock_consumer LANGUAGES C)
find_package(flock 0.1 REQUIRED)
add_executable(consumer main.c)
target_link_libraries(consumer PRIVATE flock::runtime)

find_package(PkgConfig REQUIRED)
pkg_check_modules(FLOCK_PC REQUIRED IMPORTED_TARGET flock)
add_executable(consumer_pc main.c)
target_link_libraries(consumer_pc PRIVATE PkgConfig::FLOCK_PC)
