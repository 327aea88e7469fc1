# Options schemas (the framework's own: framework_schemas), sweeps, the plugin registry,
# experiment loading (config.cpp) and normalization (normalize.cpp), input errors.
poltrack_layer(config SOURCES tree.cpp tree_json.cpp yaml_tree.cpp input_error.cpp schema.cpp sweep.cpp config.cpp reading/scenario.cpp reading/strategies.cpp reading/sweep_plan.cpp framework_schemas.cpp normalize.cpp units.cpp USES loop)
target_link_libraries(poltrack_config PUBLIC yaml-cpp fmt::fmt nlohmann_json::nlohmann_json)
