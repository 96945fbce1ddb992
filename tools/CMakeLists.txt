# The programs (each shares code with the others only through host/ and the Python package;
# docs/architecture.md):
#   signing/    flock-keygen (keys for signed state) and flock_signing, the signed-state library
#   follower/   flock-follower, the follower node
#   hil/        flock-bench, the hardware-in-the-loop bench
#   inspect/    flock-inspect, the table inspector
#   mavlink/    flock-mavlink, the MAVLink bridge to ArduPlane (needs the venv's pymavlink)
#   fitleader/  flock-fit-leader, the leader's command chain from logs (Python)
# and, run from the source tree with the project's .venv (not built here): jsbsim/ flock-jsbsim
# (the JSBSim plant of flock-bench --plant jsbsim), rollid/ flock-rollid (roll-response
# identification), sim-autopilot/ flock-sim-autopilot (a simulated ArduPlane).
# LCM is found in lcmtypes/ (target flock_lcm; generated types flock::lcmtypes).
add_subdirectory(signing)
add_subdirectory(follower)
add_subdirectory(hil)
add_subdirectory(inspect)
add_subdirectory(mavlink)
add_subdirectory(fitleader)
