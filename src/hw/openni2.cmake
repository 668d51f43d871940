# skinaid_hw: optional OpenNI2 depth driver (issue 6). Included from src/CMakeLists.txt.
# SKINAID_WITH_OPENNI2 defaults to ON when OpenNI2 is found (pkg-config libopenni2, Debian
# libopenni2-dev, or the header and library); OFF leaves skinaid_hw without it and defines
# nothing. When ON, skinaid_hw gets the PUBLIC definition SKINAID_HAVE_OPENNI2=1 so that users
# of include/skinaid/hw/openni2.hpp (tools/cmd_perceive.cpp) can tell. OpenNI2 itself stays
# private: openni2.hpp does not include OpenNI.h.
find_package(PkgConfig QUIET)
set(_skinaid_openni2_found OFF)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(SKINAID_OPENNI2 QUIET IMPORTED_TARGET GLOBAL libopenni2)
  if(SKINAID_OPENNI2_FOUND)
    set(_skinaid_openni2_found ON)
  endif()
endif()
if(NOT _skinaid_openni2_found)
  find_path(SKINAID_OPENNI2_INCLUDE_DIR OpenNI.h PATH_SUFFIXES openni2)
  find_library(SKINAID_OPENNI2_LIBRARY NAMES OpenNI2)
  if(SKINAID_OPENNI2_INCLUDE_DIR AND SKINAID_OPENNI2_LIBRARY AND NOT TARGET PkgConfig::SKINAID_OPENNI2)
    add_library(PkgConfig::SKINAID_OPENNI2 INTERFACE IMPORTED GLOBAL)
    set_target_properties(PkgConfig::SKINAID_OPENNI2 PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${SKINAID_OPENNI2_INCLUDE_DIR}"
      INTERFACE_LINK_LIBRARIES "${SKINAID_OPENNI2_LIBRARY}")
    set(_skinaid_openni2_found ON)
  endif()
endif()
option(SKINAID_WITH_OPENNI2 "Build the OpenNI2 depth driver (hw/openni2.hpp)" ${_skinaid_openni2_found})
if(SKINAID_WITH_OPENNI2)
  if(NOT _skinaid_openni2_found)
    message(FATAL_ERROR "SKINAID_WITH_OPENNI2=ON but OpenNI2 was not found: install "
                        "libopenni2-dev or configure with -DSKINAID_WITH_OPENNI2=OFF")
  endif()
  find_package(Threads REQUIRED)
  target_sources(skinaid_hw PRIVATE ${CMAKE_CURRENT_LIST_DIR}/openni2.cpp)
  target_link_libraries(skinaid_hw PRIVATE PkgConfig::SKINAID_OPENNI2 Threads::Threads ${CMAKE_DL_LIBS})
  target_compile_definitions(skinaid_hw PUBLIC SKINAID_HAVE_OPENNI2=1)
  message(STATUS "skinaid: OpenNI2 depth driver enabled")
else()
  message(STATUS "skinaid: OpenNI2 depth driver disabled (SKINAID_WITH_OPENNI2=OFF)")
endif()
