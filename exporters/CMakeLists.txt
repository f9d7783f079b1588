# io: the readers and writers of files other programs make or open (docs/architecture.md): mesh
# files (tinyobjloader, OpenMesh, CGAL's polygon soup), glTF/GLB (tinygltf), OBJ/MTL, PNG (stb reads, zlib
# compresses), curve.json, SVG.
# tinygltf and OpenMesh stay inside this target. Volume files have their own readers in the volume
# stage (ITK, CGAL ImageIO, OpenVDB).
add_library(serpentine_io
  src/mesh_read.cpp src/mesh_check.cpp src/gltf_read.cpp src/gltf_check.cpp src/png.cpp
  src/curve_json.cpp src/curve_obj.cpp src/path_svg.cpp src/gltf_write.cpp src/obj_write.cpp
  src/library_version.cpp)
target_include_directories(serpentine_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(serpentine_io PUBLIC serpentine_curve serpentine_core nlohmann_json::nlohmann_json
                      PRIVATE serpentine_volume_formats fmt::fmt TBB::tbb TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader serpentine_stb OpenMeshCore CGAL::CGAL ZLIB::ZLIB)
target_compile_definitions(serpentine_io PRIVATE SERPENTINE_TINYGLTF_VERSION="${TinyGLTF_VERSION}"
                                            SERPENTINE_VERSION_STRING="${PROJECT_VERSION}")
serpentine_target_defaults(serpentine_io)
