# flock-mavlink (tools/mavlink) and flock-sim-autopilot (python/flock/sim_autopilot.py).
#   mavlink.core         the bridge's rules one by one, frames, conversions, bad link input (CMocka)
#   mavlink.fuzz_replay  the fuzz target tests/fuzz/fuzz_mavlink.c over its seeds and 4000 mutations
#   mavlink.geodetic     WGS-84 -> ENU and heading against pyproj within 10 km (venv)
#   mavlink.launcher     flock-launch: the TOML file -> follower and bridge command lines (venv)
#   mavlink.e2e_plain    bench -> follower -> bridge -> simulated ArduPlane, formation recovered
#                        (66 s of simulated flight in ~4 s)
#   mavlink.e2e_engage   --engage, the pilot's switch out of GUIDED and back (40 s in ~3 s)
#   mavlink.rule_*       one rule each against the simulated autopilot, run by events (3..12 s each;
#                        rule_reboot two reboots, rule_reboot_short one of 1 s seen by the
#                        telemetry's silence (wall clock), rule_gcs_resume a ground station's resume)
#   mavlink.check_releases  flock-mavlink --check against 4.4 .. 4.7 parameter sets, --table (~15 s)
#   mavlink.signed       --key: signed states verify with the aircraft's key only, across a restart (~5 s)
# The e2e tests run bench, follower, bridge and simulated autopilot on one simulated clock (the
# bench's lock-step, flock-mavlink --clock autopilot --bench-lockstep, --lockstep --unpaced); the
# rule tests the bridge and the autopilot on the autopilot's (paced; gcs_and_move on the wall
# clock); mavlink.signed keeps both on the wall clock, as on aircraft.
# Label 'timing': the outcome could depend on the wall clock (DEVELOPERS.md, "Tests and time").
if(NOT TARGET flock_bridge_core)
  return()
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/../python.cmake)
add_executable(test_bridge_core test_bridge_core.c)
set_target_properties(test_bridge_core PROPERTIES C_STANDARD 99)
target_link_libraries(test_bridge_core PRIVATE flock_bridge_core PkgConfig::CMOCKA)
add_test(NAME mavlink.core COMMAND test_bridge_core)
set_tests_properties(mavlink.core PROPERTIES LABELS unit)

add_executable(fuzz_mavlink_replay ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_mavlink.c)
set_target_properties(fuzz_mavlink_replay PROPERTIES C_STANDARD 99)
target_compile_definitions(fuzz_mavlink_replay PRIVATE FLOCK_FUZZ_REPLAY)
target_link_libraries(fuzz_mavlink_replay PRIVATE flock_bridge_core)
add_test(NAME mavlink.fuzz_replay COMMAND fuzz_mavlink_replay ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/fuzz_mavlink)
set_tests_properties(mavlink.fuzz_replay PROPERTIES LABELS unit)

add_executable(geo_convert geo_convert.c)
set_target_properties(geo_convert PROPERTIES C_STANDARD 99)
target_link_libraries(geo_convert PRIVATE flock_bridge_core)
flock_python_test(mavlink.geodetic ${CMAKE_CURRENT_SOURCE_DIR}/test_geodetic.py ARGS $<TARGET_FILE:geo_convert>
  LABELS "unit;python")
flock_python_test(mavlink.launcher ${CMAKE_CURRENT_SOURCE_DIR}/test_launcher.py
  ARGS ${FLOCK_PYTHON_BUILD_DIR}/flock-launch ${PROJECT_SOURCE_DIR}/tools/mavlink LABELS "unit;python")

if(EXISTS "${FLOCK_PYTHON}" AND TARGET flock-bench AND TARGET flockgen)
  foreach(kind plain engage)
    add_test(NAME mavlink.e2e_${kind}
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/e2e_mavlink.sh $<TARGET_FILE:flock-bench> $<TARGET_FILE:flock-mavlink>
              ${FLOCK_PYTHON_BUILD_DIR}/flock-sim-autopilot ${FLOCK_TEST_TINY_TABLE}
              ${CMAKE_CURRENT_BINARY_DIR}/e2e_${kind} ${kind})
    set_tests_properties(mavlink.e2e_${kind} PROPERTIES LABELS "e2e;timing" TIMEOUT 150
      FIXTURES_REQUIRED tiny_table ENVIRONMENT "FLOCK_PYTHON=${FLOCK_PYTHON}")
  endforeach()
endif()

# mavlink.rule_<scenario>: each rule of the bridge against the simulated autopilot, a steady
# follower stand-in (cmd_source) instead of the bench; each scenario runs by events, 5..20 s
if(EXISTS "${FLOCK_PYTHON}")
  add_executable(cmd_source cmd_source.c)
  set_target_properties(cmd_source PROPERTIES C_STANDARD 99)
  target_link_libraries(cmd_source PRIVATE flock::lcmtypes flock::host)
  foreach(scenario fence_guided fence_into_guided avoidance preflight_refuse stick_mismatch stall_mismatch
                   gcs_and_move gcs_resume manual reboot reboot_short)
    add_test(NAME mavlink.rule_${scenario}
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/e2e_rules.sh $<TARGET_FILE:flock-mavlink>
              ${FLOCK_PYTHON_BUILD_DIR}/flock-sim-autopilot $<TARGET_FILE:cmd_source>
              ${CMAKE_CURRENT_BINARY_DIR}/rule_${scenario} ${scenario})
    set_tests_properties(mavlink.rule_${scenario} PROPERTIES LABELS "e2e;timing" TIMEOUT 60
      RESOURCE_LOCK netns_realtime ENVIRONMENT "FLOCK_PYTHON=${FLOCK_PYTHON}")
  endforeach()
  if(TARGET flockgen) # the tiny table's fixture
    add_test(NAME mavlink.check_releases
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_releases.sh $<TARGET_FILE:flock-mavlink>
              ${FLOCK_PYTHON_BUILD_DIR}/flock-sim-autopilot ${CMAKE_CURRENT_BINARY_DIR}/check_releases
              ${FLOCK_TEST_TINY_TABLE})
    set_tests_properties(mavlink.check_releases PROPERTIES LABELS "e2e" TIMEOUT 90 FIXTURES_REQUIRED tiny_table
      RESOURCE_LOCK netns_realtime ENVIRONMENT "FLOCK_PYTHON=${FLOCK_PYTHON}")
  endif()
endif()

# mavlink.signed: flock-mavlink --key publishes signed_state_t that verifies with the aircraft's
# public key only, with counters rising across a restart; bad key files stop it with one line
if(EXISTS "${FLOCK_PYTHON}" AND TARGET flock-keygen)
  add_executable(check_signed_state check_signed_state.c)
  set_target_properties(check_signed_state PROPERTIES C_STANDARD 99)
  target_compile_options(check_signed_state PRIVATE $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror>)
  target_link_libraries(check_signed_state PRIVATE flock_signing flock::host)
  add_test(NAME mavlink.signed
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/signed_bridge.sh $<TARGET_FILE:flock-keygen> $<TARGET_FILE:flock-mavlink>
            ${FLOCK_PYTHON_BUILD_DIR}/flock-sim-autopilot $<TARGET_FILE:check_signed_state>
            ${CMAKE_CURRENT_BINARY_DIR}/signed)
  set_tests_properties(mavlink.signed PROPERTIES LABELS "e2e;timing" TIMEOUT 120
    RESOURCE_LOCK netns_realtime ENVIRONMENT "FLOCK_PYTHON=${FLOCK_PYTHON}")
endif()
