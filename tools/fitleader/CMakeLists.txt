# flock-fit-leader: the leader's command chain from logs (Python, the project's .venv; LCM's
# Python EventLog). The script runs from the build tree, next to the Python message classes
# that lcm-gen --python makes here; flock-rollid's DataFlash and CSV readers come from
# tools/rollid in the source tree.
flock_lcm_python(flock_fit_leader_python ${CMAKE_CURRENT_BINARY_DIR})
configure_file(flock_fit_leader.py ${CMAKE_CURRENT_BINARY_DIR}/flock_fit_leader.py COPYONLY)
configure_file(flock-fit-leader.in ${CMAKE_CURRENT_BINARY_DIR}/flock-fit-leader @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
