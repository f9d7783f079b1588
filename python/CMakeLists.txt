# The Python module (docs/python.md): serpentine._serpentine, built into build/python/serpentine
# beside the package's pure-Python files, so `PYTHONPATH=build/python python3 -c "import
# serpentine"` works from the build tree; `cmake --install` puts the package in Debian's
# dist-packages under the prefix.
# Debian's python3 (the one Blender 3.4 runs), not a python3 that happens to come first on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.8 CONFIG QUIET)  # 2.8: register_local_exception_translator
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "Serpentine: no Python module (python3-dev and pybind11-dev are needed)")
  return()
endif()

set(SERPENTINE_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "the python3 the module is built for")
set(package_dir ${CMAKE_BINARY_DIR}/python/serpentine)
# Two modules (docs/python.md, "Two modules"): _base, the errors and mask meshing, which the package
# imports; _serpentine, the rest, with OpenVDB, ITK, CGAL and Embree, imported on first use.
pybind11_add_module(_base MODULE base_module.cpp)
target_link_libraries(_base PRIVATE serpentine_large_pages serpentine_mask_mesh)
target_compile_definitions(_base PRIVATE SERPENTINE_VERSION="${PROJECT_VERSION}")
serpentine_target_defaults(_base)
set_target_properties(_base PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
pybind11_add_module(_serpentine MODULE module.cpp)
target_link_libraries(_serpentine PRIVATE serpentine_large_pages serpentine_pipeline serpentine_model serpentine_io serpentine_volume
                      serpentine_skeleton serpentine_render)
target_compile_definitions(_serpentine PRIVATE SERPENTINE_VERSION="${PROJECT_VERSION}")
serpentine_target_defaults(_serpentine)
set_target_properties(_serpentine PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
foreach(file __init__.py __init__.pyi py.typed)
  configure_file(serpentine/${file} ${package_dir}/${file} COPYONLY)
endforeach()

set(SERPENTINE_PYTHON_INSTALL_DIR lib/python3/dist-packages/serpentine
    CACHE STRING "Where cmake --install puts the Python package, under the prefix")
install(TARGETS _base _serpentine LIBRARY DESTINATION ${SERPENTINE_PYTHON_INSTALL_DIR})
install(FILES serpentine/__init__.py serpentine/__init__.pyi serpentine/py.typed
        DESTINATION ${SERPENTINE_PYTHON_INSTALL_DIR})
