skinaid_test(test_vision_tags SOURCES test_tags.cpp LIBS skinaid::vision)
