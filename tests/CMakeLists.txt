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
  SOURCES curve/test_path.cpp curve/test_nurbs.cpp curve/test_depth_frames.cpp curve/test_snaking_curve.cpp
  LIBS serpentine_curve)
serpentine_test(test_model LABEL unit SOURCES model/test_scene.cpp LIBS serpentine_model)
serpentine_test(test_cli LABEL cli SOURCES cli/test_cli.cpp LIBS serpentine_curve nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE SERPENTINE_BIN="$<TARGET_FILE:serpentine>")
add_dependencies(test_cli serpentine)

if(SERPENTINE_BENCHMARKS)
  add_subdirectory(bench)
endif()
