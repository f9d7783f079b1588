find_package(benchmark REQUIRED)

add_executable(bench_path bench_path.cpp ../curve/reference_path_solver.cpp)
target_link_libraries(bench_path PRIVATE serpentine_large_pages serpentine_curve benchmark::benchmark)
serpentine_target_defaults(bench_path)

add_executable(bench_tube_render bench_tube_render.cpp)
target_link_libraries(bench_tube_render PRIVATE serpentine_large_pages serpentine_model serpentine_io serpentine_render embree TBB::tbb
                      benchmark::benchmark)
target_compile_definitions(bench_tube_render PRIVATE SERPENTINE_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")
serpentine_target_defaults(bench_tube_render)

add_executable(bench_volume bench_volume.cpp)
target_link_libraries(bench_volume PRIVATE serpentine_large_pages serpentine_volume benchmark::benchmark)
serpentine_target_defaults(bench_volume)

add_executable(bench_sculpt bench_sculpt.cpp)
target_link_libraries(bench_sculpt PRIVATE serpentine_large_pages serpentine_sculpt benchmark::benchmark)
serpentine_target_defaults(bench_sculpt)

add_executable(bench_skeleton bench_skeleton.cpp)
target_link_libraries(bench_skeleton PRIVATE serpentine_large_pages serpentine_skeleton serpentine_volume serpentine_io CGAL::CGAL CGAL::Eigen3_support benchmark::benchmark)
serpentine_target_defaults(bench_skeleton)

add_executable(bench_deform bench_deform.cpp)
target_link_libraries(bench_deform PRIVATE serpentine_large_pages serpentine_deform serpentine_volume serpentine_pipeline
                      nlohmann_json::nlohmann_json benchmark::benchmark)
target_compile_definitions(bench_deform PRIVATE SERPENTINE_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
                           SERPENTINE_BIN="$<TARGET_FILE:serpentine>")
add_dependencies(bench_deform serpentine)
serpentine_target_defaults(bench_deform)

add_executable(bench_path_requests bench_path_requests.cpp)
target_link_libraries(bench_path_requests PRIVATE serpentine_large_pages serpentine_curve)
serpentine_target_defaults(bench_path_requests)
