# Runtime tests (CMocka, black-box through the public headers).
# flock_runtime_test(NAME SOURCE [LABELS ...]): builds the test as C99 and as C11 and registers both.
function(flock_runtime_test name source)
  foreach(std 99 11)
    add_executable(${name}_c${std} ${source})
    set_target_properties(${name}_c${std} PROPERTIES C_STANDARD ${std} C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
    target_link_libraries(${name}_c${std} PRIVATE flock::runtime PkgConfig::CMOCKA)
    add_test(NAME runtime.${name}.c${std} COMMAND ${name}_c${std})
    set(labels ${ARGN})
    if(NOT labels)
      set(labels unit)
    endif()
    set_tests_properties(runtime.${name}.c${std} PROPERTIES LABELS "${labels}")
  endforeach()
endfunction()

flock_runtime_test(test_model test_model.c)

# The CMake option FLOCK_NO_ERRSTR: a runtime built and installed with it, used from another
# project (find_package and pkg-config), sees the definition and gets "" from flock_strerror().
add_test(NAME runtime.no_errstr
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/no_errstr
          -DGENERATOR=${CMAKE_GENERATOR} "-DC_FLAGS=${CMAKE_C_FLAGS}" "-DLINK_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/no_errstr.cmake)
set_tests_properties(runtime.no_errstr PROPERTIES LABELS unit)

# Policy table tests (C++17 + CMocka): tables are encoded with the generator's table writer
# (target flock::table_writer), read back with the runtime.
if(TARGET flock_table_writer)
  find_package(HDF5 REQUIRED COMPONENTS C)
  find_package(ZLIB REQUIRED)
  add_executable(test_table test_table.cpp)
  set_target_properties(test_table PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  find_package(Threads REQUIRED)
  target_link_libraries(test_table PRIVATE flock::table_writer PkgConfig::CMOCKA ZLIB::ZLIB Threads::Threads)
  add_test(NAME runtime.table COMMAND test_table)
  set_tests_properties(runtime.table PROPERTIES LABELS unit COST 100)

  # Seed corpus writer for tests/fuzz/fuzz_table (run by hand; outputs are committed).
  add_executable(make_table_corpus make_table_corpus.cpp)
  set_target_properties(make_table_corpus PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  target_link_libraries(make_table_corpus PRIVATE flock::table_writer)

  # Golden round trip with the real generator: solve the test presets, pack, compare every
  # state with /F0 (tiny: unit; quick: 15 M states, slow). Also: the table written by solve
  # equals the one written by pack, byte for byte.
  if(TARGET flockgen)
    add_executable(table_h5_roundtrip table_h5_roundtrip.cpp)
    target_include_directories(table_h5_roundtrip PRIVATE ${HDF5_INCLUDE_DIRS})
    target_link_libraries(table_h5_roundtrip PRIVATE flock::runtime ${HDF5_C_LIBRARIES})
    foreach(preset tiny quick)
      set(dir ${CMAKE_CURRENT_BINARY_DIR}/table_${preset})
      add_test(NAME runtime.table.roundtrip.${preset}
        COMMAND sh -c "mkdir -p '${dir}' && '$<TARGET_FILE:flockgen>' --preset ${preset} -q -o '${dir}/policy.h5' && '$<TARGET_FILE:flockgen>' pack -q '${dir}/policy.h5' -o '${dir}/packed.flkt' && cmp '${dir}/policy.flkt' '${dir}/packed.flkt' && '$<TARGET_FILE:table_h5_roundtrip>' '${dir}/policy.h5' '${dir}/policy.flkt'")
    endforeach()
    # The same with codec 2 (edge model + range coder): solve --table-codec 2, pack --codec 2.
    foreach(preset tiny quick)
      set(dir ${CMAKE_CURRENT_BINARY_DIR}/table_${preset}_codec2)
      add_test(NAME runtime.table.roundtrip.${preset}.codec2
        COMMAND sh -c "mkdir -p '${dir}' && '$<TARGET_FILE:flockgen>' --preset ${preset} -q --table-codec 2 -o '${dir}/policy.h5' && '$<TARGET_FILE:flockgen>' pack -q --codec 2 '${dir}/policy.h5' -o '${dir}/packed.flkt' && cmp '${dir}/policy.flkt' '${dir}/packed.flkt' && '$<TARGET_FILE:table_h5_roundtrip>' '${dir}/policy.h5' '${dir}/policy.flkt' 2")
    endforeach()
    set_tests_properties(runtime.table.roundtrip.tiny.codec2 PROPERTIES LABELS "unit;e2e")
    set_tests_properties(runtime.table.roundtrip.quick.codec2 PROPERTIES LABELS "e2e;slow")
    set_tests_properties(runtime.table.roundtrip.tiny PROPERTIES FIXTURES_SETUP table_tiny)
    set_tests_properties(runtime.table.roundtrip.tiny.codec2 PROPERTIES FIXTURES_SETUP table_tiny_codec2)
    # Cortex-M4F instruction counts (benchmarks/cortex-m: the runtime cross-built, run in the Unicorn
    # engine) of the tiny tables: every group's costliest state and 2000 random states stay within
    # the bound of docs/table-format.md ("Lookup cost"); every emulated result equals the host's.
    if(TARGET cortexm_count)
      foreach(variant tiny tiny_codec2)
        add_test(NAME runtime.table.cortexm.${variant}
          COMMAND cortexm_count ${FLOCK_CORTEXM_ELF} ${CMAKE_CURRENT_BINARY_DIR}/table_${variant}/policy.flkt
            --states 2000 --all-groups --check)
        set_tests_properties(runtime.table.cortexm.${variant} PROPERTIES FIXTURES_REQUIRED table_${variant}
          LABELS "unit;e2e" TIMEOUT 300)
      endforeach()
      # The follower's decision core on the M4F (cortexm_count --follower): drift feedback off,
      # smoothed and AR(1), every emulated decision equal to the host follower core's.
      if(TARGET flock_follower_target_elf)
        add_test(NAME runtime.table.cortexm.follower
          COMMAND cortexm_count ${CMAKE_BINARY_DIR}/benchmarks/cortex-m/flock_follower_target.elf
            ${CMAKE_CURRENT_BINARY_DIR}/table_tiny/policy.flkt --follower --states 300)
        set_tests_properties(runtime.table.cortexm.follower PROPERTIES FIXTURES_REQUIRED table_tiny
          LABELS "unit;e2e" TIMEOUT 300)
      endif()
    endif()
    add_test(NAME runtime.table.pack_errors
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/table_pack_errors.sh $<TARGET_FILE:flockgen>
        ${CMAKE_CURRENT_BINARY_DIR}/table_pack_errors)
    set_tests_properties(runtime.table.pack_errors PROPERTIES LABELS "unit;e2e")
    set_tests_properties(runtime.table.roundtrip.tiny PROPERTIES LABELS "unit;e2e")
    set_tests_properties(runtime.table.roundtrip.quick PROPERTIES LABELS "e2e;slow")
  endif()
else()
  message(STATUS "flock: policy table tests skipped (they need the table writer: FLOCK_BUILD_GENERATOR=ON)")
endif()
