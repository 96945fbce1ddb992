# Tests of the LCM messages and the follower's decisions (no processes, no sockets).
#   follower.messages     every message type round-trips through lcm-gen's C code, memq://
#   follower.fuzz_replay  the follower fuzz target (tests/fuzz) over its seeds and 8000 mutations
#   follower.core         plausibility, staleness, dead reckoning, limits, and the table path
#                         with the tiny table (skipped without the generator)
add_executable(test_lcm_messages test_messages.c)
set_target_properties(test_lcm_messages PROPERTIES C_STANDARD 99)
target_link_libraries(test_lcm_messages PRIVATE flock::lcmtypes PkgConfig::CMOCKA)
add_test(NAME follower.messages COMMAND test_lcm_messages)
set_tests_properties(follower.messages PROPERTIES LABELS unit)

add_executable(fuzz_follower_replay ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_follower.c)
set_target_properties(fuzz_follower_replay PROPERTIES C_STANDARD 99)
target_compile_definitions(fuzz_follower_replay PRIVATE FLOCK_FUZZ_REPLAY)
target_link_libraries(fuzz_follower_replay PRIVATE flock_follower_core)
add_test(NAME follower.fuzz_replay COMMAND fuzz_follower_replay ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/fuzz_follower)
set_tests_properties(follower.fuzz_replay PROPERTIES LABELS unit)

add_executable(test_follower_core test_follower_core.c)
set_target_properties(test_follower_core PROPERTIES C_STANDARD 99)
target_link_libraries(test_follower_core PRIVATE flock_follower_core PkgConfig::CMOCKA)
if(TARGET flockgen)
  add_test(NAME follower.core COMMAND test_follower_core ${FLOCK_TEST_TINY_TABLE})
  set_tests_properties(follower.core PROPERTIES FIXTURES_REQUIRED tiny_table LABELS unit)
else()
  add_test(NAME follower.core COMMAND test_follower_core)
  set_tests_properties(follower.core PROPERTIES LABELS unit)
endif()

#   follower.clock_step   the companion's clock stepped +-30 s and slewing (an LD_PRELOAD shim,
#                         clock_shift.c) under a real-time follower with signed state: every
#                         signed state refused as stale while off by more than 2 s, tracking
#                         again once it is right (about 21 s, real time, 1 s margins)
if(TARGET state_publisher AND TARGET flock-keygen)
  add_library(clock_shift MODULE clock_shift.c)
  set_target_properties(clock_shift PROPERTIES C_STANDARD 99 PREFIX "")
  target_link_libraries(clock_shift PRIVATE ${CMAKE_DL_LIBS})
  # test scaffolding preloaded into the follower: never instrumented itself (an instrumented
  # preload would need the sanitizer runtime before the program has loaded it)
  target_compile_options(clock_shift PRIVATE $<$<C_COMPILER_ID:GNU,Clang>:-fno-sanitize=all>)
  target_link_options(clock_shift PRIVATE $<$<C_COMPILER_ID:GNU,Clang>:-fno-sanitize=all>)
  add_test(NAME follower.clock_step
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/clock_step.sh $<TARGET_FILE:flock-follower> $<TARGET_FILE:flock-keygen>
            $<TARGET_FILE:state_publisher> $<TARGET_FILE:clock_shift> ${CMAKE_CURRENT_BINARY_DIR}/clock_step)
  set_tests_properties(follower.clock_step PROPERTIES LABELS e2e TIMEOUT 60)
endif()
