# What poltrack writes, named once: the files of a results folder, the names it makes
# of labels, sweep points and thresholds, where traces stand, and what figures to
# draw of it.
poltrack_layer(format SOURCES file_names.cpp names.cpp trace_path.cpp figure_options.cpp USES core)
