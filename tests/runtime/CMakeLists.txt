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
