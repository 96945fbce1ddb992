# Fuzz targets (libFuzzer + ASan + UBSan, clang only). Built with -DFLOCK_BUILD_FUZZ=ON by
# scripts/fuzz.sh, which runs every executable in ${CMAKE_BINARY_DIR}/fuzz for a bounded time
# with the seed corpus in tests/fuzz/corpus/<name>/.
# To add a target: one line flock_fuzz_target(<name> <source> <libraries...>) below, and
# (optionally) seed files in tests/fuzz/corpus/<name>/.
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FLOCK_BUILD_FUZZ needs clang (libFuzzer); use scripts/fuzz.sh")
endif()
add_custom_target(flock_fuzz_all)
function(flock_fuzz_target name source)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${ARGN})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(flock_fuzz_all ${name})
endfunction()

flock_fuzz_target(fuzz_table fuzz_table.c flock::runtime)
if(TARGET flock_follower_core)
  flock_fuzz_target(fuzz_follower ${PROJECT_SOURCE_DIR}/tests/tools/lcm/fuzz_follower.c flock_follower_core)
endif()
if(TARGET flock_inspect_core)
  flock_fuzz_target(fuzz_inspect ${PROJECT_SOURCE_DIR}/tests/tools/inspect/fuzz_inspect.c flock_inspect_core)
endif()
if(TARGET flock_bench_lib)
  flock_fuzz_target(fuzz_bench_log ${PROJECT_SOURCE_DIR}/tests/tools/lcm/fuzz_bench_log.cpp flock_bench_lib)
endif()
if(TARGET flock_gen)
  flock_fuzz_target(fuzz_gen_config ${PROJECT_SOURCE_DIR}/tests/generator/fuzz_gen_config.cpp flock::gen)
  find_package(HDF5 REQUIRED COMPONENTS C)
  flock_fuzz_target(fuzz_gen_roll ${PROJECT_SOURCE_DIR}/tests/generator/fuzz_gen_roll.cpp flock::gen ${HDF5_C_LIBRARIES})
  target_include_directories(fuzz_gen_roll PRIVATE ${HDF5_INCLUDE_DIRS})
endif()
