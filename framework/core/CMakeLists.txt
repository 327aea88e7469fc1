# SOP math and error measures, rotations and the rotation step, random streams.
poltrack_layer(core SOURCES rotation.cpp)
target_link_libraries(poltrack_core PUBLIC Eigen3::Eigen random123)
