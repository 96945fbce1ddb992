# Tools: flock-follower (node), flock-bench (HIL bench), flock-inspect (table inspector).
# LCM is found in lcmtypes/ (target flock_lcm; generated types flock::lcmtypes).
add_subdirectory(follower)
add_subdirectory(bench)
add_subdirectory(inspect)
