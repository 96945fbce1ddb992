# The Python package flock (python/flock; docs/architecture.md, the layers): every Python program
# of the project. The build adds the modules that are generated, never written by hand, in
# ${FLOCK_PYTHON_BUILD_DIR}/flock (they join the package through its __path__):
#   flock.lcmtypes       the LCM message classes, lcm-gen --python from lcmtypes/flock/*.lcm
#   flock.table_format   the table format's constants, from runtime/include/flock/table_format.h
#   flock.host           the exit codes and LCM channel names of every program, from host/'s
#                        flock/host/exit.h and flock/host/channels.h
#   flock/view/libflock_view_geodetic.so   flock-view's --origin (tools/mavlink/geodetic.c)
# and makes each program's wrapper from the one template flock-tool.in: here for the build
# tree (${FLOCK_PYTHON_BUILD_DIR}/<program>), and for the install tree (bin/<program>, the
# package in share/flock/python).
include(${PROJECT_SOURCE_DIR}/cmake/FlockPython.cmake)

# The message classes: lcm-gen writes package "flock" (the .lcm files' package); it is copied
# to flock/lcmtypes so that it is a part of this package, not a second package named flock.
get_property(_types GLOBAL PROPERTY FLOCK_LCM_TYPES)
set(_gen ${FLOCK_PYTHON_BUILD_DIR}/flock)
set(_lcm "")
set(_py ${_gen}/lcmtypes/__init__.py)
foreach(_t IN LISTS _types)
  list(APPEND _lcm ${PROJECT_SOURCE_DIR}/lcmtypes/flock/${_t}.lcm)
  list(APPEND _py ${_gen}/lcmtypes/${_t}.py)
endforeach()
set(_tmp ${CMAKE_CURRENT_BINARY_DIR}/lcm-gen)
add_custom_command(
  OUTPUT ${_py}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${_tmp} ${_gen}/lcmtypes
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_tmp}
  COMMAND ${LCM_GEN_EXECUTABLE} --python --ppath ${_tmp} ${_lcm}
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${_tmp}/flock ${_gen}/lcmtypes
  DEPENDS ${_lcm}
  COMMENT "lcm-gen --python: flock.lcmtypes"
  VERBATIM)

# flock_c_constants(<module> <prefix> <header>...): flock.<module> from the headers' #defines.
function(flock_c_constants module prefix)
  string(REPLACE ";" "|" _headers "${ARGN}")
  add_custom_command(
    OUTPUT ${_gen}/${module}.py
    COMMAND ${CMAKE_COMMAND} "-DHEADERS=${_headers}" -DBASE=${PROJECT_SOURCE_DIR} -DPREFIX=${prefix} -DOUT=${_gen}/${module}.py
            -P ${CMAKE_CURRENT_SOURCE_DIR}/c_constants.cmake
    DEPENDS ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/c_constants.cmake
    COMMENT "flock.${module} from C headers"
    VERBATIM)
endfunction()
flock_c_constants(table_format FLOCK_TBL_ ${PROJECT_SOURCE_DIR}/runtime/include/flock/table_format.h)
flock_c_constants(host HOST_ ${PROJECT_SOURCE_DIR}/host/include/flock/host/exit.h
                  ${PROJECT_SOURCE_DIR}/host/include/flock/host/channels.h)
add_custom_target(flock_python ALL DEPENDS ${_py} ${_gen}/table_format.py ${_gen}/host.py)

# flock.view's --origin: flock-mavlink's geodetic code as a small shared library in the build
# tree's flock/view (installed: the package's flock/view), found along flock.view's __path__ and
# loaded with ctypes (flock/view/geo.py). Never instrumented: a sanitizer runtime cannot be
# loaded into Python.
add_library(flock_view_geodetic SHARED ${PROJECT_SOURCE_DIR}/tools/mavlink/geodetic.c)
# flock::host for its headers alone (the one pi): none of its code is linked in.
target_include_directories(flock_view_geodetic PRIVATE $<TARGET_PROPERTY:flock::host,INTERFACE_INCLUDE_DIRECTORIES>
                           $<TARGET_PROPERTY:flock::runtime,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(flock_view_geodetic PRIVATE m)
target_compile_options(flock_view_geodetic PRIVATE -fno-sanitize=all)
target_link_options(flock_view_geodetic PRIVATE -fno-sanitize=all)
set_target_properties(flock_view_geodetic PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_gen}/view)
add_dependencies(flock_python flock_view_geodetic)

