# `cmake --install` into a scratch prefix (and once more with DESTDIR, as a Debian package build
# does): flock-launch in bin, the units in the systemd unit folder with ExecStart= and FLOCK_BINDIR
# naming the prefix's bin (not the staging folder), the example configuration in share/doc; then
# `systemd-analyze verify` on the installed units. Called by ctest (see tests/CMakeLists.txt).
file(REMOVE_RECURSE "${WORK_DIR}")
function(install_into prefix destdir)
  set(ENV{DESTDIR} "${destdir}")
  execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}"
                  RESULT_VARIABLE rc OUTPUT_QUIET)
  unset(ENV{DESTDIR})
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake --install --prefix ${prefix} (DESTDIR '${destdir}') failed: ${rc}")
  endif()
endfunction()
function(expect_units root prefix)
  foreach(f bin/flock-launch ${UNITDIR}/flock@.service ${UNITDIR}/flock.target share/doc/flock/examples/flock.example.toml
            share/man/man1/flock-launch.1)
    if(NOT EXISTS "${root}${prefix}/${f}")
      message(FATAL_ERROR "not installed: ${root}${prefix}/${f}")
    endif()
  endforeach()
  file(STRINGS "${root}${prefix}/${UNITDIR}/flock@.service" lines REGEX "^(ExecStart|Environment)=")
  set(want "Environment=FLOCK_BINDIR=${prefix}/bin;ExecStart=${prefix}/bin/flock-launch %i --config /etc/flock/flock.toml --lock-memory")
  if(NOT lines STREQUAL want)
    message(FATAL_ERROR "installed flock@.service: want '${want}', has '${lines}'")
  endif()
endfunction()

set(prefix "${WORK_DIR}/prefix")
install_into("${prefix}" "")
expect_units("" "${prefix}")
set(units "${prefix}/${UNITDIR}")
execute_process(COMMAND "${SYSTEMD_ANALYZE}" verify "${units}/flock@follower.service" "${units}/flock@mavlink.service"
                        "${units}/flock.target"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT "${out}${err}" STREQUAL "")
  message(FATAL_ERROR "systemd-analyze verify on the installed units (rc ${rc}):\n${out}${err}")
endif()

install_into("/usr" "${WORK_DIR}/stage")
expect_units("${WORK_DIR}/stage" "/usr")
message(STATUS "installed units verified: ${units}")
