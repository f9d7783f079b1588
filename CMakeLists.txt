# Serpentine — focus+context illustrations along snaking paths.
# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.25)
project(serpentine VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Focus+context illustrations along snaking paths")

# C++17 is a compile feature of every Serpentine target (serpentine_target_defaults), not a global.
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SERPENTINE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SERPENTINE_WERROR "Treat warnings in Serpentine's own targets as errors" ON)
option(SERPENTINE_FUZZ "Build the fuzz harnesses as libFuzzer programs (clang only)" OFF)
option(SERPENTINE_TESTS "Build the tests" ON)
option(SERPENTINE_BENCHMARKS "Build the benchmarks in tests/bench" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(SerpentineCompiler)
include(SerpentineDependencies)
# Static stage libraries linked into one program (a dependency pre-seeds BUILD_SHARED_LIBS).
set(BUILD_SHARED_LIBS OFF)

# Meshes nobody here wrote, for the samples mesh_femur.json and mesh_elephant.json and their test:
# CGAL's OFF meshes (the femur, the elephant, 136 more; 28 MB), from the data archive libcgal-dev
# installs, into build/cgal-data.
set(SERPENTINE_CGAL_DATA /usr/share/doc/libcgal-dev/data.tar.gz)
if(EXISTS ${SERPENTINE_CGAL_DATA} AND NOT EXISTS ${CMAKE_BINARY_DIR}/cgal-data/data/meshes/quint_tris.off)
  file(ARCHIVE_EXTRACT INPUT ${SERPENTINE_CGAL_DATA} DESTINATION ${CMAKE_BINARY_DIR}/cgal-data
       PATTERNS data/meshes/*.off)
endif()
add_subdirectory(src)
add_subdirectory(exporters)
option(SERPENTINE_PYTHON "Build the Python module (python/; docs/python.md)" ON)
if(SERPENTINE_PYTHON)
  add_subdirectory(python)
endif()
include(SerpentineInstall)

# Our own switch: a dependency's CMake code pre-seeds BUILD_TESTING=OFF in the cache.
if(SERPENTINE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
