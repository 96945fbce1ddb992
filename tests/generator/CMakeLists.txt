# Generator tests: library unit tests, the Bellman audit (flockgen run as a
# process, backup recomputed from the written policy.h5) and CLI behaviour.
add_executable(test_gen_unit test_gen_unit.cpp)
target_link_libraries(test_gen_unit PRIVATE flock::gen)
add_test(NAME gen_unit COMMAND test_gen_unit WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(gen_unit PROPERTIES LABELS unit TIMEOUT 300)

add_executable(test_bellman_audit test_bellman_audit.cpp)
target_link_libraries(test_bellman_audit PRIVATE flock::gen)
add_test(NAME gen_bellman_audit COMMAND test_bellman_audit $<TARGET_FILE:flockgen> ${CMAKE_CURRENT_BINARY_DIR} tiny 3000)
set_tests_properties(gen_bellman_audit PROPERTIES LABELS unit TIMEOUT 300)
# The same audit with a slot cost (docs/model.md, "The cost"): a slot at 120 deg, 80 wide.
add_test(NAME gen_bellman_audit.slot
         COMMAND test_bellman_audit $<TARGET_FILE:flockgen> ${CMAKE_CURRENT_BINARY_DIR} tiny 3000 120 80)
set_tests_properties(gen_bellman_audit.slot PROPERTIES LABELS unit TIMEOUT 300)

add_test(NAME gen_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:flockgen> ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(gen_cli PROPERTIES LABELS e2e TIMEOUT 300)

# flockgen-bench --floor-only, where the benchmarks are built (benchmarks/generator).
if(TARGET flockgen-bench)
  add_test(NAME gen_bench_floor COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bench_floor.sh
    $<TARGET_FILE:flockgen-bench> ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(gen_bench_floor PROPERTIES LABELS e2e TIMEOUT 120)
endif()

# Concurrent `flockgen pack` of one policy to one path (the atomic file writer of policy-files):
# every one succeeds, a valid table and no temporary file are left.
add_test(NAME gen_pack_concurrent
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_pack_concurrent.sh $<TARGET_FILE:flockgen>
    ${CMAKE_CURRENT_BINARY_DIR}/pack_concurrent)
set_tests_properties(gen_pack_concurrent PROPERTIES LABELS "unit;e2e" TIMEOUT 300)
