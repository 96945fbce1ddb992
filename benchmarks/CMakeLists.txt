# Performance benchmarks (not tests; each has a script beside it that prints its figures).
#   generator/  solver_timing: paper-preset solve, gather floor, speed-up over the plain backup
#   table/      table_size_latency: policy table size and lookup latency
#   cortex-m/   cortexm_count: Cortex-M4F instruction counts of the table lookups (Unicorn)
#   signing/    signing_timing: sign and verify time per state message; follower-cpu.sh,
#               replay-lease.sh (the replay state's writes and CPU, lease against none)
#   soak/       soak.py: the followers for an hour of simulated flight with faults; forge_flood;
#               chain.py: bridge, simulated autopilot and follower in real time with link faults
# inspect/ and flight/ are scripts over the tools (flock-inspect, flock-bench).
add_subdirectory(generator)
add_subdirectory(table)
add_subdirectory(cortex-m)
if(TARGET flock_signing)
  add_subdirectory(signing)
  add_subdirectory(soak)
endif()
