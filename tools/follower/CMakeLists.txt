# flock-follower: the follower node (runtime + LCM only, C99).
add_library(flock_follower_core STATIC follower_core.c)
set_target_properties(flock_follower_core PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_include_directories(flock_follower_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flock_follower_core PUBLIC flock::runtime flock::lcmtypes)
target_compile_options(flock_follower_core PRIVATE
  $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror -Wshadow -Wdouble-promotion>)

# The authentication gate (signed state, docs/security.md): apart from the core, which
# stays free of crypto.
add_library(flock_follower_auth STATIC follower_auth.c)
set_target_properties(flock_follower_auth PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_include_directories(flock_follower_auth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flock_follower_auth PUBLIC flock_follower_core flock_signing)
target_compile_options(flock_follower_auth PRIVATE
  $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror -Wshadow>)

add_executable(flock-follower follower_main.c)
set_target_properties(flock-follower PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(flock-follower PRIVATE flock_follower_core flock_follower_auth flock::host)
target_compile_options(flock-follower PRIVATE
  $<$<C_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror -Wshadow>)

if(FLOCK_INSTALL)
  install(TARGETS flock-follower RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES ${PROJECT_SOURCE_DIR}/docs/man/flock-follower.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
