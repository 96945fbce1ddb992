# Tools in C and C++: flock-keygen (tools/signing), flock-follower (node), flock-bench (HIL bench,
# tools/hil), flock-inspect (table inspector), flock-mavlink (tools/mavlink). The Python programs
# are in python/ (flock-view among them: python/flock/view).
# LCM is found in lcmtypes/ (target flock_lcm; generated types flock::lcmtypes).
add_subdirectory(signing)
add_subdirectory(follower)
add_subdirectory(hil)
add_subdirectory(inspect)
add_subdirectory(mavlink)
add_subdirectory(mavlink/systemd)   # flock-launch, the systemd units, the example configuration
