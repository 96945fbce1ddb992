# flock-mavlink: the MAVLink bridge to ArduPlane (C99; docs/mavlink.md).
# The MAVLink C library is generated here at build time by mavgen from the message definitions
# of the pinned pymavlink in the project's venv (requirements.txt); nothing generated is
# committed. Without the venv the bridge is not built (scripts/setup.sh makes it).
include(${PROJECT_SOURCE_DIR}/cmake/FlockPython.cmake)
set(FLOCK_MAVLINK_XML "" CACHE FILEPATH "ardupilotmega.xml to generate the MAVLink C code from (default: pymavlink's in the venv)")
if(NOT FLOCK_MAVLINK_XML AND EXISTS "${FLOCK_PYTHON}")
  execute_process(COMMAND ${FLOCK_PYTHON} -c
    "import os, pymavlink; print(os.path.join(os.path.dirname(pymavlink.__file__), 'dialects', 'v20', 'ardupilotmega.xml'))"
    OUTPUT_VARIABLE _xml OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc)
  if(_rc EQUAL 0 AND EXISTS "${_xml}")
    set(FLOCK_MAVLINK_XML "${_xml}")
  endif()
endif()
if(NOT FLOCK_MAVLINK_XML)
  message(STATUS "flock: no pymavlink message definitions (run scripts/setup.sh): flock-mavlink not built")
  return()
endif()
get_filename_component(_xml_dir "${FLOCK_MAVLINK_XML}" DIRECTORY)
file(GLOB _xml_deps "${_xml_dir}/*.xml")
set(_mav_dir ${CMAKE_CURRENT_BINARY_DIR}/mavlink)
add_custom_command(
  OUTPUT ${_mav_dir}/ardupilotmega/mavlink.h
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${_mav_dir}
  COMMAND ${FLOCK_PYTHON} -m pymavlink.tools.mavgen --lang=C --wire-protocol=2.0 --output=${_mav_dir} ${FLOCK_MAVLINK_XML}
  DEPENDS ${_xml_deps}
  COMMENT "mavgen: MAVLink 2 C library (ardupilotmega) from pymavlink"
  VERBATIM)
add_custom_target(flock_mavlink_gen DEPENDS ${_mav_dir}/ardupilotmega/mavlink.h)

set(_warn $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror -Wshadow>)
add_library(flock_bridge_core STATIC bridge_core.c geodetic.c)
add_dependencies(flock_bridge_core flock_mavlink_gen)
set_target_properties(flock_bridge_core PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_include_directories(flock_bridge_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(flock_bridge_core SYSTEM PUBLIC ${_mav_dir})
target_link_libraries(flock_bridge_core PUBLIC flock::lcmtypes flock::host m)
target_compile_options(flock_bridge_core PRIVATE ${_warn})

add_executable(flock-mavlink bridge_main.c)
set_target_properties(flock-mavlink PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(flock-mavlink PRIVATE flock_bridge_core flock_signing flock::host)
target_compile_options(flock-mavlink PRIVATE ${_warn})

if(FLOCK_INSTALL)
  install(TARGETS flock-mavlink RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES ${PROJECT_SOURCE_DIR}/docs/man/flock-mavlink.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
