# The companion computer's service (docs/mavlink.md, "Running as a service"): the systemd units
# and the example configuration (flock-launch, the Python module flock.launch, is installed with
# the package's programs: python/CMakeLists.txt). The units' paths follow the install prefix: they
# are written at install time, so that `cmake --install --prefix P` gives P/bin/flock-launch.
set(FLOCK_SYSTEMD_UNITDIR "lib/systemd/system" CACHE STRING
    "systemd system unit folder, relative to the install prefix or absolute (Debian: /lib/systemd/system)")
if(NOT FLOCK_INSTALL)
  return()
endif()
install(FILES ${PROJECT_SOURCE_DIR}/tools/mavlink/flock.example.toml DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
install(CODE "
  set(_bindir \"${CMAKE_INSTALL_BINDIR}\")
  set(_unitdir \"${FLOCK_SYSTEMD_UNITDIR}\")
  foreach(_d _bindir _unitdir)
    if(NOT IS_ABSOLUTE \"\${\${_d}}\")
      set(\${_d} \"\${CMAKE_INSTALL_PREFIX}/\${\${_d}}\")
    endif()
  endforeach()
  set(FLOCK_BINDIR \"\${_bindir}\")
  # one folder per destination, so that installs into two prefixes at once do not mix
  string(MD5 _h \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}\")
  set(_unit \"${CMAKE_CURRENT_BINARY_DIR}/units-\${_h}/flock@.service\")
  configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/flock@.service.in\" \"\${_unit}\" @ONLY)
  file(INSTALL \"\${_unit}\" \"${CMAKE_CURRENT_SOURCE_DIR}/flock.target\"
       DESTINATION \"\${_unitdir}\" FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
")
