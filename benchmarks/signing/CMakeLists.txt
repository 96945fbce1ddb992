# signing_timing: the cost of signing and verifying a state message; state_publisher: signed
# (or plain) states at a fixed rate for follower-cpu.sh (docs/RESULTS.md, "Signed state").
add_executable(signing_timing signing_timing.c)
set_target_properties(signing_timing PROPERTIES C_STANDARD 99)
target_link_libraries(signing_timing PRIVATE flock_signing flock::host)
target_compile_options(signing_timing PRIVATE $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror>)
add_executable(state_publisher state_publisher.c)
set_target_properties(state_publisher PROPERTIES C_STANDARD 99)
target_link_libraries(state_publisher PRIVATE flock_signing flock::host m)
target_compile_options(state_publisher PRIVATE $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror>)
