# Cortex-M4F instruction counts of the table lookups (README.md here): the runtime cross-built
# for the Cortex-M4F (build-target.sh: arm-none-eabi-gcc) and run in the Unicorn engine
# (libunicorn-dev) by cortexm_count. Used by cortexm-count.sh and by the ctest check
# runtime.table.cortexm.* (tests/runtime/CMakeLists.txt).
find_program(FLOCK_ARM_GCC arm-none-eabi-gcc)
find_library(FLOCK_UNICORN_LIB unicorn)
find_path(FLOCK_UNICORN_INCLUDE unicorn/unicorn.h)
if(FLOCK_ARM_GCC AND FLOCK_UNICORN_LIB AND FLOCK_UNICORN_INCLUDE)
  file(GLOB target_deps ${PROJECT_SOURCE_DIR}/runtime/src/*.c ${PROJECT_SOURCE_DIR}/runtime/src/*.h
    ${PROJECT_SOURCE_DIR}/runtime/include/flock/*.h)
  set(elf ${CMAKE_CURRENT_BINARY_DIR}/flock_target.elf)
  add_custom_command(OUTPUT ${elf}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build-target.sh ${elf}
    DEPENDS ${target_deps} target.c target.ld build-target.sh
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "Cortex-M4F image of the runtime for cortexm_count")
  add_custom_target(flock_target_elf ALL DEPENDS ${elf})
  add_executable(cortexm_count cortexm_count.c)
  set_target_properties(cortexm_count PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
  target_include_directories(cortexm_count PRIVATE ${FLOCK_UNICORN_INCLUDE})
  target_link_libraries(cortexm_count PRIVATE flock::runtime flock::host ${FLOCK_UNICORN_LIB})
  target_compile_options(cortexm_count PRIVATE $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror>)
  add_dependencies(cortexm_count flock_target_elf)
  set(FLOCK_CORTEXM_ELF ${elf} CACHE INTERNAL "Cortex-M4F image for cortexm_count")
  # With the tools: the follower's decision core in a second image (cortexm_count --follower).
  if(TARGET flock_follower_core)
    set(follower_elf ${CMAKE_CURRENT_BINARY_DIR}/flock_follower_target.elf)
    set(gen ${PROJECT_BINARY_DIR}/lcmtypes/gen)
    add_custom_command(OUTPUT ${follower_elf}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build-target.sh ${follower_elf} --follower ${gen}
      DEPENDS ${target_deps} target.c target.ld build-target.sh ${PROJECT_SOURCE_DIR}/tools/follower/follower_core.c
              ${PROJECT_SOURCE_DIR}/tools/follower/follower_core.h
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
      COMMENT "Cortex-M4F image of the runtime and the follower core for cortexm_count --follower")
    add_custom_target(flock_follower_target_elf ALL DEPENDS ${follower_elf})
    add_dependencies(flock_follower_target_elf flock_lcmtypes)
    target_link_libraries(cortexm_count PRIVATE flock_follower_core)
    target_compile_definitions(cortexm_count PRIVATE FLOCK_COUNT_FOLLOWER)
    add_dependencies(cortexm_count flock_follower_target_elf)
  endif()
else()
  message(STATUS "flock: cortexm_count skipped (needs arm-none-eabi-gcc and libunicorn-dev: scripts/setup.sh)")
endif()
