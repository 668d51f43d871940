# The robot station's Kinect depth source after its stream ends (test_depth_kinect.cpp). Included
# from tests/net/CMakeLists.txt. Like hw_fakenect_replay (tests/hw/CMakeLists.txt) each test runs
# in a process started with LD_LIBRARY_PATH on fakenect's libfreenect.so (the library is chosen
# when the process starts), one test per process (fakenect's context is process-global); the
# test writes its recording before KinectDepth opens it. Domains 211, 212.
find_package(PCL 1.12 REQUIRED COMPONENTS common filters)
add_executable(test_net_depth_kinect ${CMAKE_CURRENT_LIST_DIR}/test_depth_kinect.cpp)
target_link_libraries(test_net_depth_kinect PRIVATE skinaid::net GTest::gtest GTest::gtest_main)
target_include_directories(test_net_depth_kinect PRIVATE ${PROJECT_SOURCE_DIR}/tests
                           ${PROJECT_SOURCE_DIR}/src)
target_include_directories(test_net_depth_kinect SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(test_net_depth_kinect PRIVATE
  SKINAID_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SKINAID_CALIB_DIR="${PROJECT_SOURCE_DIR}/calib")
skinaid_warnings(test_net_depth_kinect)
find_file(SKINAID_NET_FAKENECT_LIBRARY libfreenect.so.0.5
          PATHS ${FREENECT_LIBDIR}/fakenect /usr/lib/x86_64-linux-gnu/fakenect NO_DEFAULT_PATH)
if(SKINAID_NET_FAKENECT_LIBRARY)
  get_filename_component(_net_fakenect_libdir ${SKINAID_NET_FAKENECT_LIBRARY} DIRECTORY)
  foreach(_case InputsBecomeUnknownAfterMaxAgeOnceTheStreamEnds RequiredDepthStopsTheArmWhenStale)
    add_test(NAME net_depth_kinect_${_case}
             COMMAND test_net_depth_kinect --gtest_filter=KinectDepthAge.${_case}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(net_depth_kinect_${_case} PROPERTIES
      TIMEOUT 120 LABELS net
      ENVIRONMENT "FAKENECT_LOOP=0;SKINAID_FAKENECT_LIBRARY=${SKINAID_NET_FAKENECT_LIBRARY}"
      ENVIRONMENT_MODIFICATION "LD_LIBRARY_PATH=path_list_prepend:${_net_fakenect_libdir}")
  endforeach()
else()
  message(WARNING "fakenect's libfreenect.so.0.5 not found: the Kinect depth age tests are not registered")
endif()
