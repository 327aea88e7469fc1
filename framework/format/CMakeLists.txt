# What poltrack writes, named once: the files of a results folder, the names it makes
# of labels, sweep points and thresholds, and where traces stand.
poltrack_layer(format SOURCES file_names.cpp names.cpp trace_path.cpp USES core)
