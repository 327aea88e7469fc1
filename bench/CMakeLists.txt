find_package(benchmark REQUIRED CONFIG)

# Every bench binary counts operator new calls (alloc_counter.cpp replaces it).
function(poltrack_bench name)
  add_executable(${name} ${ARGN} alloc_counter.cpp)
  target_link_libraries(${name} PRIVATE poltrack_app benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE POLTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endfunction()

poltrack_bench(poltrack_bench bench_montecarlo.cpp)
target_link_libraries(poltrack_bench PRIVATE TBB::tbb)
poltrack_bench(poltrack_bench_strategies bench_strategies.cpp)
poltrack_bench(poltrack_bench_components bench_components.cpp)
poltrack_bench(poltrack_bench_closed_loop bench_closed_loop.cpp fused_reference_loop.cpp)

add_executable(poltrack_bench_render bench_render.cpp)
target_link_libraries(poltrack_bench_render PRIVATE poltrack_render benchmark::benchmark)
set_target_properties(poltrack_bench_render PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The targets `./setup.sh bench` builds and runs.
add_custom_target(poltrack_benchmarks DEPENDS poltrack_bench poltrack_bench_strategies poltrack_bench_components
                                              poltrack_bench_closed_loop poltrack_bench_render)
