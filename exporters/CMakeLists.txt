# Writers of every file format Serpentine produces; tinygltf stays inside this target.
add_library(serpentine_exporters src/curve_json.cpp src/curve_obj.cpp src/path_svg.cpp src/gltf_version.cpp
  src/gltf_write.cpp src/gltf_read.cpp src/obj_write.cpp src/png.cpp)
target_include_directories(serpentine_exporters PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(serpentine_exporters PUBLIC serpentine_curve serpentine_core nlohmann_json::nlohmann_json
                      PRIVATE fmt::fmt TinyGLTF::TinyGLTF serpentine_stb)
target_compile_definitions(serpentine_exporters PRIVATE SERPENTINE_TINYGLTF_VERSION="${TinyGLTF_VERSION}"
                                                   SERPENTINE_VERSION_STRING="${PROJECT_VERSION}")
serpentine_target_defaults(serpentine_exporters)
