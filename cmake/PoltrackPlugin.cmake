# poltrack_add_plugin(NAME SOURCES file... REGISTER function...)
#
# Builds the MODULE (shared) library NAME (libNAME.so) of strategies and plants that
# `poltrack run --plugin libNAME.so` or a configuration's `plugins:` list loads.
# The sources are written like the built-in ones (strategies/hold.cpp,
# plants/static_drift.cpp): each REGISTER function is a
#
#   namespace poltrack { void register_something(Registry& r); }
#
# that adds plugins with r.strategies.add(...), r.drifts.add(...), r.targets.add(...)
# (framework/config/registry.hpp). A generated source adds the library's entry
# points (cmake/poltrack_plugin_entry.cpp.in): the version it is built against and a
# register function calling the REGISTER functions in order.
#
# The library links no framework archive: it compiles against poltrack::plugin_api
# (headers, Eigen, Random123, fmt) and its framework symbols resolve at load time
# against the poltrack program, which exports them. Its own symbols are hidden, so
# two plugins (or a plugin and the program) never swap each other's functions.
# Sources may include the plugin layers' headers only (core .. config).
#
# Installed with poltrackConfig.cmake (find_package(poltrack) includes it); the
# build tree includes it too, for in-tree plugins.
include_guard(GLOBAL)

function(poltrack_add_plugin name)
  cmake_parse_arguments(PARSE_ARGV 1 P "" "" "SOURCES;REGISTER")
  if(P_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "poltrack_add_plugin(${name}): unexpected arguments: ${P_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT P_SOURCES)
    message(FATAL_ERROR "poltrack_add_plugin(${name}): give SOURCES")
  endif()
  if(NOT P_REGISTER)
    message(FATAL_ERROR "poltrack_add_plugin(${name}): give REGISTER, the functions "
                        "'void poltrack::NAME(Registry&)' that register the plugin's strategies and plants")
  endif()
  set(POLTRACK_PLUGIN_NAME ${name})
  set(POLTRACK_PLUGIN_DECLARATIONS "")
  set(POLTRACK_PLUGIN_CALLS "")
  foreach(fn IN LISTS P_REGISTER)
    if(NOT fn MATCHES "^[A-Za-z_][A-Za-z0-9_]*$")
      message(FATAL_ERROR "poltrack_add_plugin(${name}): REGISTER '${fn}' is not a function name "
                          "(a function in namespace poltrack)")
    endif()
    string(APPEND POLTRACK_PLUGIN_DECLARATIONS "void ${fn}(Registry& r);\n")
    string(APPEND POLTRACK_PLUGIN_CALLS "  poltrack::${fn}(*r);\n")
  endforeach()
  set(entry ${CMAKE_CURRENT_BINARY_DIR}/${name}_poltrack_entry.cpp)
  configure_file(${CMAKE_CURRENT_FUNCTION_LIST_DIR}/poltrack_plugin_entry.cpp.in ${entry} @ONLY)

  add_library(${name} MODULE ${P_SOURCES} ${entry})
  target_link_libraries(${name} PRIVATE poltrack::plugin_api)
  set_target_properties(${name} PROPERTIES
    CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endfunction()
