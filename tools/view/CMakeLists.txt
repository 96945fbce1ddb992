# flock-view (python/flock/view): the browser view of the flock's LCM traffic. It runs from the
# build tree: package flock here holds the message classes lcm-gen --python makes and a copy of
# python/flock/view (server, intake, static/), run by the shim flock-view with the project's venv.
flock_lcm_python(flock_view_python ${CMAKE_CURRENT_BINARY_DIR})
file(GLOB_RECURSE _view_sources RELATIVE ${PROJECT_SOURCE_DIR}/python/flock/view CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/python/flock/view/*.py ${PROJECT_SOURCE_DIR}/python/flock/view/static/*)
foreach(_f IN LISTS _view_sources)
  configure_file(${PROJECT_SOURCE_DIR}/python/flock/view/${_f} ${CMAKE_CURRENT_BINARY_DIR}/flock/view/${_f} COPYONLY)
endforeach()
set(FLOCK_VIEW_PACKAGE_DIR "")
configure_file(flock-view.in ${CMAKE_CURRENT_BINARY_DIR}/flock-view @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
# --origin: flock-mavlink's geodetic code as a small shared library next to the package, loaded
# with ctypes (geo.py). Never instrumented: a sanitizer runtime cannot be loaded into Python.
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/mavlink/geodetic.c)
  add_library(flock_view_geodetic SHARED ${PROJECT_SOURCE_DIR}/tools/mavlink/geodetic.c)
  target_link_libraries(flock_view_geodetic PRIVATE m)
  target_compile_options(flock_view_geodetic PRIVATE -fno-sanitize=all)
  target_link_options(flock_view_geodetic PRIVATE -fno-sanitize=all)
  set_target_properties(flock_view_geodetic PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/flock/view)
endif()

# Installed: bin/flock-view (next to flock-bench, which finds it for --view) runs the package
# laid out as in the build tree under share/flock/view.
if(FLOCK_INSTALL)
  set(_share ${CMAKE_INSTALL_DATADIR}/flock/view)
  file(RELATIVE_PATH FLOCK_VIEW_PACKAGE_DIR /${CMAKE_INSTALL_BINDIR} /${_share})
  set(FLOCK_VIEW_PACKAGE_DIR "/${FLOCK_VIEW_PACKAGE_DIR}")
  configure_file(flock-view.in ${CMAKE_CURRENT_BINARY_DIR}/install/flock-view @ONLY)
  install(PROGRAMS ${CMAKE_CURRENT_BINARY_DIR}/install/flock-view DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/flock DESTINATION ${_share}
          FILES_MATCHING PATTERN "*.py" PATTERN "*.html" PATTERN "*.css" PATTERN "*.js" PATTERN "__pycache__" EXCLUDE)
  if(TARGET flock_view_geodetic)
    install(TARGETS flock_view_geodetic LIBRARY DESTINATION ${_share}/flock/view)
  endif()
  install(FILES ${PROJECT_SOURCE_DIR}/docs/man/flock-view.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
