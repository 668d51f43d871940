# Tests: net validity (issue 9). Included from tests/net/CMakeLists.txt.
skinaid_test(test_clock_sync SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_clock_sync.cpp
  LIBS skinaid::net)
skinaid_test(test_stop_ramp SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_stop_ramp.cpp
  LIBS skinaid::net)
skinaid_test(test_command_validity SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_command_validity.cpp
  LIBS skinaid::net)
# Generative property tests (RapidCheck, Debian librapidcheck-dev).
find_package(rapidcheck QUIET)
if(rapidcheck_FOUND)
  skinaid_test(test_safety_properties
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_safety_properties.cpp
    LIBS skinaid::net rapidcheck)
else()
  message(STATUS "RapidCheck not found: test_safety_properties is not built "
                 "(Debian: librapidcheck-dev)")
endif()
