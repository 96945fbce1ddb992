# flock-inspect: the policy table inspector (C99). Links the runtime, libpng and policy-files
# (policy.h5 for `verify --against policy.h5` and `export --format hdf5`, and the metadata
# fields it prints and compares). No LCM.
find_package(PNG REQUIRED)

# The subcommands as a library, so that tests and fuzz targets can call them in-process.
add_library(flock_inspect_core STATIC
  canvas.c
  font.c
  json.c
  hdf5_export.c
  util.c
  cmd_info.c
  cmd_verify.c
  cmd_query.c
  cmd_slice.c
  cmd_stats.c
  cmd_diff.c
  cmd_export.c
)
set_target_properties(flock_inspect_core PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_include_directories(flock_inspect_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(flock_inspect_core PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(flock_inspect_core PUBLIC flock::runtime flock::host PNG::PNG PRIVATE flock::policy_files)
target_compile_options(flock_inspect_core PRIVATE
  $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes>)

add_executable(flock-inspect main.c)
set_target_properties(flock-inspect PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(flock-inspect PRIVATE flock_inspect_core)
target_compile_options(flock-inspect PRIVATE $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror>)

if(FLOCK_INSTALL)
  install(TARGETS flock-inspect RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES ${PROJECT_SOURCE_DIR}/docs/man/flock-inspect.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
