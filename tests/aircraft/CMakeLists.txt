# The JSBSim Zagi (aircraft/zagi), its autopilot and the plant (python/flock/jsbsim.py): step responses,
# wind and turbulence, determinism, the stdin/stdout protocol. Pure Python (no C or C++ code),
# so labelled slow: the sanitizer pass skips it.
include(${CMAKE_CURRENT_SOURCE_DIR}/../python.cmake)
flock_python_test(aircraft.jsbsim ${CMAKE_CURRENT_SOURCE_DIR}/test_aircraft.py LABELS "unit;python;slow")
flock_python_test(aircraft.gust_field ${CMAKE_CURRENT_SOURCE_DIR}/test_gust_field.py LABELS "unit;python;slow")
if(EXISTS "${FLOCK_PYTHON}" AND TARGET flock_python)
  add_test(NAME aircraft.plant_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_plant_cli.sh ${FLOCK_PYTHON_BUILD_DIR}/flock-jsbsim)
else()
  add_test(NAME aircraft.plant_cli COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: no Python environment at ${FLOCK_PYTHON} (run scripts/setup.sh)")
endif()
set_tests_properties(aircraft.plant_cli PROPERTIES LABELS "unit;python;slow" TIMEOUT 120 ENVIRONMENT "FLOCK_PYTHON=${FLOCK_PYTHON}"
  SKIP_REGULAR_EXPRESSION "SKIPPED: no Python")
