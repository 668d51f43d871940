# skinaid_net: stations on Cyclone DDS (issue 9). Included from src/CMakeLists.txt.
# IDL (ROS 2 wire-compatible messages + skinaid's own) compiled with idlc at build time.
find_package(CycloneDDS REQUIRED)
set(SKINAID_NET_IDL
  ${CMAKE_CURRENT_LIST_DIR}/idl/builtin_interfaces.idl
  ${CMAKE_CURRENT_LIST_DIR}/idl/std_msgs.idl
  ${CMAKE_CURRENT_LIST_DIR}/idl/geometry_msgs.idl
  ${CMAKE_CURRENT_LIST_DIR}/idl/sensor_msgs.idl
  ${CMAKE_CURRENT_LIST_DIR}/idl/skinaid_msgs.idl)
idlc_generate(TARGET skinaid_net_idl FILES ${SKINAID_NET_IDL}
  INCLUDES ${CMAKE_CURRENT_LIST_DIR}/idl DEFAULT_EXTENSIBILITY final)
skinaid_add_module(net
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/dds.cpp ${CMAKE_CURRENT_LIST_DIR}/topics.cpp
          ${CMAKE_CURRENT_LIST_DIR}/station_config.cpp ${CMAKE_CURRENT_LIST_DIR}/robot_station.cpp
          ${CMAKE_CURRENT_LIST_DIR}/operator_station.cpp ${CMAKE_CURRENT_LIST_DIR}/si1143_skin.cpp
          ${CMAKE_CURRENT_LIST_DIR}/depth_publisher.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sensor_encoding.cpp ${CMAKE_CURRENT_LIST_DIR}/soak.cpp
  PUBLIC_DEPS skinaid::arm skinaid::hw skinaid::sim CycloneDDS::ddsc
  PRIVATE_DEPS skinaid_net_idl)
# JPEG encoding of camera images (sensor_encoding.cpp): libjpeg-turbo's libjpeg API (Debian
# libjpeg62-turbo-dev), private to the module.
find_package(JPEG REQUIRED)
target_link_libraries(skinaid_net PRIVATE JPEG::JPEG)
# The generated C is not ours: no project warnings on it. Its headers are needed by net's
# tests too (wire-format checks), so the include directory is public in the build tree.
get_target_property(_skinaid_idl_src skinaid_net_idl INTERFACE_SOURCES)
set_source_files_properties(${_skinaid_idl_src} PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(skinaid_net SYSTEM PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
# Installed headers of the generated types: next to topics.hpp, which includes them with quotes
# (found relative to topics.hpp, so a consumer needs no extra include directory; include them
# directly as <skinaid/net/sensor_msgs.h>). The net headers themselves are installed with
# include/skinaid by the top-level CMakeLists.txt.
set(_skinaid_idl_headers)
foreach(_idl ${SKINAID_NET_IDL})
  get_filename_component(_name ${_idl} NAME_WE)
  list(APPEND _skinaid_idl_headers ${CMAKE_CURRENT_BINARY_DIR}/${_name}.h)
endforeach()
install(FILES ${_skinaid_idl_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skinaid/net)
# The robot station's depth publisher poses the robot for its renderer with
# perception::RobotGeometry (pcl::PointCloud in its header): PCL's headers for that file only.
set(_skinaid_pcl_isystem "")
foreach(_d ${PCL_INCLUDE_DIRS})
  list(APPEND _skinaid_pcl_isystem -isystem ${_d})
endforeach()
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/depth_publisher.cpp PROPERTIES
  COMPILE_OPTIONS "${_skinaid_pcl_isystem}")
