# Tests of flock_signing and the follower's authentication gate (no processes, no sockets).
#   signing.unit   envelope sign/verify, every byte tampered, counters and wrap, window
#                  edges, the replay state across a restart, key files, the gate
add_executable(test_signing test_signing.c)
set_target_properties(test_signing PROPERTIES C_STANDARD 99)
target_link_libraries(test_signing PRIVATE flock_follower_auth PkgConfig::CMOCKA)
add_test(NAME signing.unit COMMAND test_signing)
set_tests_properties(signing.unit PROPERTIES LABELS unit)
