find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

# Unit and end-to-end tests. The CLI tests run the real binary (exit codes,
# output folders) with configs written to a temporary folder.
set(POLTRACK_TEST_SOURCES
  test_device.cpp
  test_device_model.cpp
  test_polarimeter.cpp
  test_calibration.cpp
  test_rotation.cpp
  test_random.cpp
  test_recorder.cpp
  test_ert.cpp
  test_motion_noise.cpp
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
  test_reference_intervals.cpp
  test_fast_sincos.cpp
  test_byte_identity.cpp
  test_tree.cpp
  test_properties.cpp
  test_plugins.cpp
  test_stop_report.cpp
  test_recovery_thresholds.cpp
  test_hostile.cpp
  test_numeric_properties.cpp
  test_shards.cpp
  test_merge.cpp
  test_option_effects.cpp
  test_fuzz_regressions.cpp
  test_drift_plants.cpp
  test_sop_series.cpp
  test_transient_plants.cpp
  test_kaplan_meier.cpp
  test_store_integrity.cpp
  test_replay.cpp
  test_sop_speeds_figure.cpp
  test_predictive.cpp
  test_results_folder.cpp
  test_cli_usability.cpp
  test_units.cpp
  test_option_extremes.cpp
  test_signals.cpp
  test_dense_output.cpp
  test_hold_error.cpp
  test_window_mean.cpp
  test_honesty.cpp
  test_file_names.cpp
  test_fields.cpp
  test_manifest.cpp
  test_sweep.cpp
  test_columns.cpp
  test_figure_formats.cpp
  test_report.cpp
  test_gl_backends.cpp)

# The tests' own code is built at -O1 in Release: what they test is built with the
# project's flags, and -O1 compiles them about 20% faster (a sample of 9 files).
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  set_source_files_properties(${POLTRACK_TEST_SOURCES} test_support.cpp PROPERTIES COMPILE_OPTIONS -O1)
endif()

