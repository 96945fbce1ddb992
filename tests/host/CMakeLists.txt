# host tests (CMocka, C99): checked parsing and its refusal line, seconds -> microseconds
# overflow, clocks, the stop flag on SIGTERM, channel names and ids, contained LCM URLs, the
# angle helpers, the table loader (the tiny table, a missing, a damaged, an empty file) and the
# length check of LCM messages (host_lcm_wire_ok), the processor's model and flags (machine.h).
add_executable(test_host test_host.c)
set_target_properties(test_host PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_definitions(test_host PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(test_host PRIVATE flock::host PkgConfig::CMOCKA m)
set(work ${CMAKE_CURRENT_BINARY_DIR}/work)
add_test(NAME host.unit
  COMMAND sh -c "rm -rf '${work}' && mkdir -p '${work}' && '$<TARGET_FILE:test_host>' '${work}' '${FLOCK_TEST_TINY_TABLE}'")
set_tests_properties(host.unit PROPERTIES LABELS unit FIXTURES_REQUIRED tiny_table)

# Each program with a bad number in an option: one line, exit status 2 (bad_numbers.sh).
set(_programs "")
foreach(_p follower:flock-follower mavlink:flock-mavlink bench:flock-bench inspect:flock-inspect
           flockgen:flockgen keygen:flock-keygen state_publisher:state_publisher forge_flood:forge_flood
           solver_timing:solver_timing table_size_latency:table_size_latency cortexm_count:cortexm_count)
  string(REPLACE ":" ";" _p "${_p}")
  list(GET _p 0 _name)
  list(GET _p 1 _target)
  if(TARGET ${_target})
    list(APPEND _programs "${_name}=$<TARGET_FILE:${_target}>")
  endif()
endforeach()
add_test(NAME host.bad_numbers
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_numbers.sh ${CMAKE_CURRENT_BINARY_DIR}/bad-numbers ${_programs})
set_tests_properties(host.bad_numbers PROPERTIES LABELS unit)

# The house rules' checker (scripts/check-tree.sh): finds a long function and a copied block
# with their places, passes what it must, and the project's tree is clean.
find_program(FLOCK_CTAGS ctags)
if(FLOCK_CTAGS)
  add_test(NAME host.check_tree
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_tree.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/check-tree)
  set_tests_properties(host.check_tree PROPERTIES LABELS unit)
endif()

# --lock-memory of flock-follower and flock-mavlink (host/src/memory.c): memory locked and
# resident while each runs (2 s each on memq://, the bridge in a private network namespace for
# its UDP port), refused with one line and exit 4 under a 64 kB RLIMIT_MEMLOCK (lock_memory.sh)
if(TARGET flock-follower AND TARGET flock-mavlink)
  add_test(NAME host.lock_memory
    COMMAND sh -c "sh '${CMAKE_CURRENT_SOURCE_DIR}/lock_memory.sh' '$<TARGET_FILE:flock-follower>' --id 2 --leader 1 --controller pursuit --allow-unsigned --lcm-url memq:// --max-runtime-s 2 && '${PROJECT_SOURCE_DIR}/scripts/netns.sh' sh '${CMAKE_CURRENT_SOURCE_DIR}/lock_memory.sh' '$<TARGET_FILE:flock-mavlink>' --id 1 --origin 46.5,6.6,380 --udp-listen 127.0.0.1:14550 --lcm-url memq:// --max-runtime-s 2")
  set_tests_properties(host.lock_memory PROPERTIES LABELS unit TIMEOUT 30)
endif()
