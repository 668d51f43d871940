# Tests: safe defaults of the robot station (station files, DDS Security beyond loopback).
# Included from tests/net/CMakeLists.txt. Domains 213, 214.
skinaid_test(test_net_station_safety SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_station_safety.cpp
  LIBS skinaid::net LABELS net)
# A remote identity without command permission against the real stations (skinaid binary).
if(TARGET skinaid)
  skinaid_test(test_net_security_station
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_security_station.cpp LIBS skinaid::net LABELS net)
  add_dependencies(test_net_security_station skinaid)
endif()
