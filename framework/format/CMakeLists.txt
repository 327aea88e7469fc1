# What poltrack writes, named once: the files of a results folder, the names it makes
# of labels, sweep points and thresholds, where traces stand, what figures to draw
# of it, and the manifest that says what a run was.
poltrack_layer(format SOURCES columns.cpp file_names.cpp names.cpp trace_path.cpp figure_options.cpp manifest.cpp USES core)
target_link_libraries(poltrack_format PUBLIC nlohmann_json::nlohmann_json)
