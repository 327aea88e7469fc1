# The framework in layers, one library each. A layer may use only the layers
# before it in this list, and links only those (framework/README.md):
#   core < hardware < stats < loop < config < engine < report
# tests/check_layering.cmake checks the includes against the same order.
set(POLTRACK_LAYERS core hardware stats loop config engine report)

# poltrack_layer(NAME SOURCES... [USES layers...]): the static library
# poltrack_NAME with the alias poltrack::NAME.
function(poltrack_layer name)
  cmake_parse_arguments(PARSE_ARGV 1 L "" "" "SOURCES;USES")
  add_library(poltrack_${name} STATIC ${L_SOURCES})
  add_library(poltrack::${name} ALIAS poltrack_${name})
  target_include_directories(poltrack_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  foreach(dep IN LISTS L_USES)
    target_link_libraries(poltrack_${name} PUBLIC poltrack::${dep})
  endforeach()
endfunction()

foreach(layer IN LISTS POLTRACK_LAYERS)
  add_subdirectory(${layer})
endforeach()
