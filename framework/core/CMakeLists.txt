# SOP math and error measures, rotations and the rotation step, random streams.
poltrack_layer(core SOURCES rotation.cpp utf8.cpp input_file.cpp temp_file.cpp stop_signal.cpp geodesic.cpp)
target_link_libraries(poltrack_core PUBLIC Eigen3::Eigen random123 fmt::fmt)
# framework/core/version.hpp is generated (cmake/version.hpp.in, root CMakeLists.txt)
# and installed next to the layer's other headers.
target_include_directories(poltrack_core PUBLIC $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>)
install(FILES ${CMAKE_BINARY_DIR}/generated/framework/core/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/poltrack/framework/core)
