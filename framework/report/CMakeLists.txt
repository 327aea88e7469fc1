# Summaries and paired comparisons, CSV exports, the manifest.
poltrack_layer(report SOURCES summary.cpp output.cpp USES engine)
target_compile_definitions(poltrack_report PRIVATE POLTRACK_YAML_CPP_VERSION="${yaml-cpp_VERSION}")
target_link_libraries(poltrack_report PRIVATE Boost::headers CLI11::CLI11 TBB::tbb SQLite::SQLite3)
