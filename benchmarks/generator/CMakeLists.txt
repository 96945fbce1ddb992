# flockgen-bench: paper-preset solve + vectorised gather floor + speed-up over
# the plain per-state backup. Run through benchmarks/generator/run_paper.sh.
add_executable(flockgen-bench bench_generator.cpp floor.cpp)
target_link_libraries(flockgen-bench PRIVATE flock::gen)
target_compile_options(flockgen-bench PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror>)
# The floor loop gets the same code-generation flags as the solver's hot loop.
set_source_files_properties(floor.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
if(FLOCK_GEN_NATIVE AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(floor.cpp PROPERTIES COMPILE_OPTIONS "-march=native;-mprefer-vector-width=512;-O3;-fno-trapping-math")
endif()
