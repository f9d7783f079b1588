find_package(GTest REQUIRED)
include(GoogleTest)

# serpentine_test(<name> LABEL <label> SOURCES ... LIBS ...): one GoogleTest program per stage.
function(serpentine_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/curve")
  target_compile_definitions(${name} PRIVATE SERPENTINE_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
                                             SERPENTINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  serpentine_target_defaults(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

serpentine_test(test_curve LABEL unit
  SOURCES curve/test_path.cpp curve/test_path_scale.cpp curve/reference_path_solver.cpp curve/test_nurbs.cpp
          curve/test_depth_frames.cpp curve/test_snaking_curve.cpp curve/test_cap_facing.cpp
  LIBS serpentine_curve)
serpentine_test(test_core LABEL unit SOURCES core/test_atomic_write.cpp core/test_mesh.cpp LIBS serpentine_core)
serpentine_test(test_model LABEL unit SOURCES model/test_scene.cpp model/test_tube.cpp LIBS serpentine_model)
serpentine_test(test_exporters LABEL unit SOURCES exporters/test_gltf.cpp
  LIBS serpentine_io serpentine_model nlohmann_json::nlohmann_json CGAL::CGAL TBB::tbb ZLIB::ZLIB)
serpentine_test(test_render LABEL unit SOURCES render/test_still.cpp
  LIBS serpentine_render serpentine_io serpentine_model TBB::tbb)
serpentine_test(test_volume LABEL unit SOURCES volume/test_volume.cpp volume/test_volume_io.cpp volume/test_mask_mesh.cpp LIBS serpentine_volume ZLIB::ZLIB)
serpentine_test(test_sculpt LABEL unit SOURCES sculpt/test_sculpt.cpp LIBS serpentine_sculpt)
serpentine_test(test_skeleton LABEL unit SOURCES skeleton/test_skeleton.cpp LIBS serpentine_skeleton serpentine_volume serpentine_io)
serpentine_test(test_deform LABEL unit SOURCES deform/test_deform.cpp LIBS serpentine_deform serpentine_volume serpentine_io)
serpentine_test(test_pipeline LABEL unit SOURCES pipeline/test_pipeline.cpp
  LIBS serpentine_pipeline serpentine_io nlohmann_json::nlohmann_json)
serpentine_test(test_cli LABEL cli SOURCES cli/test_cli.cpp LIBS serpentine_curve serpentine_io nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE SERPENTINE_BIN="$<TARGET_FILE:serpentine>")
# CGAL's OFF meshes (the top-level CMakeLists.txt extracts them into build/cgal-data).
if(EXISTS ${CMAKE_BINARY_DIR}/cgal-data/data/meshes/quint_tris.off)
  foreach(t test_cli test_exporters)
    target_compile_definitions(${t} PRIVATE SERPENTINE_CGAL_MESHES="${CMAKE_BINARY_DIR}/cgal-data/data/meshes")
  endforeach()
endif()

add_dependencies(test_cli serpentine)

# Fuzz harnesses for every parser that reads bytes itself. With SERPENTINE_FUZZ (clang) they are
# libFuzzer programs (bash cmake/bootstrap.sh fuzz); otherwise replay_main.cpp runs each seed of
# tests/fuzz/corpus and thousands of deterministic mutations of it, as a unit test.
# serpentine_fuzz(NAME SOURCE LIBS... [EXT .obj]): one harness, its corpus tests/fuzz/corpus/NAME.
function(serpentine_fuzz harness source)
  cmake_parse_arguments(F "" "EXT" "LIBS" ${ARGN})
  if(SERPENTINE_FUZZ)
    add_executable(fuzz_${harness} fuzz/${source})
    target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${harness} fuzz/${source} fuzz/replay_main.cpp)
    add_test(NAME fuzz_${harness}_replay COMMAND fuzz_${harness} "${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${harness}" 3000)
    set_tests_properties(fuzz_${harness}_replay PROPERTIES LABELS unit TIMEOUT 300)
  endif()
  if(F_EXT)
    target_compile_definitions(fuzz_${harness} PRIVATE SERPENTINE_FUZZ_EXT="${F_EXT}")
  endif()
  target_link_libraries(fuzz_${harness} PRIVATE ${F_LIBS})
  serpentine_target_defaults(fuzz_${harness})
endfunction()
foreach(harness raw_header label_table inr_header)
  serpentine_fuzz(${harness} fuzz_${harness}.cpp LIBS serpentine_volume_formats)
endforeach()
serpentine_fuzz(scene fuzz_scene.cpp LIBS serpentine_model)
serpentine_fuzz(gltf fuzz_gltf.cpp LIBS serpentine_io)
foreach(format obj off ply stl)
  serpentine_fuzz(mesh_${format} fuzz_mesh.cpp LIBS serpentine_io EXT .${format})
endforeach()

if(SERPENTINE_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The hostile-input corpus (tests/hostile/README.md): crafted and assimp's broken files, special
# files, bad options and output paths; one line, the right exit code and nothing written for each.
# Under the sanitizers (SERPENTINE_SANITIZE) the address-space limit is off (ASan reserves terabytes)
# and one case in four runs (the whole corpus takes 11 minutes there; every case still runs in the
# release build; tests/hostile/README.md shows how to run them all on the sanitized program).
add_test(NAME hostile_inputs
         COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/hostile/run_hostile.py" --exe "$<TARGET_FILE:serpentine>"
                 --corpus "${CMAKE_CURRENT_BINARY_DIR}/hostile-corpus" --samples "${PROJECT_SOURCE_DIR}/samples" --skip-slow)
# COST: the longest test starts first. A clean clone has no timings for ctest to order by, and
# started last, this one alone (four minutes) kept the other core idle at the end of each run.
set_tests_properties(hostile_inputs PROPERTIES LABELS cli TIMEOUT 1500 COST 10000)

# The same bytes on one core and on all (docs/architecture.md, "Determinism"); the release build
# only (label `determinism`, not run under the sanitizers: the same code, four times slower).
add_test(NAME determinism
         COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/determinism.py" "$<TARGET_FILE:serpentine>"
                 "${PROJECT_SOURCE_DIR}/samples" "${CMAKE_CURRENT_BINARY_DIR}")
set_tests_properties(determinism PROPERTIES LABELS determinism TIMEOUT 900)
if(SERPENTINE_SANITIZE)
  set_tests_properties(hostile_inputs PROPERTIES ENVIRONMENT "HOSTILE_NO_RLIMIT=1;HOSTILE_TIME_SCALE=4;HOSTILE_EVERY=4")
endif()

# The Khronos glTF validator (npm gltf-validator, installed by cmake/setup.sh) on everything we write.
add_test(NAME gltf_validator
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/exporters/validate_outputs.sh" "$<TARGET_FILE:serpentine>"
                 "${CMAKE_CURRENT_BINARY_DIR}/validator_out")
set_tests_properties(gltf_validator PROPERTIES LABELS cli TIMEOUT 300)
# A second reader (assimp, Debian's assimp-utils) finds the materials and textures we write.
add_test(NAME assimp_import
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/exporters/assimp_check.sh" "$<TARGET_FILE:serpentine>"
                 "${CMAKE_CURRENT_BINARY_DIR}/assimp_out")
set_tests_properties(assimp_import PROPERTIES LABELS cli TIMEOUT 300)
# Blender (Debian's 3.4) imports what we write and renders it lit, upright, where the still shows it.
add_test(NAME blender_render
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/blender/render_check.sh" "$<TARGET_FILE:serpentine>"
                 "${CMAKE_CURRENT_BINARY_DIR}/blender_out")
set_tests_properties(blender_render PROPERTIES LABELS cli TIMEOUT 600)
# The Python module (python/, docs/python.md) by pytest, from the build tree.
if(TARGET _serpentine)
  add_test(NAME python_module
           COMMAND ${SERPENTINE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/python")
  set_tests_properties(python_module PROPERTIES LABELS cli TIMEOUT 600 COST 5000
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SERPENTINE_EXE=$<TARGET_FILE:serpentine>")
  # The Blender add-on (blender/serpentine_addon, docs/blender.md) on assimp's spider, in Blender 3.4.
  add_test(NAME blender_addon
           COMMAND blender -b --factory-startup --python-exit-code 1
                   --python "${CMAKE_CURRENT_SOURCE_DIR}/blender/addon_check.py" --
                   "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/blender_addon.png")
  set_tests_properties(blender_addon PROPERTIES LABELS cli TIMEOUT 600
                       ENVIRONMENT "SERPENTINE_PYTHONPATH=${CMAKE_BINARY_DIR}/python"
                       PASS_REGULAR_EXPRESSION "addon_check: passed")
endif()
