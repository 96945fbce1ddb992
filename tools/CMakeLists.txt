# The programs in C and C++ (each shares code with the others only through host/ and the Python
# package; docs/architecture.md):
#   signing/    flock_signing, the signed-state library
#   keygen/     flock-keygen, keys for signed state
#   follower/   flock-follower, the follower node
#   bench/      flock-bench, the hardware-in-the-loop bench
#   inspect/    flock-inspect, the table inspector
#   mavlink/    flock-mavlink, the MAVLink bridge to ArduPlane (needs the venv's pymavlink), and
#               mavlink/systemd: the systemd units and the example configuration
# The Python programs (flock-launch, flock-jsbsim, flock-rollid, flock-fit-leader,
# flock-sim-autopilot, flock-bench-plot, flock-view) are the package in python/.
# LCM is found in lcmtypes/ (target flock_lcm; generated types flock::lcmtypes).
add_subdirectory(signing)
add_subdirectory(keygen)
add_subdirectory(follower)
add_subdirectory(bench)
add_subdirectory(inspect)
add_subdirectory(mavlink)
add_subdirectory(mavlink/systemd)   # the systemd units (which run flock-launch), the example configuration
