# The demo scene is compiled in from its sample file, so the two cannot drift apart.
set(demo_scene "${PROJECT_SOURCE_DIR}/samples/demo_coax.json")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${demo_scene}")
file(READ "${demo_scene}" SERPENTINE_DEMO_SCENE)
configure_file(demo_scene.h.in "${CMAKE_CURRENT_BINARY_DIR}/demo_scene.h" @ONLY)

add_executable(serpentine main.cpp commands.cpp args.cpp help_markdown.cpp 
               cmd_path.cpp cmd_curve.cpp cmd_tube.cpp cmd_volume.cpp cmd_sculpt.cpp cmd_skeleton.cpp cmd_render.cpp cmd_run.cpp)
target_include_directories(serpentine PRIVATE "${CMAKE_CURRENT_BINARY_DIR}")
target_link_libraries(serpentine PRIVATE serpentine_large_pages serpentine_pipeline serpentine_model serpentine_io serpentine_volume
                      serpentine_sculpt serpentine_skeleton serpentine_deform serpentine_render CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(serpentine PRIVATE SERPENTINE_VERSION="${PROJECT_VERSION}")
serpentine_target_defaults(serpentine)
