# flock-bench: the HIL bench (C++17). Links flock_gen for the aircraft model,
# so the bench flies the same stochastic model the policy was computed for.
# Without the generator (FLOCK_BUILD_GENERATOR=OFF, e.g. on a companion computer that
# only needs flock-follower) the bench is not built.
if(NOT TARGET flock_gen)
  message(STATUS "flock-bench not built: it needs the generator library (FLOCK_BUILD_GENERATOR=ON)")
  return()
endif()
find_package(CLI11 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # the geolocation fusion (analysis.cpp)

# The parts of a run (runner.hpp): scenario, bus, fleet of follower processes, fault
# schedule, step loop; and the analysis of its log. The plausibility checks are the
# follower's (flock_follower_core).
# The wire schemas analysis.cpp checks a message against before LCM's C decoder runs, made
# from the .lcm files (gen_wire_schemas.py).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(_schema_lcm ${PROJECT_SOURCE_DIR}/lcmtypes/flock/bench_info_t.lcm ${PROJECT_SOURCE_DIR}/lcmtypes/flock/bench_info_v1_t.lcm
  ${PROJECT_SOURCE_DIR}/lcmtypes/flock/bench_flock_t.lcm ${PROJECT_SOURCE_DIR}/lcmtypes/flock/bench_event_t.lcm)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/gen/wire_schemas.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/gen
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/gen_wire_schemas.py ${CMAKE_CURRENT_BINARY_DIR}/gen/wire_schemas.h ${_schema_lcm}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_wire_schemas.py ${_schema_lcm}
  COMMENT "wire schemas of the bench messages from lcmtypes/flock/*.lcm"
  VERBATIM)

add_library(flock_bench_lib STATIC scenario.cpp faults.cpp bus.cpp fleet.cpp runner.cpp analysis.cpp
  self_exe.cpp plant.cpp keys.cpp slots.cpp ${CMAKE_CURRENT_BINARY_DIR}/gen/wire_schemas.h)
target_include_directories(flock_bench_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(flock_bench_lib PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(flock_bench_lib PUBLIC flock::runtime flock::host flock::gen flock::lcmtypes flock_follower_core
  flock_signing Eigen3::Eigen)
# The JSBSim plant (plant.hpp): tools/jsbsim/flock_jsbsim.py run by the project's venv python
# (scripts/setup.sh; FLOCK_PYTHON at run time overrides it), from the install tree or this source tree.
set(FLOCK_PYTHON "${PROJECT_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH "Python of the project's venv (scripts/setup.sh)")
set_source_files_properties(plant.cpp PROPERTIES COMPILE_DEFINITIONS
  "FLOCK_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";FLOCK_VENV_PYTHON=\"${FLOCK_PYTHON}\"")
target_compile_options(flock_bench_lib PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror -Wshadow>)

add_executable(flock-bench main.cpp)
target_link_libraries(flock-bench PRIVATE flock_bench_lib CLI11::CLI11)
target_compile_options(flock-bench PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror>)
add_dependencies(flock-bench flock-follower)

# The figure script sits next to the executable (build tree) and in share/flock (install),
# each time with the Python message classes (package flock, for the LCM constants) beside it.
configure_file(plot_run.py ${CMAKE_CURRENT_BINARY_DIR}/flock-bench-plot.py COPYONLY)
flock_lcm_python(flock_bench_python ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(flock-bench flock_bench_python)

if(FLOCK_INSTALL)
  install(TARGETS flock-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES plot_run.py RENAME flock-bench-plot.py DESTINATION ${CMAKE_INSTALL_DATADIR}/flock)
  # The JSBSim plant and its aircraft, laid out as in the source tree (flock_jsbsim.py finds
  # aircraft/ two levels above itself).
  install(FILES ${PROJECT_SOURCE_DIR}/tools/jsbsim/flock_jsbsim.py DESTINATION ${CMAKE_INSTALL_DATADIR}/flock/tools/jsbsim)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/aircraft/zagi DESTINATION ${CMAKE_INSTALL_DATADIR}/flock/aircraft)
  install(DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/flock DESTINATION ${CMAKE_INSTALL_DATADIR}/flock
          FILES_MATCHING PATTERN "*.py")
  install(FILES ${PROJECT_SOURCE_DIR}/docs/man/flock-bench.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
