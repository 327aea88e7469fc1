find_package(benchmark REQUIRED CONFIG)

add_executable(poltrack_bench bench_montecarlo.cpp)
target_link_libraries(poltrack_bench PRIVATE poltrack_app benchmark::benchmark)
target_compile_definitions(poltrack_bench PRIVATE POLTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(poltrack_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
