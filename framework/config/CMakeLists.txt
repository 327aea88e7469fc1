# Options schemas, sweeps, the plugin registry, experiment loading, input errors.
poltrack_layer(config SOURCES tree.cpp tree_json.cpp yaml_tree.cpp input_error.cpp schema.cpp sweep.cpp config.cpp units.cpp USES loop)
target_link_libraries(poltrack_config PUBLIC yaml-cpp fmt::fmt nlohmann_json::nlohmann_json)
