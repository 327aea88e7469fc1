# libFuzzer targets for poltrack's input readers (POLTRACK_FUZZ=ON, clang only; see
# run.sh for running them with the seed corpora in corpus/<target>/). The top-level
# CMakeLists.txt builds everything with -fsanitize=fuzzer-no-link,address,undefined
# when POLTRACK_FUZZ is on; the targets themselves add libFuzzer's main.
#
#   CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#     -DPOLTRACK_FUZZ=ON -DPOLTRACK_TESTS=OFF -DPOLTRACK_BENCH=OFF
#   cmake --build build-fuzz -j1 --target fuzz
#   tests/fuzz/run.sh build-fuzz 60
set(POLTRACK_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)

add_custom_target(fuzz COMMENT "All libFuzzer targets")

# poltrack_fuzz_target(NAME [SOURCES extra...] LIBS libs...): NAME.cpp as a fuzzer.
function(poltrack_fuzz_target name)
  cmake_parse_arguments(PARSE_ARGV 1 F "" "" "SOURCES;LIBS")
  add_executable(${name} ${name}.cpp ${F_SOURCES})
  target_compile_options(${name} PRIVATE ${POLTRACK_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${POLTRACK_FUZZ_FLAGS})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  add_dependencies(fuzz ${name})
endfunction()

# The experiment loader with the built-in strategies and plants: the registrations
# (app/registrations.cpp) are compiled in directly rather than through poltrack_app,
# which would also build the engine, the report layer and the commands.
poltrack_fuzz_target(fuzz_config SOURCES ${PROJECT_SOURCE_DIR}/app/registrations.cpp
                     LIBS poltrack::strategies poltrack::plants poltrack::config)
poltrack_fuzz_target(fuzz_trace LIBS poltrack::render)
poltrack_fuzz_target(fuzz_results_csv LIBS poltrack::render)
poltrack_fuzz_target(fuzz_manifest LIBS poltrack::render)
poltrack_fuzz_target(fuzz_sop_series LIBS poltrack::plants)
