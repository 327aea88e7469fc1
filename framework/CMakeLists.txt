# The framework in layers, one library each. A layer may use only the layers
# before it in this list, and links only those (framework/README.md):
#   core < format < hardware < stats < loop < config < engine < report
# tests/check_layering.cmake checks the includes against the same order.
set(POLTRACK_LAYERS core format hardware stats loop config engine report)

# The layers a plugin may use (framework/README.md): the poltrack program links them
# whole (app/CMakeLists.txt) so that every symbol of theirs is there for a plugin.
set(POLTRACK_PLUGIN_LAYERS core format hardware stats loop config)
set(POLTRACK_PLUGIN_LAYERS ${POLTRACK_PLUGIN_LAYERS} PARENT_SCOPE)

# poltrack_layer(NAME SOURCES... [USES layers...]): the static library
# poltrack_NAME with the alias poltrack::NAME. A plugin layer is installed: the
# library, exported as poltrack::NAME, and the layer's headers under
# include/poltrack/framework/NAME/, so that includes are spelled from the repository
# root there too. The engine and the report are the program's own: not installed.
function(poltrack_layer name)
  cmake_parse_arguments(PARSE_ARGV 1 L "" "" "SOURCES;USES")
  add_library(poltrack_${name} STATIC ${L_SOURCES})
  add_library(poltrack::${name} ALIAS poltrack_${name})
  set_target_properties(poltrack_${name} PROPERTIES EXPORT_NAME ${name})
  target_compile_features(poltrack_${name} PUBLIC cxx_std_20)  # the headers need C++20, here and installed
  target_include_directories(poltrack_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/poltrack>)
  foreach(dep IN LISTS L_USES)
    target_link_libraries(poltrack_${name} PUBLIC poltrack::${dep})
  endforeach()
  if(name IN_LIST POLTRACK_PLUGIN_LAYERS)
    install(TARGETS poltrack_${name} EXPORT poltrackTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
    file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
    install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/poltrack/framework/${name})
  endif()
endfunction()

foreach(layer IN LISTS POLTRACK_LAYERS)
  add_subdirectory(${layer})
endforeach()

# What a plugin (poltrack_add_plugin, cmake/PoltrackPlugin.cmake) compiles against:
# the framework's headers and the usage requirements of the plugin layers' headers
# (Eigen, Random123, fmt), but none of the framework's archives. A plugin's calls
# into the framework resolve at load time against the poltrack program, which
# exports them; linking the archives into the plugin would give it a second copy
# of the framework and of its statics.
add_library(poltrack_plugin_api INTERFACE)
add_library(poltrack::plugin_api ALIAS poltrack_plugin_api)
set_target_properties(poltrack_plugin_api PROPERTIES EXPORT_NAME plugin_api)
target_include_directories(poltrack_plugin_api INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/poltrack>)
target_link_libraries(poltrack_plugin_api INTERFACE Eigen3::Eigen random123 fmt::fmt)
target_compile_features(poltrack_plugin_api INTERFACE cxx_std_20)
install(TARGETS poltrack_plugin_api EXPORT poltrackTargets)
