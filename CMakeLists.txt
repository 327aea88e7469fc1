cmake_minimum_required(VERSION 3.25)
project(poltrack VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(POLTRACK_TESTS "Build the test suite" ON)
option(POLTRACK_BENCH "Build the benchmarks (bench/)" ON)
option(POLTRACK_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(POLTRACK_UNITY "Build the libraries and the program as unity translation units (faster full builds; OFF for quicker rebuilds of one file)" ON)

find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(yaml-cpp REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(fmt REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(Boost 1.74 REQUIRED CONFIG)
find_package(TBB REQUIRED CONFIG)
find_package(SQLite3 REQUIRED)
find_package(NLopt REQUIRED CONFIG)
# A misspelled component is only a warning: keep REQUIRED.
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS cvode nvecserial sunnonlinsolfixedpoint)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOTCXX REQUIRED IMPORTED_TARGET plplot-c++ plplot)
find_package(PNG REQUIRED)
find_package(cereal REQUIRED CONFIG)
# Optional: `poltrack run` across MPI ranks (framework/engine/mpi/) when MPI is there.
option(POLTRACK_MPI "Build the MPI executor when CMake finds MPI" ON)
if(POLTRACK_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only (the C++ bindings are deprecated)
  find_package(MPI COMPONENTS CXX)
endif()
find_package(Freetype REQUIRED)

find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
add_library(random123 INTERFACE)
# Exported as poltrack::random123; an installed poltrackConfig.cmake finds the
# headers again (cmake/poltrackConfig.cmake.in), so the package stays relocatable.
target_include_directories(random123 SYSTEM INTERFACE $<BUILD_INTERFACE:${RANDOM123_INCLUDE_DIR}>)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The version a plugin is built against and must match at load time (app/plugins.cpp):
# the project version plus an ABI tag. Bump the tag whenever a header of the plugin
# layers (core .. config) changes in a way that breaks plugins built before.
set(POLTRACK_PLUGIN_ABI_TAG "abi5")
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in
               ${CMAKE_BINARY_DIR}/generated/framework/core/version.hpp @ONLY)

add_compile_options(-Wall -Wextra -Wpedantic)
if(POLTRACK_WERROR)
  add_compile_options(-Werror)
endif()
# g++ 12 reports std::variant/std::string internals inlined at -O2 as array-bounds,
# restrict and maybe-uninitialized problems that are not there (GCC bugs 105329, 105651).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-array-bounds -Wno-restrict -Wno-maybe-uninitialized)
endif()
# Sanitizer builds (CI runs the suite under address,undefined and the threading tests
# under thread; setup.sh sanitize): every target, libraries included, is instrumented.
set(POLTRACK_SANITIZE "" CACHE STRING "Sanitizers for the whole build: address,undefined or thread (empty: none)")
if(POLTRACK_SANITIZE)
  add_compile_options(-fsanitize=${POLTRACK_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${POLTRACK_SANITIZE})
endif()
# libFuzzer targets (tests/fuzz/, clang only): everything is built with the sanitizers
# and libFuzzer's coverage instrumentation; the fuzz targets add libFuzzer's main.
option(POLTRACK_FUZZ "Build the libFuzzer targets of tests/fuzz/ (clang)" OFF)
if(POLTRACK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "POLTRACK_FUZZ needs clang (CXX=clang++-14), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The git revision goes into every manifest; regenerate it on every build so it
# never goes stale between configures.
add_custom_target(poltrack_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DOUTPUT=${CMAKE_BINARY_DIR}/generated/revision.cpp
          -P ${CMAKE_SOURCE_DIR}/cmake/revision.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/revision.cpp
  COMMENT "Recording git revision")

# The libraries and the program are built as unity translation units (8 sources
# each): their sources share most headers, and a from-scratch build on 2 cores takes
# about 3 minutes less. Tests, benchmarks and fuzz targets compile file by file.
set(CMAKE_UNITY_BUILD ${POLTRACK_UNITY})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
add_subdirectory(framework)
# poltrack_add_plugin(): a shared library of strategies and plants (also installed).
include(${PROJECT_SOURCE_DIR}/cmake/PoltrackPlugin.cmake)
add_subdirectory(plants)
add_subdirectory(strategies)
add_subdirectory(render)
add_subdirectory(app)
set(CMAKE_UNITY_BUILD OFF)
if(POLTRACK_BENCH)
  add_subdirectory(bench)
endif()

# The installed package: the plugin API's headers and libraries, the poltrack program and
# poltrackConfig.cmake with the poltrack:: targets and poltrack_add_plugin().
set(POLTRACK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/poltrack)
install(TARGETS random123 EXPORT poltrackTargets)
install(EXPORT poltrackTargets NAMESPACE poltrack:: DESTINATION ${POLTRACK_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/poltrackConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/poltrackConfig.cmake
                              INSTALL_DESTINATION ${POLTRACK_CMAKE_DIR})
# Plugins must match the program's version exactly (the loader checks); a request for
# 0.1 finds any 0.1.x package.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/poltrackConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/poltrackConfig.cmake ${CMAKE_BINARY_DIR}/poltrackConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/PoltrackPlugin.cmake ${PROJECT_SOURCE_DIR}/cmake/poltrack_plugin_entry.cpp.in
        DESTINATION ${POLTRACK_CMAKE_DIR})

if(POLTRACK_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(POLTRACK_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
