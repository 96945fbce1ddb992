# flock runtime: C99, libc + libm only, no allocation.
add_library(flock_runtime
  src/crc32.c
  src/model.c
  src/status.c
  src/table.c
  src/table_codec.c
  src/table_codec2.c
  src/table_rowrun.c
  src/table_walk.c
)
add_library(flock::runtime ALIAS flock_runtime)
set_target_properties(flock_runtime PROPERTIES
  OUTPUT_NAME flock
  EXPORT_NAME runtime
  C_STANDARD 99
  C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF
  POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION}
)
target_include_directories(flock_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
)
# Strict warnings on the library only (consumers choose their own).
target_compile_options(flock_runtime PRIVATE
  $<$<C_COMPILER_ID:GNU,Clang>:-pedantic -Wall -Wextra -Werror -Wconversion -Wsign-conversion
    -Wdouble-promotion -Wcast-align -Wmissing-declarations -Wmissing-prototypes -Wshadow
    -Wstrict-prototypes>
)
if(NOT MSVC)
  target_link_libraries(flock_runtime PUBLIC m)
endif()

# Compile-time options of the runtime (listed in flock/flock.h). PUBLIC, so that every target
# linking flock::runtime, the installed CMake package and pkg-config see the same definitions
# as the library was built with.
option(FLOCK_NO_ERRSTR "flock_strerror() returns \"\" for every code (no message texts in the runtime)" OFF)
set(FLOCK_PC_CFLAGS "" PARENT_SCOPE)
if(FLOCK_NO_ERRSTR)
  target_compile_definitions(flock_runtime PUBLIC FLOCK_NO_ERRSTR)
  set(FLOCK_PC_CFLAGS " -DFLOCK_NO_ERRSTR" PARENT_SCOPE)
endif()

if(FLOCK_INSTALL)
  install(TARGETS flock_runtime EXPORT flockTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/flock DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()
