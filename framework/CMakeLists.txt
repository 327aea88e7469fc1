add_library(poltrack_framework STATIC
  config.cpp device.cpp environment.cpp input_error.cpp metrics.cpp output.cpp
  polarimeter.cpp port.cpp recorder.cpp rotation.cpp runner.cpp schema.cpp stats.cpp
  summary.cpp sweep.cpp store.cpp montecarlo.cpp progress.cpp wilcoxon.cpp
  ${CMAKE_BINARY_DIR}/generated/revision.cpp)
add_dependencies(poltrack_framework poltrack_revision)
target_compile_definitions(poltrack_framework PRIVATE POLTRACK_YAML_CPP_VERSION="${yaml-cpp_VERSION}")
target_include_directories(poltrack_framework PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(poltrack_framework PUBLIC Eigen3::Eigen yaml-cpp fmt::fmt
  nlohmann_json::nlohmann_json random123 TBB::tbb SQLite::SQLite3 PRIVATE Boost::headers CLI11::CLI11)
