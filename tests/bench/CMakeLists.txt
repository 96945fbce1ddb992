# Tests of flock-bench, the hardware-in-the-loop bench (tools/bench), with real follower processes.
#   bench.parts           unit: the fault schedule, the followers' command line, the scenario
#                       set-up and the analysis parts, without processes or sockets
#   bench.slots           unit: --slots and the tables' slots (slots.hpp), the time in slot and
#                       the pairwise separation metrics on vectors and on a synthetic log
#   bench.plant           unit: the plants (plant.hpp): --wind, the kinematic plant against its
#                       model, the JSBSim plant's pipe protocol and refusals with stand-in programs
#   bench.fuzz_bench_log_replay  unit: the analysis fuzz target (tests/fuzz) over its seeds and mutations
#   bench.e2e_faults      e2e: lock-step run, two follower processes over udpm in a private
#                       namespace, every fault, log read back, metrics checked, run repeated
#                       for determinism, baseline controller, lcm-logplayer/lcm-logger replay,
#                       --hold-steps (held at every step but the last; unheld at end of input)
#   bench.e2e_slots       e2e: two followers with their own tiny slot tables (+90, 180 deg): the
#                       slots recorded, the followers end in different slots, apart; bad --slots
#   bench.e2e_realtime    e2e: real-time mode, followers on their own timers (about 9 s)
#   bench.e2e_hil         e2e: one follower started outside the bench (--no-spawn), in a
#                       namespace the test makes itself
#   bench.e2e_jsbsim      e2e: --plant jsbsim (JSBSim Zagi aircraft, the plant process) in wind
#                       and turbulence, two follower processes, the flock forms, determinism,
#                       the bench info records plant and wind, bad options (about 10 s;
#                       skipped without the project's venv, scripts/setup.sh)
#   bench.e2e_signing     e2e: --sign, each attack (spoof, replay, tamper, unsigned) refused and
#                       counted exactly, the flight unchanged; a replay after a restart; the
#                       unsigned control; flock-keygen and the follower's key checks
#   bench.e2e_external    e2e: a stand-in real aircraft (fake_aircraft) reporting its own
#                       state, bench --realtime --external 2 (about 7 s)
#   bench.e2e_external_signed  the same with --sign: the aircraft signs with its own key, its
#                       replayed, forged and unsigned copies refused and counted; no key: exit 3
#   bench.soak_short      e2e: the soak (benchmarks/soak/soak.sh) for 300 simulated s: signed
#                       state, both followers SIGKILLed and restarted, leader silent, 50 % loss,
#                       the replay state's disk full and read-only, attacks, a 2 s forged flood
#                       at 300/s (the 10,000/s one is the long run's);
#                       every expectation checked (about 10 s). The 1 h version: docs/RESULTS.md
# Not built without the generator (flock-bench needs it).
if(NOT TARGET flockgen OR NOT TARGET flock-bench)
  return()
endif()
set(_work ${CMAKE_CURRENT_BINARY_DIR}/work)
set(_table ${FLOCK_TEST_TINY_TABLE})

# The Python checks take the LCM constants from the message classes generated next to
# flock-bench (lcm-gen --python, python/CMakeLists.txt).
set(_python_env "PYTHONPATH=${FLOCK_PYTHONPATH}")
if(TARGET forge_flood)
  add_test(NAME bench.soak_short
    COMMAND ${PROJECT_SOURCE_DIR}/benchmarks/soak/soak.sh ${CMAKE_BINARY_DIR} ${_table} ${_work}/soak
            --duration-s 300 --short --flood-s 2 --flood-rate 300)
  set_tests_properties(bench.soak_short PROPERTIES FIXTURES_REQUIRED tiny_table LABELS e2e TIMEOUT 60
    ENVIRONMENT "${_python_env}")
endif()

add_executable(test_bench_parts test_bench_parts.cpp)
target_link_libraries(test_bench_parts PRIVATE flock_bench_lib PkgConfig::CMOCKA)
add_test(NAME bench.parts COMMAND test_bench_parts)
set_tests_properties(bench.parts PROPERTIES LABELS unit)

add_executable(test_bench_slots test_bench_slots.cpp)
target_link_libraries(test_bench_slots PRIVATE flock_bench_lib PkgConfig::CMOCKA)
add_test(NAME bench.slots COMMAND test_bench_slots)
set_tests_properties(bench.slots PROPERTIES LABELS unit)

add_executable(test_plant test_plant.cpp)
target_link_libraries(test_plant PRIVATE flock_bench_lib PkgConfig::CMOCKA)
add_test(NAME bench.plant COMMAND test_plant)
set_tests_properties(bench.plant PROPERTIES LABELS unit)

