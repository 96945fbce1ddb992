# policy-files: the one reader and writer of the policy files (C99), shared by flockgen and
# flock-inspect.
#   flock_policy_files_core  (flock::policy_files_core)  no HDF5: the metadata fields as data
#                            (print, compare, check; flock/policy_fields.h) and the atomic
#                            file writer (flock/atomic_file.h); used by the table writer too.
#   flock_policy_files       (flock::policy_files)       policy.h5 (docs/policy-h5.md) over
#                            HDF5 and zlib (flock/policy_files.h).
# The field list itself is runtime/include/flock/policy_meta.h (the runtime's table header
# decoder expands it too).
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)

set(flock_pf_warnings
  $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes>)

add_library(flock_policy_files_core STATIC src/policy_fields.c src/atomic_file.c)
add_library(flock::policy_files_core ALIAS flock_policy_files_core)
set_target_properties(flock_policy_files_core PROPERTIES
  C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
target_include_directories(flock_policy_files_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(flock_policy_files_core PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(flock_policy_files_core PUBLIC flock::runtime)
target_compile_options(flock_policy_files_core PRIVATE ${flock_pf_warnings})

add_library(flock_policy_files STATIC src/policy_files.c)
add_library(flock::policy_files ALIAS flock_policy_files)
set_target_properties(flock_policy_files PROPERTIES
  C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
target_include_directories(flock_policy_files SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(flock_policy_files PRIVATE _POSIX_C_SOURCE=200809L ${HDF5_DEFINITIONS})
target_link_libraries(flock_policy_files
  PUBLIC flock::policy_files_core flock::runtime
  PRIVATE ${HDF5_C_LIBRARIES} ZLIB::ZLIB)
target_compile_options(flock_policy_files PRIVATE ${flock_pf_warnings})