# The fused baseline of the closed-loop benchmarks is checked against the framework.
add_executable(poltrack_tests ${POLTRACK_TEST_SOURCES} test_support.cpp ${CMAKE_SOURCE_DIR}/bench/fused_reference_loop.cpp)
target_link_libraries(poltrack_tests PRIVATE poltrack_app poltrack_render SQLite::SQLite3 TBB::tbb GTest::gtest_main)
target_compile_definitions(poltrack_tests PRIVATE
  POLTRACK_BINARY="$<TARGET_FILE:poltrack>"
  POLTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(poltrack_tests poltrack)
# The report's browser tests open it in Debian's chromium (setup.sh installs it).
find_program(POLTRACK_CHROMIUM_PROGRAM NAMES chromium chromium-browser)
if(POLTRACK_CHROMIUM_PROGRAM)
  target_compile_definitions(poltrack_tests PRIVATE POLTRACK_CHROMIUM="${POLTRACK_CHROMIUM_PROGRAM}")
else()
  message(STATUS "chromium not found: the report's browser tests are left out")
endif()
gtest_discover_tests(poltrack_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Under clang (the sanitizer builds) the tests share one precompiled header; their
# compile time is mostly instrumented template code, and the header saves its parsing.
# (Under g++ 12 a precompiled header raised false -Wstringop-overflow warnings.)
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  target_precompile_headers(poltrack_tests PRIVATE <gtest/gtest.h> <nlohmann/json.hpp> <fmt/format.h> <regex>
                            <Eigen/Dense> <filesystem> <functional> <map> <random> <set> <sstream> <string> <vector>
                            "${CMAKE_SOURCE_DIR}/framework/config/config.hpp" "${CMAKE_SOURCE_DIR}/app/registrations.hpp")
  set_source_files_properties(${CMAKE_SOURCE_DIR}/bench/fused_reference_loop.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
endif()

# The layering rule of framework/README.md on every include, and a fixture that
# breaks it (the checker must fail there).
add_test(NAME Layering.IncludesFollowTheRule
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/check_layering.cmake)
add_test(NAME Layering.CheckerFindsAViolation
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}/tests/fixtures/layering_violation
                 -P ${CMAKE_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(Layering.CheckerFindsAViolation PROPERTIES PASS_REGULAR_EXPRESSION "core/bad.hpp: includes framework/engine/store.hpp.*engine/mpi/bad.hpp: includes framework/report/output.hpp.*render/bad.hpp: includes framework/loop/port.hpp.*render/bare.hpp: includes \"sphere.hpp\", not spelled from the repository root")

# No plugin translation unit includes a YAML or JSON header (their compile
# commands, from compile_commands.json, asked for their headers).
add_test(NAME Layering.PluginsIncludeNoYamlOrJson
         COMMAND ${CMAKE_COMMAND} -DCOMPILE_COMMANDS=${CMAKE_BINARY_DIR}/compile_commands.json
                 -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/check_plugin_includes.cmake)

# Plugins (app/plugins.cpp, cmake/PoltrackPlugin.cmake). Test plugins built in-tree:
# the example plugin's sources (examples/plugin), one claiming another version, one
# registering a built-in name, and a shared library without entry points.
poltrack_add_plugin(poltrack_test_example
  SOURCES ${CMAKE_SOURCE_DIR}/examples/plugin/example_dither.cpp ${CMAKE_SOURCE_DIR}/examples/plugin/example_precession.cpp
  REGISTER register_example_dither register_example_precession)
poltrack_add_plugin(poltrack_test_other_version SOURCES plugins/other_version.cpp REGISTER register_other_version)
target_compile_definitions(poltrack_test_other_version PRIVATE POLTRACK_TEST_PLUGIN_VERSION="0.0.1+abi0")
poltrack_add_plugin(poltrack_test_clash SOURCES plugins/clash_hold.cpp REGISTER register_clash_hold)
poltrack_add_plugin(poltrack_test_throw_int SOURCES plugins/throw_int.cpp REGISTER register_throw_int)
add_library(poltrack_test_not_a_plugin MODULE plugins/not_a_plugin.cpp)
add_dependencies(poltrack_tests poltrack_test_example poltrack_test_other_version poltrack_test_clash poltrack_test_throw_int
                 poltrack_test_not_a_plugin)
# The MPI executor's tests, with a strategy that fails on one rank: a binary of their
# own, so that ctest can keep them from running beside each other (RESOURCE_LOCK):
# two mpiruns at once share the oversubscribed cores, and a test that times a rank's
# death against its chunks is then at their mercy.
if(MPI_CXX_FOUND)
  poltrack_add_plugin(poltrack_test_rank_failure SOURCES plugins/rank_failure.cpp REGISTER register_rank_failure)
  add_executable(poltrack_mpi_tests test_mpi.cpp test_support.cpp)
  if(CMAKE_BUILD_TYPE STREQUAL "Release")
    set_source_files_properties(test_mpi.cpp PROPERTIES COMPILE_OPTIONS -O1)
  endif()
  target_link_libraries(poltrack_mpi_tests PRIVATE poltrack_app SQLite::SQLite3 GTest::gtest_main)
  target_compile_definitions(poltrack_mpi_tests PRIVATE
    POLTRACK_BINARY="$<TARGET_FILE:poltrack>"
    POLTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    POLTRACK_MPIEXEC="${MPIEXEC_EXECUTABLE}"
    POLTRACK_TEST_PLUGIN_RANK_FAILURE="$<TARGET_FILE:poltrack_test_rank_failure>")
  add_dependencies(poltrack_mpi_tests poltrack poltrack_test_rank_failure)
  gtest_discover_tests(poltrack_mpi_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RESOURCE_LOCK mpirun)
endif()
target_compile_definitions(poltrack_tests PRIVATE
  POLTRACK_TEST_PLUGIN_EXAMPLE="$<TARGET_FILE:poltrack_test_example>"
  POLTRACK_TEST_PLUGIN_OTHER_VERSION="$<TARGET_FILE:poltrack_test_other_version>"
  POLTRACK_TEST_PLUGIN_CLASH="$<TARGET_FILE:poltrack_test_clash>"
  POLTRACK_TEST_PLUGIN_THROW_INT="$<TARGET_FILE:poltrack_test_throw_int>"
  POLTRACK_TEST_PLUGIN_NOT_A_PLUGIN="$<TARGET_FILE:poltrack_test_not_a_plugin>")

# What CI does with examples/plugin: install this build into a temporary prefix,
# build the example out of tree against it, run the installed poltrack with it.
add_test(NAME Plugins.ExampleBuildsAndRunsAgainstTheInstall
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_BINARY_DIR}/plugin-example-test -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 "-DGENERATOR=${CMAKE_GENERATOR}" -DBUILD_TYPE=$<CONFIG>
                 -P ${CMAKE_SOURCE_DIR}/tests/plugins/example_test.cmake)
set_tests_properties(Plugins.ExampleBuildsAndRunsAgainstTheInstall PROPERTIES TIMEOUT 300)

# Every C++ file is laid out as .clang-format says.
find_program(POLTRACK_CLANG_FORMAT NAMES clang-format-14 clang-format)
if(POLTRACK_CLANG_FORMAT)
  add_test(NAME Style.ClangFormat
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DCLANG_FORMAT=${POLTRACK_CLANG_FORMAT}
                   -P ${CMAKE_SOURCE_DIR}/cmake/check_format.cmake)
endif()

# Every function of framework/, app/ and render/ within a cognitive complexity of 25
# (clang-tidy), but those cmake/complexity_exceptions.txt names, which may only shrink;
# and the check itself, on a fixture of tangled functions at a threshold of 5.
find_program(POLTRACK_CLANG_TIDY NAMES clang-tidy-14 clang-tidy)
find_program(POLTRACK_PYTHON3 python3 HINTS /usr/bin)
if(POLTRACK_CLANG_TIDY)
  add_test(NAME Style.FunctionsStayWithinTheirComplexity
           COMMAND ${POLTRACK_PYTHON3} ${CMAKE_SOURCE_DIR}/cmake/check_complexity.py --source-dir ${CMAKE_SOURCE_DIR}
                   --exceptions ${CMAKE_SOURCE_DIR}/cmake/complexity_exceptions.txt
                   --database ${CMAKE_BINARY_DIR}/compile_commands.json --clang-tidy ${POLTRACK_CLANG_TIDY} --jobs 2
                   framework app render)
  add_test(NAME Style.ComplexityCheckFindsATangledFunction
           COMMAND ${POLTRACK_PYTHON3} ${CMAKE_SOURCE_DIR}/cmake/check_complexity.py
                   --source-dir ${CMAKE_SOURCE_DIR}/tests/fixtures/complexity
                   --exceptions ${CMAKE_SOURCE_DIR}/tests/fixtures/complexity/exceptions.txt
                   --clang-tidy ${POLTRACK_CLANG_TIDY} --threshold 5 framework)
  set_tests_properties(Style.ComplexityCheckFindsATangledFunction PROPERTIES
    PASS_REGULAR_EXPRESSION "gone no longer needs its exception.*grown has cognitive complexity 11, more than its exception's 8.*lowered is down to cognitive complexity 7: lower its exception from 20 to 7.*simplified no longer needs its exception.*tangled has cognitive complexity 25 \\(at most 5\\): split it")
  # Two clang-tidy processes, one parse per unity source: both cores for about 40 s.
  set_tests_properties(Style.FunctionsStayWithinTheirComplexity PROPERTIES PROCESSORS 2 TIMEOUT 900)
endif()

# summary.csv, comparison.csv and recovery.csv recomputed from trials.csv by an
# independent path (NumPy and SciPy, Debian's python3-numpy and python3-scipy),
# on the byte-identity expected outputs — which the ByteIdentity test ties to a
# fresh run of the committed experiments.
add_test(NAME Outputs.IndependentCheck
         COMMAND ${POLTRACK_PYTHON3} ${CMAKE_SOURCE_DIR}/tests/check_outputs.py ${CMAKE_SOURCE_DIR}/tests/expected/paper
                 ${CMAKE_SOURCE_DIR}/tests/expected/compare ${CMAKE_SOURCE_DIR}/tests/expected/drift_sweep)
# The same check of a fresh run by the code as built, so a wrong number is named by
# the check and not only by the byte-identity test (which says only that it moved).
add_test(NAME Outputs.IndependentCheckOfAFreshRun
         COMMAND ${CMAKE_COMMAND} -DPOLTRACK=$<TARGET_FILE:poltrack> -DPYTHON=${POLTRACK_PYTHON3}
                 -DCHECK=${CMAKE_SOURCE_DIR}/tests/check_outputs.py
                 -DCONFIG=${CMAKE_SOURCE_DIR}/tests/independent_check.yaml
                 -DOUT=${CMAKE_BINARY_DIR}/independent_check -P ${CMAKE_SOURCE_DIR}/cmake/run_and_check_outputs.cmake)
add_test(NAME Outputs.IndependentCheckRefusesAFolderMissingAFile
         COMMAND ${POLTRACK_PYTHON3} ${CMAKE_SOURCE_DIR}/tests/check_outputs.py ${CMAKE_SOURCE_DIR}/tests/fixtures)
set_tests_properties(Outputs.IndependentCheckRefusesAFolderMissingAFile PROPERTIES WILL_FAIL TRUE)

# The tests that run threads (the Monte Carlo runner and resume with the store, the
# animation pipeline, concurrent sphere rendering) on their own, for the
# ThreadSanitizer build (setup.sh sanitize): the suite's binary replaces operator new
# to count allocations, which TSan's runtime also defines.
if(POLTRACK_SANITIZE STREQUAL "thread")
  add_executable(poltrack_threading_tests test_montecarlo.cpp test_resume.cpp test_animation.cpp test_render.cpp
                                         test_support.cpp)
  target_link_libraries(poltrack_threading_tests PRIVATE poltrack_app poltrack_render GTest::gtest_main)
  target_compile_definitions(poltrack_threading_tests PRIVATE
    POLTRACK_BINARY="$<TARGET_FILE:poltrack>"
    POLTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(poltrack_threading_tests poltrack)
  gtest_discover_tests(poltrack_threading_tests TEST_PREFIX "Threads." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()
