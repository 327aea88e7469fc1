add_library(poltrack_app STATIC commands.cpp registrations.cpp plugins.cpp starter.cpp option_units.cpp)
target_link_libraries(poltrack_app PUBLIC poltrack::report poltrack::strategies poltrack::plants poltrack::render)
target_link_libraries(poltrack_app PRIVATE TBB::tbb ${CMAKE_DL_LIBS})
target_link_libraries(poltrack_app PUBLIC cereal::cereal)
# The MPI executor (framework/engine/mpi/), when MPI was found: main.cpp and the tests
# see POLTRACK_HAVE_MPI.
if(MPI_CXX_FOUND)
  target_link_libraries(poltrack_app PUBLIC poltrack::engine_mpi)
  target_compile_definitions(poltrack_app PUBLIC POLTRACK_HAVE_MPI=1)
else()
  target_compile_definitions(poltrack_app PUBLIC POLTRACK_HAVE_MPI=0)
endif()

# The program exports its symbols (-rdynamic) and holds every object of the plugin
# layers (core .. config), so a plugin's calls into the framework resolve against it
# when app/plugins.cpp loads the plugin (cmake/PoltrackPlugin.cmake). The layers'
# objects are linked in directly (as a whole archive would be, but once): their
# archives, still on the link line through poltrack_app, then add nothing.
add_executable(poltrack main.cpp)
foreach(layer IN LISTS POLTRACK_PLUGIN_LAYERS)
  target_sources(poltrack PRIVATE $<TARGET_OBJECTS:poltrack_${layer}>)
endforeach()
target_link_libraries(poltrack PRIVATE poltrack_app CLI11::CLI11)
set_target_properties(poltrack PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} ENABLE_EXPORTS ON)
install(TARGETS poltrack EXPORT poltrackTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
