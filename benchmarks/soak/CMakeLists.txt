# forge_flood: the forged-state burst of the soak (benchmarks/soak/soak.py).
add_executable(forge_flood forge_flood.c)
set_target_properties(forge_flood PROPERTIES C_STANDARD 99)
target_link_libraries(forge_flood PRIVATE flock_signing flock::host)
target_compile_options(forge_flood PRIVATE $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror>)
