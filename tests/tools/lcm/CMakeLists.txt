# Tests of the LCM messages, flock-follower and flock-bench.
#   lcm.messages        unit: every message type round-trips through lcm-gen's C code, memq://
#   lcm.fuzz_replay     unit: the follower fuzz target over its seeds and 8000 mutations
#   lcm.follower_core   unit: plausibility, staleness, dead reckoning, limits, table path
#   lcm.table           fixture: a tiny policy table solved and packed by flockgen
#   lcm.fuzz_bench_log_replay  unit: the analysis fuzz target over its seeds and mutations
#   lcm.e2e_faults      e2e: lock-step run, two follower processes over udpm in a private
#                       namespace, every fault, log read back, metrics checked, run repeated
#                       for determinism, baseline controller, lcm-logplayer/lcm-logger replay
#   lcm.e2e_realtime    e2e: real-time mode, followers on their own timers (about 9 s)
#   lcm.e2e_hil         e2e: one follower started outside the bench (--no-spawn), in a
#                       namespace the test makes itself
#   lcm.e2e_external    e2e: a stand-in real aircraft (fake_aircraft) reporting its own
#                       state, bench --realtime --external 2 (about 7 s)
# Without the generator (no flockgen, no flock-bench) only the first three run, and
# lcm.follower_core skips its table case.
set(_work ${CMAKE_CURRENT_BINARY_DIR}/work)

add_executable(test_lcm_messages test_messages.c)
set_target_properties(test_lcm_messages PROPERTIES C_STANDARD 99)
target_link_libraries(test_lcm_messages PRIVATE flock::lcmtypes PkgConfig::CMOCKA)
add_test(NAME lcm.messages COMMAND test_lcm_messages)
set_tests_properties(lcm.messages PROPERTIES LABELS unit)

add_executable(fuzz_follower_replay fuzz_follower.c)
set_target_properties(fuzz_follower_replay PROPERTIES C_STANDARD 99)
target_compile_definitions(fuzz_follower_replay PRIVATE FLOCK_FUZZ_REPLAY)
target_link_libraries(fuzz_follower_replay PRIVATE flock_follower_core)
add_test(NAME lcm.fuzz_replay COMMAND fuzz_follower_replay ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/fuzz_follower)
set_tests_properties(lcm.fuzz_replay PROPERTIES LABELS unit)

add_executable(test_follower_core test_follower_core.c)
set_target_properties(test_follower_core PROPERTIES C_STANDARD 99)
target_link_libraries(test_follower_core PRIVATE flock_follower_core PkgConfig::CMOCKA)

if(NOT TARGET flockgen OR NOT TARGET flock-bench)
  add_test(NAME lcm.follower_core COMMAND test_follower_core)
  set_tests_properties(lcm.follower_core PROPERTIES LABELS unit)
  return()
endif()

add_test(NAME lcm.table COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make_table.sh $<TARGET_FILE:flockgen> ${_work})
set_tests_properties(lcm.table PROPERTIES FIXTURES_SETUP lcm_table LABELS unit)

add_test(NAME lcm.follower_core COMMAND test_follower_core ${_work}/tiny.flkt)
set_tests_properties(lcm.follower_core PROPERTIES FIXTURES_REQUIRED lcm_table LABELS unit)

add_executable(fuzz_bench_log_replay fuzz_bench_log.cpp)
target_compile_definitions(fuzz_bench_log_replay PRIVATE FLOCK_FUZZ_REPLAY)
target_link_libraries(fuzz_bench_log_replay PRIVATE flock_bench_lib)
add_test(NAME lcm.fuzz_bench_log_replay
  COMMAND fuzz_bench_log_replay ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/fuzz_bench_log)
set_tests_properties(lcm.fuzz_bench_log_replay PROPERTIES LABELS unit)

add_test(NAME lcm.e2e_faults
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_bench.sh $<TARGET_FILE:flock-bench> ${_work}/tiny.flkt ${_work}/e2e)
set_tests_properties(lcm.e2e_faults PROPERTIES FIXTURES_REQUIRED lcm_table LABELS e2e TIMEOUT 120)

add_test(NAME lcm.e2e_realtime
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_realtime.sh $<TARGET_FILE:flock-bench> ${_work}/tiny.flkt ${_work}/rt)
set_tests_properties(lcm.e2e_realtime PROPERTIES FIXTURES_REQUIRED lcm_table LABELS e2e TIMEOUT 60)

add_test(NAME lcm.e2e_hil
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_hil.sh $<TARGET_FILE:flock-bench> $<TARGET_FILE:flock-follower>
          ${_work}/tiny.flkt ${_work}/hil)
set_tests_properties(lcm.e2e_hil PROPERTIES FIXTURES_REQUIRED lcm_table LABELS e2e TIMEOUT 60)

add_executable(fake_aircraft fake_aircraft.c)
set_target_properties(fake_aircraft PROPERTIES C_STANDARD 99)
target_link_libraries(fake_aircraft PRIVATE flock::lcmtypes m)
add_test(NAME lcm.e2e_external
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_external.sh $<TARGET_FILE:flock-bench> $<TARGET_FILE:fake_aircraft>
          ${_work}/tiny.flkt ${_work}/ext)
set_tests_properties(lcm.e2e_external PROPERTIES FIXTURES_REQUIRED lcm_table LABELS e2e TIMEOUT 60)
