# host: the layer between the runtime / policy files and the programs (C99, libc + runtime).
# Clocks, the stop-on-signal flag, checked number parsing, the exit-code convention, loading
# a table from a file, LCM channel names and URL rules, the length check of an LCM message
# before its generated decoder runs, double-precision angle helpers, locking memory (mlockall),
# the processor a benchmark ran on.
# Every C and C++ program shares code with another only through this library
# (docs/architecture.md). The atomic file writer stays in policy-files (flock/atomic_file.h),
# because the table writer below this layer uses it too.
add_library(flock_host STATIC src/clock.c src/stop.c src/parse.c src/table_file.c src/channels.c src/lcm_wire.c
  src/memory.c src/machine.c)
add_library(flock::host ALIAS flock_host)
set_target_properties(flock_host PROPERTIES
  C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
target_include_directories(flock_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(flock_host PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(flock_host PUBLIC flock::runtime)
target_compile_options(flock_host PRIVATE
  $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes
    -Wconversion -Wdouble-promotion>)
