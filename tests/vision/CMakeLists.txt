skinaid_test(test_vision_tags SOURCES test_tags.cpp LIBS skinaid::vision)
skinaid_test(test_vision_calibration SOURCES test_calibration.cpp LIBS skinaid::vision)
