# Builds the runtime alone with -DFLOCK_NO_ERRSTR=ON, installs it into a scratch prefix, then
# builds and runs tests/runtime/no_errstr against it (find_package and pkg-config). Called by
# ctest (tests/runtime/CMakeLists.txt) with ROOT, WORK_DIR, GENERATOR, C_FLAGS, LINK_FLAGS.
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed: ${rc}")
  endif()
endfunction()
run("configuring the runtime with FLOCK_NO_ERRSTR=ON"
  "${CMAKE_COMMAND}" -S "${ROOT}" -B "${WORK_DIR}/runtime" -G "${GENERATOR}" -DCMAKE_BUILD_TYPE=Release
  -DFLOCK_NO_ERRSTR=ON -DFLOCK_BUILD_GENERATOR=OFF -DFLOCK_BUILD_TOOLS=OFF -DFLOCK_BUILD_TESTS=OFF
  -DFLOCK_INSTALL=ON "-DCMAKE_C_FLAGS=${C_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINK_FLAGS}")
run("building the runtime" "${CMAKE_COMMAND}" --build "${WORK_DIR}/runtime")
run("installing the runtime" "${CMAKE_COMMAND}" --install "${WORK_DIR}/runtime" --prefix "${prefix}")
set(ENV{PKG_CONFIG_PATH} "${prefix}/lib/pkgconfig")
run("configuring the user"
  "${CMAKE_COMMAND}" -S "${ROOT}/tests/runtime/no_errstr" -B "${WORK_DIR}/user" -G "${GENERATOR}"
  "-DCMAKE_PREFIX_PATH=${prefix}" "-DCMAKE_C_FLAGS=${C_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINK_FLAGS}")
run("building the user" "${CMAKE_COMMAND}" --build "${WORK_DIR}/user")
run("no_errstr (find_package)" "${WORK_DIR}/user/no_errstr")
run("no_errstr_pc (pkg-config)" "${WORK_DIR}/user/no_errstr_pc")
