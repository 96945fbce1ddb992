# Generator tests: library unit tests, the Bellman audit (flockgen run as a
# process, backup recomputed from the written policy.h5) and CLI behaviour.
# TIMEOUT: at least 8 times a test's time under ASan on 2 idle cores (a loaded machine stretches
# these CPU-bound solves 4-8 times at load 12-14 on 2 cores); COST: tests/CMakeLists.txt.
add_executable(test_gen_unit test_gen_unit.cpp)
target_link_libraries(test_gen_unit PRIVATE flock::gen)
add_test(NAME gen_unit COMMAND test_gen_unit WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(gen_unit PROPERTIES LABELS unit TIMEOUT 600 COST 50)

# The merged kernel against the reference kernel: whole tiny solves (V0, F0 up to ties,
# thread counts), quick slices, the read counter against an independent count.
add_executable(test_gen_kernel test_gen_kernel.cpp)
target_link_libraries(test_gen_kernel PRIVATE flock::gen)
foreach(part solves slices count)
  add_test(NAME gen_kernel.${part} COMMAND test_gen_kernel ${part})
  set_tests_properties(gen_kernel.${part} PROPERTIES LABELS unit TIMEOUT 600)
endforeach()
set_tests_properties(gen_kernel.solves PROPERTIES COST 40)

add_executable(test_bellman_audit test_bellman_audit.cpp)
target_link_libraries(test_bellman_audit PRIVATE flock::gen)
add_test(NAME gen_bellman_audit COMMAND test_bellman_audit $<TARGET_FILE:flockgen> ${CMAKE_CURRENT_BINARY_DIR} micro 3000)
set_tests_properties(gen_bellman_audit PROPERTIES LABELS unit TIMEOUT 300)
# The same audit of the reference kernel (the default is the merged one).
add_test(NAME gen_bellman_audit.reference COMMAND test_bellman_audit $<TARGET_FILE:flockgen> ${CMAKE_CURRENT_BINARY_DIR}
         micro 3000 - "--kernel reference")
set_tests_properties(gen_bellman_audit.reference PROPERTIES LABELS unit TIMEOUT 300)
# The same audit with a non-uniform per-command leader model (leader.command_transitions).
add_test(NAME gen_bellman_audit_leader COMMAND test_bellman_audit $<TARGET_FILE:flockgen> ${CMAKE_CURRENT_BINARY_DIR}
         micro 3000 ${CMAKE_CURRENT_SOURCE_DIR}/leader_rows.toml)
set_tests_properties(gen_bellman_audit_leader PROPERTIES LABELS unit TIMEOUT 300)
add_test(NAME gen_leader_model COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_leader_model.sh $<TARGET_FILE:flockgen>
         ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(gen_leader_model PROPERTIES LABELS unit TIMEOUT 600 COST 30)
# The same audit with a relative drift in the samples (dynamics.drift_sigma_m, docs/model.md).
add_test(NAME gen_bellman_audit.drift COMMAND test_bellman_audit $<TARGET_FILE:flockgen> ${CMAKE_CURRENT_BINARY_DIR}
         micro 3000 - "--set dynamics.drift_sigma_m=3")
set_tests_properties(gen_bellman_audit.drift PROPERTIES LABELS unit TIMEOUT 300)
# The audit of a policy.h5 solved beforehand (--file: how a study's own table is audited, docs/RESULTS.md).
add_test(NAME gen_bellman_audit.file
         COMMAND sh -c "'$<TARGET_FILE:flockgen>' --preset tiny --seed 11 -q --set dynamics.drift_sigma_m=1.14 \
--set dynamics.airspeed_sigma_mps=0.4 -o '${CMAKE_CURRENT_BINARY_DIR}/audit_file.h5' && \
'$<TARGET_FILE:test_bellman_audit>' --file '${CMAKE_CURRENT_BINARY_DIR}/audit_file.h5' 3000")
set_tests_properties(gen_bellman_audit.file PROPERTIES LABELS unit TIMEOUT 300)
# The same audit with a slot cost (docs/model.md, "The cost"): a slot at 120 deg, 80 wide.
add_test(NAME gen_bellman_audit.slot
         COMMAND test_bellman_audit $<TARGET_FILE:flockgen> ${CMAKE_CURRENT_BINARY_DIR} micro 3000 - - 120 80)
set_tests_properties(gen_bellman_audit.slot PROPERTIES LABELS unit TIMEOUT 300)
# The audit of the average-cost stationary policy (its last two iterates, docs/model.md
# "The stationary policy") under the same per-command leader model.
add_test(NAME gen_bellman_audit_average COMMAND test_bellman_audit $<TARGET_FILE:flockgen> ${CMAKE_CURRENT_BINARY_DIR}
         micro 3000 ${CMAKE_CURRENT_SOURCE_DIR}/leader_rows.toml "--solver average --samples 20 --set solver.tolerance_m=0.5")
set_tests_properties(gen_bellman_audit_average PROPERTIES LABELS unit TIMEOUT 600 COST 40)

add_test(NAME gen_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:flockgen> ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(gen_cli PROPERTIES LABELS e2e TIMEOUT 600 COST 40)

# --horizons: one solve, one policy.h5 and table per K, equal to separate solves.
add_test(NAME gen_horizons COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_horizons.sh $<TARGET_FILE:flockgen> ${CMAKE_CURRENT_BINARY_DIR}
         $<$<TARGET_EXISTS:flock-inspect>:$<TARGET_FILE:flock-inspect>>)
set_tests_properties(gen_horizons PROPERTIES LABELS e2e TIMEOUT 900 COST 60)  # 471 s under ASan at load 12-14

# solver_timing --floor-only, where the benchmarks are built (benchmarks/generator).
if(TARGET solver_timing)
  add_test(NAME gen_solver_timing COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_solver_timing.sh
    $<TARGET_FILE:solver_timing> ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(gen_solver_timing PROPERTIES LABELS e2e TIMEOUT 120)
endif()

# Concurrent `flockgen pack` of one policy to one path (the atomic file writer of policy-files):
# every one succeeds, a valid table and no temporary file are left.
add_test(NAME gen_pack_concurrent
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_pack_concurrent.sh $<TARGET_FILE:flockgen>
    ${CMAKE_CURRENT_BINARY_DIR}/pack_concurrent)
set_tests_properties(gen_pack_concurrent PROPERTIES LABELS "unit;e2e" TIMEOUT 300)

# flockgen on MPI, 2 and 3 ranks on this machine (--oversubscribe): bit identity with the single
# process, a failing rank, config errors once, a sweep. Under the sanitizers (scripts/test.sh) they
# run without LeakSanitizer: Open MPI's plugins, dlopen()ed and unloaded again by MPI_Finalize,
# leave allocations of their own that LeakSanitizer reports from an "<unknown module>", which no
# suppression by library can name. ASan and UBSan still check every access; flockgen's own leaks
# are checked by the single-process tests, which run the same Solver::backup_slices.
if(FLOCKGEN_MPI AND MPIEXEC_EXECUTABLE)
  foreach(np 2 3)
    add_test(NAME gen_mpi_np${np} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi.sh $<TARGET_FILE:flockgen>
      ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/mpi_np${np} ${np})
    # alone (RUN_SERIAL): ctest -j starts them when nothing else runs, in practice at the end
    set_tests_properties(gen_mpi_np${np} PROPERTIES LABELS "e2e;mpi" TIMEOUT 600 RUN_SERIAL ON)
    if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=address")
      set_tests_properties(gen_mpi_np${np} PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
    endif()
  endforeach()
endif()
