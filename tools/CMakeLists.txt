# Tools: flock-follower (node), flock-bench (HIL bench, tools/hil), flock-inspect (table inspector),
# flock-fit-leader (tools/fitleader), flock-view (tools/view, python/flock/view).
# LCM is found in lcmtypes/ (target flock_lcm; generated types flock::lcmtypes).
add_subdirectory(signing)
add_subdirectory(follower)
add_subdirectory(hil)
add_subdirectory(inspect)
add_subdirectory(mavlink)
add_subdirectory(fitleader)
add_subdirectory(view)
