find_package(benchmark REQUIRED)

add_executable(bench_path bench_path.cpp)
target_link_libraries(bench_path PRIVATE serpentine_curve benchmark::benchmark)
serpentine_target_defaults(bench_path)
