# policy-files tests (CMocka, C99): the metadata fields (print, compare, check), the atomic file
# writer (two writers of one target, abort, mode, SIGINT/SIGTERM in a child process) and the
# policy.h5 reader and writer (round trip of every group and dataset, reproducible bytes,
# exports, rejected files).
add_executable(test_policy_files test_policy_files.c)
set_target_properties(test_policy_files PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_definitions(test_policy_files PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(test_policy_files PRIVATE flock::policy_files PkgConfig::CMOCKA)
set(work ${CMAKE_CURRENT_BINARY_DIR}/work)
add_test(NAME policy_files.unit
  COMMAND sh -c "rm -rf '${work}' && mkdir -p '${work}' && '$<TARGET_FILE:test_policy_files>' '${work}'")
set_tests_properties(policy_files.unit PROPERTIES LABELS unit)
