add_executable(serpentine main.cpp commands.cpp args.cpp help_markdown.cpp cmd_path.cpp cmd_curve.cpp)
target_link_libraries(serpentine PRIVATE serpentine_model serpentine_exporters serpentine_volume
                      serpentine_skeleton serpentine_deform serpentine_render CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(serpentine PRIVATE SERPENTINE_VERSION="${PROJECT_VERSION}")
serpentine_target_defaults(serpentine)
