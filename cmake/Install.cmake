# `cmake --install build --prefix P` installs the library API as a CMake package (find_package(UniPlane)
# with CMAKE_PREFIX_PATH=P; the imported target UniPlane::uniplane), the `uniplane` CLI and the bundled
# model:
#   P/include/uniplane/reconstructor.h, P/include/engine/util/error.h the public header and its Error type
#   P/lib/libuniplane_{api,host,host_io,engine,engine_io}.a         static libraries (shaders embedded)
#   P/lib/cmake/UniPlane/                                           config, version and target files
#   P/share/uniplane/models/uniplane-cpu.safetensors                the bundled model
#   P/bin/uniplane
# The library looks for the model under the CMAKE_INSTALL_PREFIX it was configured with (not relocatable);
# the config file also gives its path as UniPlane_BUNDLED_MODEL, computed from where the package is found.
include(CMakePackageConfigHelpers)

set(UNIPLANE_MODELS_INSTALL_DIR "${CMAKE_INSTALL_DATADIR}/uniplane/models")
set(UNIPLANE_CMAKE_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/UniPlane")

install(TARGETS uniplane_api uniplane_host uniplane_host_io uniplane_engine uniplane_engine_io uniplane_warnings
        EXPORT UniPlaneTargets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(TARGETS uniplane RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(FILES "${PROJECT_SOURCE_DIR}/include/uniplane/reconstructor.h"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/uniplane")
install(FILES "${PROJECT_SOURCE_DIR}/engine/util/error.h" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/engine/util")
install(FILES "${PROJECT_SOURCE_DIR}/models/uniplane-cpu.safetensors" DESTINATION "${UNIPLANE_MODELS_INSTALL_DIR}")
install(EXPORT UniPlaneTargets NAMESPACE UniPlane:: DESTINATION "${UNIPLANE_CMAKE_INSTALL_DIR}")

set(UNIPLANE_BUNDLED_MODEL_INSTALL "${UNIPLANE_MODELS_INSTALL_DIR}/uniplane-cpu.safetensors")
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/UniPlaneConfig.cmake.in"
                              "${PROJECT_BINARY_DIR}/UniPlaneConfig.cmake"
                              INSTALL_DESTINATION "${UNIPLANE_CMAKE_INSTALL_DIR}"
                              PATH_VARS UNIPLANE_BUNDLED_MODEL_INSTALL)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/UniPlaneConfigVersion.cmake"
                                 VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/UniPlaneConfig.cmake" "${PROJECT_BINARY_DIR}/UniPlaneConfigVersion.cmake"
        DESTINATION "${UNIPLANE_CMAKE_INSTALL_DIR}")
