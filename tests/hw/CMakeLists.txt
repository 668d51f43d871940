# Kinect driver and fakenect recorder (issue 6). No hardware needed: the driver is exercised
# through Debian's fakenect libfreenect.so, which replays a recorded directory (FAKENECT_PATH)
# through the real libfreenect API.
#
# Wiring (one executable, three ctest steps, selected with --gtest_filter):
#  1. hw_kinect_units: conversion round trip, file format, driver without a device (real
#     libfreenect, normal environment);
#  2. hw_fakenect_record (FIXTURES_SETUP kinect_fakenect): renders the simulated fridge sequence
#     and writes it as a fakenect dataset into ${FAKENECT_DIR};
#  3. hw_fakenect_replay (FIXTURES_REQUIRED kinect_fakenect): a separate process started with
#     FAKENECT_PATH=${FAKENECT_DIR} and LD_LIBRARY_PATH=<libdir>/fakenect, so the dynamic loader
#     resolves libfreenect.so.0.5 to fakenect's; it checks that (KinectDriver::library_path()),
#     replays the dataset through KinectDriver and compares with a fresh (deterministic,
#     noise-free) render of the same frames.
# Two processes are needed because the library is chosen when the process starts, and the
# dataset must exist before fakenect's freenect_init() reads it.
find_package(PCL 1.12 REQUIRED COMPONENTS common filters)

add_executable(test_kinect_fakenect test_kinect_fakenect.cpp)
target_link_libraries(test_kinect_fakenect PRIVATE skinaid::hw skinaid::sim ${PCL_LIBRARIES}
                      GTest::gtest GTest::gtest_main)
target_include_directories(test_kinect_fakenect PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_include_directories(test_kinect_fakenect SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(test_kinect_fakenect PRIVATE ${PCL_DEFINITIONS}
  SKINAID_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SKINAID_CALIB_DIR="${PROJECT_SOURCE_DIR}/calib"
  SKINAID_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  SKINAID_BINARY_DIR="${PROJECT_BINARY_DIR}")
skinaid_warnings(test_kinect_fakenect)

set(FAKENECT_DIR ${CMAKE_CURRENT_BINARY_DIR}/fakenect_fridge)
find_file(SKINAID_FAKENECT_LIBRARY libfreenect.so.0.5
          PATHS ${FREENECT_LIBDIR}/fakenect /usr/lib/x86_64-linux-gnu/fakenect NO_DEFAULT_PATH)

add_test(NAME hw_kinect_units
         COMMAND test_kinect_fakenect --gtest_filter=KinectDepth.*:FakenectFormat.*:KinectDriver.*
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

if(SKINAID_FAKENECT_LIBRARY)
  get_filename_component(fakenect_libdir ${SKINAID_FAKENECT_LIBRARY} DIRECTORY)
  add_test(NAME hw_fakenect_record
           COMMAND test_kinect_fakenect --gtest_filter=FakenectSequence.Record
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(hw_fakenect_record PROPERTIES
    FIXTURES_SETUP kinect_fakenect
    ENVIRONMENT "SKINAID_FAKENECT_DIR=${FAKENECT_DIR}")
  add_test(NAME hw_fakenect_replay
           COMMAND test_kinect_fakenect --gtest_filter=FakenectSequence.Replay*
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(hw_fakenect_replay PROPERTIES
    FIXTURES_REQUIRED kinect_fakenect
    TIMEOUT 60
    ENVIRONMENT "SKINAID_FAKENECT_DIR=${FAKENECT_DIR};FAKENECT_PATH=${FAKENECT_DIR};FAKENECT_LOOP=0;SKINAID_FAKENECT_LIBRARY=${SKINAID_FAKENECT_LIBRARY}"
    ENVIRONMENT_MODIFICATION "LD_LIBRARY_PATH=path_list_prepend:${fakenect_libdir}")
else()
  message(WARNING "fakenect's libfreenect.so.0.5 not found: the Kinect replay tests are not registered")
endif()

# Issue 8: the physical skin and operator devices, one fragment per part.
include(${CMAKE_CURRENT_LIST_DIR}/i2c.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/link.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/input.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/skin.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/openni2_sim_driver/openni2.cmake)  # OpenNI2 driver via an emulated device (issue 6)
