# The JSBSim Zagi (aircraft/zagi), its autopilot and the plant (tools/jsbsim): step responses,
# wind and turbulence, determinism, the stdin/stdout protocol. Pure Python (no C or C++ code),
# so labelled slow: the sanitizer pass skips it.
include(${CMAKE_CURRENT_SOURCE_DIR}/../python.cmake)
flock_python_test(aircraft.jsbsim ${CMAKE_CURRENT_SOURCE_DIR}/test_aircraft.py LABELS "unit;python;slow")
