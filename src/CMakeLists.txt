# One library target per pipeline stage; each heavy dependency stays inside its stage
# (docs/architecture.md: the stages and the dependency arrows between them).

# core: types, errors, logging, progress, atomic output. Eigen, spdlog only.
add_library(serpentine_core
  core/error.cpp core/camera.cpp core/log.cpp core/progress.cpp core/atomic_write.cpp core/mesh.cpp
  core/memory.cpp)
target_include_directories(serpentine_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(serpentine_core PUBLIC Eigen3::Eigen spdlog::spdlog fmt::fmt PRIVATE TBB::tbb)
serpentine_target_defaults(serpentine_core)

# The programs' operator new (huge pages for big blocks): linked into the executables and the Python
# module, never into the libraries (docs/architecture.md, "Memory").
add_library(serpentine_large_pages OBJECT core/large_pages.cpp)
serpentine_target_defaults(serpentine_large_pages)

# curve: grid, min-turn path, depth, NURBS, arc length, frames, sections, metrics.
add_library(serpentine_curve
  curve/grid.cpp curve/path.cpp curve/path_check.cpp curve/depth.cpp curve/nurbs.cpp curve/clearance.cpp
  curve/arc_length.cpp curve/frames.cpp curve/snaking_curve.cpp curve/metrics.cpp)
target_link_libraries(serpentine_curve PUBLIC serpentine_core PRIVATE Threads::Threads TBB::tbb)
serpentine_target_defaults(serpentine_curve)

# model: the scene file, tubes along the curve, the assembly of parts.
add_library(serpentine_model model/scene.cpp model/tube.cpp model/assembly.cpp)
target_link_libraries(serpentine_model PUBLIC serpentine_curve PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
serpentine_target_defaults(serpentine_model)

# volume_formats: the bytes we parse ourselves (raw sidecar, label tables, INR header) and the
# volume type, free of ITK, CGAL and OpenVDB so the fuzz harnesses build with clang alone.
add_library(serpentine_volume_formats volume/volume.cpp volume/formats.cpp)
target_link_libraries(serpentine_volume_formats PUBLIC serpentine_core PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
serpentine_target_defaults(serpentine_volume_formats)

# mask_mesh: a mask's surface straight from its voxels (docs/volumes.md, "Meshing a mask"), with
# the core and TBB only, so the Python module's light part loads no OpenVDB, ITK or CGAL
# (docs/python.md, "Two modules"). Part of the volume stage, which links it.
add_library(serpentine_mask_mesh volume/mask_mesh.cpp)
target_link_libraries(serpentine_mask_mesh PUBLIC serpentine_core serpentine_volume_formats PRIVATE TBB::tbb fmt::fmt)
serpentine_target_defaults(serpentine_mask_mesh)

# volume: readers (ITK, CGAL ImageIO, OpenVDB, raw), masks, level sets, meshes, pyramid. ITK's
# headers stay in itk_io.cpp, CGAL's in inr_io.cpp, OpenVDB's in level_set.cpp.
add_library(serpentine_volume volume/library_version.cpp volume/volume_io.cpp volume/itk_io.cpp volume/inr_io.cpp volume/level_set.cpp volume/mask.cpp volume/vdb_io.cpp volume/pyramid.cpp volume/samples.cpp volume/surface.cpp)
target_link_libraries(serpentine_volume PUBLIC serpentine_core serpentine_volume_formats serpentine_mask_mesh
                      PRIVATE OpenVDB::openvdb CGAL::CGAL_ImageIO ZLIB::ZLIB ${ITK_LIBRARIES} ${GDCM_COMMON_LIBRARY} TBB::tbb
                              nlohmann_json::nlohmann_json fmt::fmt)
target_include_directories(serpentine_volume SYSTEM PRIVATE ${ITK_INCLUDE_DIRS} ${GDCM_INCLUDE_DIR})
target_include_directories(serpentine_volume PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/volume/private")
serpentine_target_defaults(serpentine_volume)
# The volume stage's OpenVDB side (openvdb_support.h: LevelSet::Impl, the shared transform), for the
# stages that declare OpenVDB as their own dependency: sculpt and deform link it explicitly.
add_library(serpentine_volume_openvdb INTERFACE)
target_include_directories(serpentine_volume_openvdb INTERFACE
                           $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/volume/private>)
target_link_libraries(serpentine_volume_openvdb INTERFACE serpentine_volume OpenVDB::openvdb)

# sculpt: constrained point radiation into an OpenVDB sculpting grid (thesis chapter 5).
add_library(serpentine_sculpt sculpt/sculpt.cpp)
target_link_libraries(serpentine_sculpt PUBLIC serpentine_core serpentine_volume_formats PRIVATE serpentine_volume_openvdb)
serpentine_target_defaults(serpentine_sculpt)

# skeleton: CGAL's mean curvature flow and AABB tree (only mcf.cpp and surface_query.cpp see CGAL's
# headers), thinning, paths, smoothing.
add_library(serpentine_skeleton skeleton/library_version.cpp skeleton/mcf.cpp skeleton/path.cpp skeleton/surface_query.cpp
            skeleton/thinning.cpp)
target_link_libraries(serpentine_skeleton PUBLIC serpentine_curve serpentine_volume_formats
                      PRIVATE CGAL::CGAL CGAL::Eigen3_support fmt::fmt TBB::tbb)
serpentine_target_defaults(serpentine_skeleton)

# deform: the sweep map, level sets deformed by inverse mapping (OpenVDB, in grid_deform.cpp), mesh
# vertices by the forward map. It takes meshes and images, never paths of mesh files.
add_library(serpentine_deform deform/sweep.cpp deform/grid_deform.cpp deform/mesh_deform.cpp
            deform/self_intersections.cpp deform/cross_section.cpp)
target_link_libraries(serpentine_deform PUBLIC serpentine_curve serpentine_volume
                      PRIVATE serpentine_volume_openvdb CGAL::CGAL TBB::tbb fmt::fmt)
serpentine_target_defaults(serpentine_deform)

# render: Embree stills.
add_library(serpentine_render render/library_version.cpp render/still.cpp)
target_link_libraries(serpentine_render PUBLIC serpentine_core PRIVATE embree TBB::tbb serpentine_stb)
serpentine_target_defaults(serpentine_render)

# pipeline: the scene's job as a library (docs/architecture.md): build_illustration() runs the
# stages in order and returns a typed Illustration; illustration_files() turns it into the output.
add_library(serpentine_pipeline pipeline/illustration.cpp pipeline/steps.cpp pipeline/report.cpp
            pipeline/skeleton_figure.cpp)
target_link_libraries(serpentine_pipeline PUBLIC serpentine_model serpentine_volume serpentine_sculpt
                      serpentine_skeleton serpentine_deform
                      PRIVATE serpentine_io serpentine_render nlohmann_json::nlohmann_json fmt::fmt TBB::tbb)
serpentine_target_defaults(serpentine_pipeline)

add_subdirectory(cli)
