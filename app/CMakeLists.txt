add_library(poltrack_app STATIC commands.cpp registrations.cpp)
target_link_libraries(poltrack_app PUBLIC poltrack::report poltrack::strategies poltrack::plants poltrack::render)

add_executable(poltrack main.cpp)
target_link_libraries(poltrack PRIVATE poltrack_app CLI11::CLI11)
set_target_properties(poltrack PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
