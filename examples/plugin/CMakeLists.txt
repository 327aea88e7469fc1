# An example plugin built out of tree against an installed poltrack:
#
#   cmake --install build --prefix /opt/poltrack            # in poltrack's tree
#   cmake -S examples/plugin -B examples/plugin/build -DCMAKE_PREFIX_PATH=/opt/poltrack
#   cmake --build examples/plugin/build                     # -> build/libpoltrack_example.so
#   /opt/poltrack/bin/poltrack run examples/plugin/example.yaml
cmake_minimum_required(VERSION 3.25)
project(poltrack_example_plugin LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(poltrack 0.1 REQUIRED)

# libpoltrack_example.so: one strategy and one drift plant.
poltrack_add_plugin(poltrack_example
  SOURCES example_dither.cpp example_precession.cpp
  REGISTER register_example_dither register_example_precession)
