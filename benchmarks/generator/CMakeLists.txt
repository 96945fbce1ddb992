# solver_timing: paper-preset solve + vectorised gather floor + speed-up over
# the plain per-state backup. Run through benchmarks/generator/run_paper.sh.
add_executable(solver_timing solver_timing.cpp floor.cpp)
target_link_libraries(solver_timing PRIVATE flock::gen flock::host)
target_compile_options(solver_timing PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror>)
# The floor loop gets the same code-generation flags as the solver's hot loop.
set_source_files_properties(floor.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
if(FLOCK_GEN_NATIVE AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(floor.cpp PROPERTIES COMPILE_OPTIONS "-march=native;-mprefer-vector-width=512;-O3;-fno-trapping-math")
endif()
