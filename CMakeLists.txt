cmake_minimum_required(VERSION 3.16)
# C is enabled on purpose: PCL's CMake config loads VTK, which needs MPI's C target.
project(skinaid VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_SHARED_LIBS "Build the skinaid module libraries as shared libraries" ON)
option(SKINAID_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SKINAID_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SKINAID_BUILD_FUZZ "Build the libFuzzer targets (needs clang++ and libclang-rt-dev)" ON)
# Set by tools/test.sh in its sanitizer trees: the tests then leave malloc to the sanitizer
# (no malloc-counting replacement; the C-allocation proofs are skipped, operator new is still
# counted).
option(SKINAID_SANITIZED "The build is instrumented by a sanitizer (ASan, UBSan or TSan)" OFF)
option(SKINAID_BUILD_TOOLS "Build the skinaid command-line program" ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/tools/cmake)
include(SkinaidModule)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)

# Installed binaries and libraries find the installed libraries wherever the prefix is moved.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR};$ORIGIN")
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

add_subdirectory(src)

if(SKINAID_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

if(SKINAID_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- installable package: find_package(skinaid) ----
install(DIRECTORY include/skinaid DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY calib DESTINATION ${CMAKE_INSTALL_DATADIR}/skinaid)
install(EXPORT skinaidTargets NAMESPACE skinaid::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skinaid)
configure_package_config_file(tools/cmake/skinaidConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/skinaidConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skinaid
  PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/skinaidConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/skinaidConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/skinaidConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/skinaid)
