find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(skinaid skinaid.cpp cmd_model.cpp cmd_skin.cpp cmd_report.cpp cmd_sensor.cpp
  cmd_audio.cpp cmd_replay.cpp cmd_scene.cpp cmd_simulate.cpp cmd_experiment.cpp cmd_perceive.cpp
  cmd_servo.cpp cmd_calibrate.cpp cmd_hw.cpp cmd_hw_i2c.cpp cmd_hw_serial.cpp
  cmd_security.cpp cmd_stations.cpp cmd_soak.cpp)
find_package(PCL 1.12 REQUIRED COMPONENTS common io filters)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
target_link_libraries(skinaid PRIVATE skinaid::sim skinaid::aid skinaid::skin skinaid::perception
  skinaid::hw skinaid::vision skinaid::net CLI11::CLI11 nlohmann_json::nlohmann_json ${PCL_LIBRARIES}
  ${OpenCV_LIBS})
target_include_directories(skinaid SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(skinaid PRIVATE ${PCL_DEFINITIONS})
target_compile_definitions(skinaid PRIVATE
  SKINAID_DEFAULT_CALIB_DIR="${PROJECT_SOURCE_DIR}/calib"
  SKINAID_INSTALLED_CALIB_DIR="${CMAKE_INSTALL_FULL_DATADIR}/skinaid/calib")
skinaid_warnings(skinaid)
set_target_properties(skinaid PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS skinaid RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
