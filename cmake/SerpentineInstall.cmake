# install(EXPORT): every serpentine_<x> library (as serpentine::<x>), the public headers and
# SerpentineConfig.cmake, so another CMake project can find_package(Serpentine) and link
# serpentine::pipeline (tests/install/ builds one in CI).
include(CMakePackageConfigHelpers)
get_property(serpentine_libraries GLOBAL PROPERTY SERPENTINE_LIBRARIES)
# serpentine_stb and serpentine_volume_openvdb: interface targets of ours that static libraries link
# privately (their link dependencies travel with the export; the private header does not).
install(TARGETS ${serpentine_libraries} serpentine_stb serpentine_volume_openvdb EXPORT SerpentineTargets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
        INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/serpentine" "${PROJECT_SOURCE_DIR}/exporters/include/serpentine"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
set(config_dir "${CMAKE_INSTALL_LIBDIR}/cmake/Serpentine")
install(EXPORT SerpentineTargets NAMESPACE serpentine:: DESTINATION "${config_dir}")
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/SerpentineConfig.cmake.in"
                              "${PROJECT_BINARY_DIR}/SerpentineConfig.cmake" INSTALL_DESTINATION "${config_dir}")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/SerpentineConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/SerpentineConfig.cmake" "${PROJECT_BINARY_DIR}/SerpentineConfigVersion.cmake"
              "${PROJECT_SOURCE_DIR}/cmake/SerpentineDependencies.cmake" DESTINATION "${config_dir}")
