find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

# Unit and end-to-end tests. The CLI tests run the real binary (exit codes,
# output folders) with configs written to a temporary folder.
set(POLTRACK_TEST_SOURCES
  test_device.cpp
  test_rotation.cpp
  test_random.cpp
  test_recorder.cpp
  test_stats.cpp
  test_closed_loop.cpp
  test_config_errors.cpp
  test_cli.cpp
  test_docs.cpp
  test_montecarlo.cpp
  test_resume.cpp
  test_strategies.cpp
  test_nlopt.cpp
  test_render.cpp
  test_render_cli.cpp
  test_animation.cpp
  test_timeseries.cpp
  test_figures2d.cpp
  test_fused_baseline.cpp
  test_byte_identity.cpp
  test_tree.cpp)

# The fused baseline of the closed-loop benchmarks is checked against the framework.
add_executable(poltrack_tests ${POLTRACK_TEST_SOURCES} test_support.cpp ${CMAKE_SOURCE_DIR}/bench/fused_reference_loop.cpp)
target_link_libraries(poltrack_tests PRIVATE poltrack_app poltrack_render GTest::gtest_main)
target_compile_definitions(poltrack_tests PRIVATE
  POLTRACK_BINARY="$<TARGET_FILE:poltrack>"
  POLTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(poltrack_tests poltrack)
gtest_discover_tests(poltrack_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The layering rule of framework/README.md on every include, and a fixture that
# breaks it (the checker must fail there).
add_test(NAME Layering.IncludesFollowTheRule
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/check_layering.cmake)
add_test(NAME Layering.CheckerFindsAViolation
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}/tests/fixtures/layering_violation
                 -P ${CMAKE_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(Layering.CheckerFindsAViolation PROPERTIES PASS_REGULAR_EXPRESSION "core/bad.hpp: includes framework/engine/store.hpp.*render/bad.hpp: includes framework/loop/port.hpp")

# No plugin translation unit includes a YAML or JSON header (their compile
# commands, from compile_commands.json, asked for their headers).
add_test(NAME Layering.PluginsIncludeNoYamlOrJson
         COMMAND ${CMAKE_COMMAND} -DCOMPILE_COMMANDS=${CMAKE_BINARY_DIR}/compile_commands.json
                 -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/check_plugin_includes.cmake)