# name:module of each program; name:module:system for one that needs only the standard library
# and this package, run with the system's python3 (flock-launch: the service's user, a systemd
# DynamicUser=, runs it on the companion computer, where no venv need exist).
set(FLOCK_PYTHON_PROGRAMS
  flock-launch:launch:system
  flock-rollid:rollid
  flock-fit-leader:fit_leader
  flock-jsbsim:jsbsim
  flock-sim-autopilot:sim_autopilot
  flock-bench-plot:bench_plot
  flock-view:view)
set(_exec FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
foreach(_p IN LISTS FLOCK_PYTHON_PROGRAMS)
  string(REPLACE ":" ";" _p "${_p}")
  list(GET _p 0 FLOCK_PROGRAM)
  list(GET _p 1 FLOCK_MODULE)
  set(FLOCK_WRAPPER_PYTHON "${FLOCK_PYTHON}")
  if(_p MATCHES ";system$")
    set(FLOCK_WRAPPER_PYTHON "$(command -v python3)")
  endif()
  set(FLOCK_WRAPPER_PYTHONPATH "${FLOCK_PYTHONPATH}")
  set(FLOCK_WRAPPER_FLOCKGEN "${PROJECT_BINARY_DIR}/generator/flockgen")  # generator/CMakeLists.txt's flockgen
  configure_file(flock-tool.in ${FLOCK_PYTHON_BUILD_DIR}/${FLOCK_PROGRAM} @ONLY ${_exec})
  # installed: the package relative to the wrapper (bin/ -> share/flock/python), wherever the prefix
  file(RELATIVE_PATH _rel "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_DATADIR}/flock/python")
  set(FLOCK_WRAPPER_PYTHONPATH "$here/${_rel}")
  set(FLOCK_WRAPPER_FLOCKGEN "$here/flockgen")  # installed beside the wrapper
  configure_file(flock-tool.in ${CMAKE_CURRENT_BINARY_DIR}/install/${FLOCK_PROGRAM} @ONLY ${_exec})
  set(_man ${PROJECT_SOURCE_DIR}/docs/man/${FLOCK_PROGRAM}.1)
  if(NOT EXISTS ${_man})
    message(FATAL_ERROR "${FLOCK_PROGRAM} has no man page ${_man}")
  endif()
  if(FLOCK_INSTALL)
    install(PROGRAMS ${CMAKE_CURRENT_BINARY_DIR}/install/${FLOCK_PROGRAM} DESTINATION ${CMAKE_INSTALL_BINDIR})
    install(FILES ${_man} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
  endif()
endforeach()

if(FLOCK_INSTALL)
  # The package and its generated modules in one folder; the JSBSim aircraft two levels above
  # it, as in the source tree (flock.jsbsim finds aircraft/ there).
  install(DIRECTORY flock DESTINATION ${CMAKE_INSTALL_DATADIR}/flock/python FILES_MATCHING PATTERN "*.py"
          PATTERN "*.html" PATTERN "*.css" PATTERN "*.js" PATTERN "__pycache__" EXCLUDE)
  install(DIRECTORY ${_gen} DESTINATION ${CMAKE_INSTALL_DATADIR}/flock/python FILES_MATCHING PATTERN "*.py")
  install(TARGETS flock_view_geodetic LIBRARY DESTINATION ${CMAKE_INSTALL_DATADIR}/flock/python/flock/view)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/aircraft/zagi DESTINATION ${CMAKE_INSTALL_DATADIR}/flock/aircraft)
endif()
