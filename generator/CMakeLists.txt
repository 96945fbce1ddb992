# flock generator: library flock_gen (flock::gen) and the CLI flockgen. policy.h5 is read and
# written through policy-files/ (flock::policy_files); HDF5 directly only for roll-data files.
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)

option(FLOCK_GEN_NATIVE "Compile the generator's hot loop for the build machine (-march=native)" ON)

# The table writer on its own (runtime, the HDF5-free half of policy-files, zlib; no HDF5),
# so that the runtime's table tests can link it without the rest of the generator.
add_library(flock_table_writer STATIC src/table_writer.cpp src/table_codec2.cpp)
add_library(flock::table_writer ALIAS flock_table_writer)
set_target_properties(flock_table_writer PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(flock_table_writer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(flock_table_writer PUBLIC flock::runtime PRIVATE flock::policy_files_core ZLIB::ZLIB)
# Codec 2's model (runtime/src/table_codec2.h) is shared with the runtime's reader.
target_include_directories(flock_table_writer PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
target_compile_options(flock_table_writer PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror -Wshadow -Wconversion -Wno-sign-conversion>)

add_library(flock_gen STATIC
  src/config.cpp
  src/roll_data.cpp
  src/kinematics.cpp
  src/samples.cpp
  src/solver.cpp
  src/reference.cpp
  src/policy_file.cpp
  src/horizons.cpp
  src/h5util.cpp
  src/progress.cpp
  src/resources.cpp
  src/sweep.cpp
)
add_library(flock::gen ALIAS flock_gen)
set_target_properties(flock_gen PROPERTIES EXPORT_NAME gen POSITION_INDEPENDENT_CODE ON)
target_include_directories(flock_gen PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(flock_gen PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(flock_gen
  PUBLIC flock::runtime flock::table_writer OpenMP::OpenMP_CXX
  PRIVATE flock::policy_files ${HDF5_C_LIBRARIES} ZLIB::ZLIB tomlplusplus::tomlplusplus)
target_compile_definitions(flock_gen PRIVATE ${HDF5_DEFINITIONS}
)
# No -ffast-math anywhere: the hot loop must round exactly like the runtime's quantizer.
# -fno-trapping-math only lets the compiler if-convert (and so vectorise) the
# comparisons in flock_axis_round(); it changes no result (FP exceptions are not used).
target_compile_options(flock_gen PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror -Wshadow -Wconversion -Wno-sign-conversion -fno-fast-math>
  # clang reports `omp simd` loops it leaves scalar (the portable path under sanitizers).
  $<$<CXX_COMPILER_ID:Clang>:-Wno-pass-failed>)
set_source_files_properties(src/solver.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
if(FLOCK_GEN_NATIVE AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/solver.cpp PROPERTIES COMPILE_OPTIONS "-march=native;-mprefer-vector-width=512;-O3;-fno-trapping-math")
endif()

# flockgen on MPI (docs/generator.md "On a cluster"): AUTO builds it when MPI is found.
# Without it, or run without an MPI launcher, flockgen is the single process it always was.
set(FLOCK_WITH_MPI AUTO CACHE STRING "Build flockgen on MPI: AUTO (when MPI is found), ON, OFF")
set_property(CACHE FLOCK_WITH_MPI PROPERTY STRINGS AUTO ON OFF)
set(FLOCKGEN_MPI OFF)
if(FLOCK_WITH_MPI STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS C)
  set(FLOCKGEN_MPI ON)
elseif(NOT FLOCK_WITH_MPI STREQUAL "OFF")
  find_package(MPI QUIET COMPONENTS C)
  set(FLOCKGEN_MPI ${MPI_C_FOUND})
endif()
set(FLOCKGEN_MPI ${FLOCKGEN_MPI} PARENT_SCOPE)
if(FLOCKGEN_MPI)
  target_sources(flock_gen PRIVATE src/distributed.cpp)
  target_link_libraries(flock_gen PRIVATE MPI::MPI_C)
  target_compile_definitions(flock_gen PUBLIC FLOCKGEN_MPI=1)
  message(STATUS "flockgen: MPI ${MPI_C_VERSION} (mpiexec: ${MPIEXEC_EXECUTABLE})")
endif()

add_executable(flockgen src/main.cpp)
target_link_libraries(flockgen PRIVATE flock::gen flock::policy_files_core flock::host CLI11::CLI11)
target_compile_options(flockgen PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Werror>)

if(FLOCK_INSTALL)
  install(TARGETS flockgen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES ${PROJECT_SOURCE_DIR}/docs/man/flockgen.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
