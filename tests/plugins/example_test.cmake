# What CI does with the example plugin (examples/plugin/README.md), as a test:
# install this build into a fresh prefix, configure and build examples/plugin out of
# tree against it (find_package(poltrack) through CMAKE_PREFIX_PATH), then run the
# installed poltrack on examples/plugin/example.yaml with the built plugin and check
# that trials.csv holds the plugin strategy's trials.
#
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... [-DCXX_COMPILER=...]
#         [-DGENERATOR=...] [-DBUILD_TYPE=Release] -P tests/plugins/example_test.cmake
cmake_minimum_required(VERSION 3.25)
foreach(v BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT ${v})
    message(FATAL_ERROR "give -D${v}=...")
  endif()
endforeach()
if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()

function(step what)
  string(TIMESTAMP t0 "%s")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(TIMESTAMP t1 "%s")
  math(EXPR dt "${t1} - ${t0}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "example plugin: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "example plugin: ${what} (${dt} s)")
  set(step_out "${out}" PARENT_SCOPE)
endfunction()

# The example's sources include only the plugin layers' headers (core .. config).
file(GLOB sources "${SOURCE_DIR}/examples/plugin/*.cpp" "${SOURCE_DIR}/examples/plugin/*.hpp")
foreach(f IN LISTS sources)
  file(STRINGS "${f}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
  foreach(line IN LISTS includes)
    if(NOT line MATCHES "\"framework/(core|hardware|stats|loop|config)/[^\"]+\"")
      message(FATAL_ERROR "${f}: '${line}': the example may include only the plugin layers' headers")
    endif()
  endforeach()
endforeach()

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
step("install into ${prefix}" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}" --config ${BUILD_TYPE})
foreach(f bin/poltrack lib/cmake/poltrack/poltrackConfig.cmake lib/cmake/poltrack/poltrackConfigVersion.cmake
          lib/cmake/poltrack/PoltrackPlugin.cmake include/poltrack/framework/core/version.hpp
          include/poltrack/framework/loop/strategy.hpp include/poltrack/framework/config/registry.hpp
          lib/libpoltrack_core.a lib/libpoltrack_config.a)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "example plugin: the install has no ${f}")
  endif()
endforeach()

set(args -S "${SOURCE_DIR}/examples/plugin" -B "${WORK_DIR}/build" "-DCMAKE_PREFIX_PATH=${prefix}"
         -DCMAKE_BUILD_TYPE=${BUILD_TYPE})
if(CXX_COMPILER)
  list(APPEND args "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
endif()
if(GENERATOR)
  list(APPEND args -G "${GENERATOR}")
endif()
step("configure examples/plugin against the install" ${CMAKE_COMMAND} ${args})
step("build examples/plugin" ${CMAKE_COMMAND} --build "${WORK_DIR}/build" -j2)
set(plugin "${WORK_DIR}/build/libpoltrack_example.so")
if(NOT EXISTS "${plugin}")
  message(FATAL_ERROR "example plugin: the build made no ${plugin}")
endif()

# example.yaml names build/libpoltrack_example.so next to itself: run a copy placed
# next to this build.
configure_file("${SOURCE_DIR}/examples/plugin/example.yaml" "${WORK_DIR}/example.yaml" COPYONLY)
step("poltrack run example.yaml" "${prefix}/bin/poltrack" run "${WORK_DIR}/example.yaml" --out "${WORK_DIR}/out" --quiet)
message(STATUS "${step_out}")

file(STRINGS "${WORK_DIR}/out/trials.csv" rows)
list(GET rows 0 header)
string(REPLACE "," ";" columns "${header}")
list(FIND columns strategy_name col)
if(col LESS 0)
  message(FATAL_ERROR "example plugin: trials.csv has no strategy_name column: ${header}")
endif()
set(n 0)
foreach(row IN LISTS rows)
  string(REPLACE "," ";" fields "${row}")
  list(GET fields ${col} name)
  if(name STREQUAL "example_dither")
    math(EXPR n "${n} + 1")
  endif()
endforeach()
if(n EQUAL 0)
  message(FATAL_ERROR "example plugin: trials.csv has no row of example_dither")
endif()
file(READ "${WORK_DIR}/out/manifest.json" manifest)
if(NOT manifest MATCHES "example_precession")
  message(FATAL_ERROR "example plugin: the manifest does not name the drift plant example_precession")
endif()
message(STATUS "example plugin: trials.csv holds ${n} trials of example_dither")
