cmake_minimum_required(VERSION 3.21)
project(flock VERSION 0.1.0 DESCRIPTION "Stochastic optimal flocking for fixed-wing UAVs" LANGUAGES C)

include(GNUInstallDirs)

option(FLOCK_BUILD_GENERATOR "Build the policy generator flockgen (C++17, Eigen, HDF5)" ON)
option(FLOCK_BUILD_TOOLS "Build flock-inspect, flock-follower and flock-bench (LCM, libpng)" ON)
option(FLOCK_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(FLOCK_INSTALL "Generate the install target" ${PROJECT_IS_TOP_LEVEL})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

add_subdirectory(runtime)

if(FLOCK_BUILD_GENERATOR OR FLOCK_BUILD_TOOLS)
  enable_language(CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
endif()
if(FLOCK_BUILD_GENERATOR)
  add_subdirectory(generator)
endif()
if(FLOCK_BUILD_TOOLS)
  add_subdirectory(lcmtypes)
  add_subdirectory(tools)
endif()

if(FLOCK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(FLOCK_INSTALL)
  include(CMakePackageConfigHelpers)
  set(FLOCK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/flock)
  install(EXPORT flockTargets NAMESPACE flock:: DESTINATION ${FLOCK_CMAKE_DIR})
  configure_package_config_file(cmake/flockConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/flockConfig.cmake INSTALL_DESTINATION ${FLOCK_CMAKE_DIR})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/flockConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/flockConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/flockConfigVersion.cmake DESTINATION ${FLOCK_CMAKE_DIR})
  configure_file(cmake/flock.pc.in ${CMAKE_CURRENT_BINARY_DIR}/flock.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/flock.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endif()
