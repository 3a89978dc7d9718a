find_package(benchmark REQUIRED)
add_executable(fit_bench fit_bench.cpp)
target_link_libraries(fit_bench PRIVATE trusmesh_core vspring benchmark::benchmark)