add_executable(fuzz_bench_log_replay ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_bench_log.cpp)
target_compile_definitions(fuzz_bench_log_replay PRIVATE FLOCK_FUZZ_REPLAY)
target_link_libraries(fuzz_bench_log_replay PRIVATE flock_bench_lib)
add_test(NAME bench.fuzz_bench_log_replay
  COMMAND fuzz_bench_log_replay ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/fuzz_bench_log)
set_tests_properties(bench.fuzz_bench_log_replay PROPERTIES LABELS unit)

add_test(NAME bench.e2e_faults
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_bench.sh $<TARGET_FILE:flock-bench> ${_table} ${_work}/e2e)
set_tests_properties(bench.e2e_faults PROPERTIES FIXTURES_REQUIRED tiny_table LABELS "e2e;timing" TIMEOUT 120
  ENVIRONMENT "${_python_env}")

add_test(NAME bench.e2e_signing
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_signing.sh $<TARGET_FILE:flock-bench> $<TARGET_FILE:flock-follower>
          $<TARGET_FILE:flock-keygen> ${_table} ${_work}/signing)
set_tests_properties(bench.e2e_signing PROPERTIES FIXTURES_REQUIRED tiny_table LABELS "e2e;timing" TIMEOUT 120
  ENVIRONMENT "${_python_env}")

add_test(NAME bench.e2e_realtime
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_realtime.sh $<TARGET_FILE:flock-bench> ${_table} ${_work}/rt)
set_tests_properties(bench.e2e_realtime PROPERTIES FIXTURES_REQUIRED tiny_table LABELS "e2e;timing" TIMEOUT 60
  ENVIRONMENT "${_python_env}")

add_test(NAME bench.e2e_hil
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_hil.sh $<TARGET_FILE:flock-bench> $<TARGET_FILE:flock-follower>
          ${_table} ${_work}/hil)
set_tests_properties(bench.e2e_hil PROPERTIES FIXTURES_REQUIRED tiny_table LABELS "e2e;timing" TIMEOUT 60)

add_executable(fake_aircraft fake_aircraft.c)
set_target_properties(fake_aircraft PROPERTIES C_STANDARD 99)
target_link_libraries(fake_aircraft PRIVATE flock::lcmtypes flock::host flock_signing m)
add_test(NAME bench.e2e_external
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_external.sh $<TARGET_FILE:flock-bench> $<TARGET_FILE:fake_aircraft>
          ${_table} ${_work}/ext)
set_tests_properties(bench.e2e_external PROPERTIES FIXTURES_REQUIRED tiny_table LABELS "e2e;timing" TIMEOUT 60)
if(TARGET flock-keygen)
  add_test(NAME bench.e2e_external_signed
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_external.sh $<TARGET_FILE:flock-bench> $<TARGET_FILE:fake_aircraft>
            ${_table} ${_work}/ext_signed $<TARGET_FILE:flock-keygen>)
  set_tests_properties(bench.e2e_external_signed PROPERTIES FIXTURES_REQUIRED tiny_table LABELS "e2e;timing" TIMEOUT 60)
endif()

# Two tiny tables with slots at +90 and 180 deg (fixture slot_tables), flown by two followers.
add_test(NAME fixture.slot_tables
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make_slot_tables.sh $<TARGET_FILE:flockgen> ${_work}/slot-tables)
set_tests_properties(fixture.slot_tables PROPERTIES FIXTURES_SETUP slot_tables LABELS unit COST 40)
add_test(NAME bench.e2e_slots
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_slots.sh $<TARGET_FILE:flock-bench> ${_work}/slot-tables/left.flkt
          ${_work}/slot-tables/behind.flkt ${_table} ${_work}/slots)
set_tests_properties(bench.e2e_slots PROPERTIES FIXTURES_REQUIRED "tiny_table;slot_tables" LABELS "e2e;timing" TIMEOUT 60
  ENVIRONMENT "${_python_env}")

# The JSBSim plant runs in the project's venv (scripts/setup.sh; FLOCK_PYTHON, tools/bench).
if(EXISTS "${FLOCK_PYTHON}")
  add_test(NAME bench.e2e_jsbsim
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_jsbsim.sh $<TARGET_FILE:flock-bench> ${_table} ${_work}/jsbsim
            ${FLOCK_PYTHON})
else()
  add_test(NAME bench.e2e_jsbsim COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: no Python environment at ${FLOCK_PYTHON} (run scripts/setup.sh)")
endif()
set_tests_properties(bench.e2e_jsbsim PROPERTIES FIXTURES_REQUIRED tiny_table LABELS "e2e;python;timing" TIMEOUT 240
  ENVIRONMENT "${_python_env}")
