# Finds every library Serpentine builds on; also installed beside SerpentineConfig.cmake, which
# includes it (with SERPENTINE_FIND_FOR_CONSUMER) so a consumer finds the same libraries. The Debian packages that provide them are listed in
# cmake/debian-packages.txt and installed by cmake/setup.sh. All five mandated geometry libraries are
# found from the start, each to be linked only by the stage that needs it (docs/architecture.md).

# Light, shared by every stage.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
if(NOT SERPENTINE_FIND_FOR_CONSUMER)
  find_package(CLI11 REQUIRED)  # the program only
endif()
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)

# stb (image writing): Debian ships the implementations prebuilt in libstb.
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
find_library(STB_LIBRARY stb REQUIRED)
if(NOT TARGET serpentine_stb AND NOT TARGET serpentine::serpentine_stb)
  add_library(serpentine_stb INTERFACE)
  target_include_directories(serpentine_stb SYSTEM INTERFACE "${STB_INCLUDE_DIR}")
  target_link_libraries(serpentine_stb INTERFACE "${STB_LIBRARY}")
endif()

# CGAL (skeleton stage): mean curvature flow skeletons.
# CGAL's ImageIO (volume stage) reads INRIMAGE; it needs zlib for .inr.gz.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(ZLIB REQUIRED)
find_package(CGAL 5.5 REQUIRED COMPONENTS ImageIO)
include(CGAL_Eigen3_support)  # CGAL::Eigen3_support: the flow's sparse solver

# OpenMesh (deform stage). CONFIG: CGAL's FindOpenMesh module would shadow it otherwise.
find_package(OpenMesh CONFIG REQUIRED)

# OpenVDB (volume stage). Debian installs its find module outside CMake's default module path;
# it needs Boost.Iostreams (libboost-iostreams-dev).
list(APPEND CMAKE_MODULE_PATH "/usr/lib/x86_64-linux-gnu/cmake/OpenVDB"
     "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
find_package(OpenVDB REQUIRED)

# ITK (volume stage): the IO modules for NRRD, NIfTI, MetaImage and DICOM. Its config pulls in HDF5,
# whose CMake needs the C language (enabled by the project). Used through ITK_INCLUDE_DIRS and
# ITK_LIBRARIES on the one target, never ITK_USE_FILE's global settings.
find_package(ITK 5 REQUIRED COMPONENTS ITKIOImageBase ITKIONRRD ITKIONIFTI ITKIOMeta ITKIOGDCM)
# GDCM (ITK's DICOM library, libgdcm-dev): its headers, to silence its warnings on stderr.
find_path(GDCM_INCLUDE_DIR gdcmTrace.h PATH_SUFFIXES gdcm-3.0 REQUIRED)
find_library(GDCM_COMMON_LIBRARY gdcmCommon REQUIRED)

# Embree 3 (render stage): target `embree`.
find_package(embree 3 REQUIRED)

# tinygltf (exporters): prebuilt; never define TINYGLTF_IMPLEMENTATION.
find_package(TinyGLTF REQUIRED)
# tinyobjloader (exporters): OBJ with its objects, groups and MTL materials; the float build.
find_package(tinyobjloader REQUIRED)
