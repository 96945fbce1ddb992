# table_size_latency: policy table size and latency (docs/RESULTS.md, "Policy table"). Not a test;
# run benchmarks/table/table-size-latency.sh (or build/.../benchmarks/table/table_size_latency POLICY_H5).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZMA REQUIRED IMPORTED_TARGET liblzma)
find_package(ZLIB REQUIRED)
add_executable(table_size_latency table_size_latency.cpp)
# Only public headers: codec 2's model is reached through the table writer's API.
target_link_libraries(table_size_latency PRIVATE flock::gen flock::host PkgConfig::LZMA ZLIB::ZLIB)
target_compile_options(table_size_latency PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror -Wconversion>)
