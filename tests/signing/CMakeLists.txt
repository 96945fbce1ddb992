# Tests of flock_signing and the follower's authentication gate (no sockets; signing.keygen runs
# flock-keygen and flock-follower on memq://).
#   signing.unit   envelope sign/verify, every byte tampered, counters and wrap, window
#                  edges, the replay state across a restart, key files, the gate (with the
#                  malformed inner states, short and foreign messages)
add_executable(test_signing test_signing.c)
set_target_properties(test_signing PROPERTIES C_STANDARD 99)
target_link_libraries(test_signing PRIVATE flock_follower_auth PkgConfig::CMOCKA)
add_test(NAME signing.unit COMMAND test_signing)
set_tests_properties(signing.unit PROPERTIES LABELS unit)

#   signing.fuzz_replay  the fuzz_signing target (tests/fuzz) over its seeds and every
#                        one-byte mutation of them, without libFuzzer
add_executable(fuzz_signing_replay ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_signing.c)
set_target_properties(fuzz_signing_replay PROPERTIES C_STANDARD 99)
target_compile_definitions(fuzz_signing_replay PRIVATE FLOCK_FUZZ_REPLAY)
target_link_libraries(fuzz_signing_replay PRIVATE flock_follower_auth)
add_test(NAME signing.fuzz_replay COMMAND fuzz_signing_replay ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/fuzz_signing)
set_tests_properties(signing.fuzz_replay PROPERTIES LABELS unit)

#   signing.replay  the replay state file: the lease's writes per hour, no accepted counter
#                   accepted again after a restart at any instant, a failing disk, counters
#                   beyond INT64_MAX, the operator's reset of one key's counter
add_executable(test_replay test_replay.c)
set_target_properties(test_replay PROPERTIES C_STANDARD 99)
target_link_libraries(test_replay PRIVATE flock_signing PkgConfig::CMOCKA)
add_test(NAME signing.replay COMMAND test_replay)
set_tests_properties(signing.replay PROPERTIES LABELS unit ENVIRONMENT "TMPDIR=/tmp")

#   signing.keygen  flock-keygen --reset-counter on the command line (by .pub and by id,
#                   refusals leave the file), and the follower's exit 4 on a counter beyond
#                   INT64_MAX with the file left as it was
add_test(NAME signing.keygen
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/keygen_reset.sh $<TARGET_FILE:flock-keygen> $<TARGET_FILE:flock-follower>
          ${CMAKE_CURRENT_BINARY_DIR}/keygen_reset)
set_tests_properties(signing.keygen PROPERTIES LABELS unit TIMEOUT 30)
