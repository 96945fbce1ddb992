# bench_table: policy table size and latency (docs/RESULTS.md, "Policy table"). Not a test;
# run benchmarks/table/bench-table.sh (or build/.../benchmarks/table/bench_table POLICY_H5).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZMA REQUIRED IMPORTED_TARGET liblzma)
find_package(ZLIB REQUIRED)
add_executable(bench_table bench_table.cpp)
# Only public headers: codec 2's model is reached through the table writer's API.
target_link_libraries(bench_table PRIVATE flock::gen PkgConfig::LZMA ZLIB::ZLIB)
target_compile_options(bench_table PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror -Wconversion>)
