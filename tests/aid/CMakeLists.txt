skinaid_test(test_aid_params SOURCES test_params.cpp LIBS skinaid::aid)
skinaid_test(test_aid_link_network SOURCES test_link_network.cpp LIBS skinaid::aid)
skinaid_test(test_aid_proximity_ratio SOURCES test_proximity_ratio.cpp LIBS skinaid::aid)
skinaid_test(test_aid_limiter SOURCES test_limiter.cpp LIBS skinaid::aid)
skinaid_test(test_aid_feedback SOURCES test_feedback.cpp LIBS skinaid::aid)
skinaid_test(test_aid_audio SOURCES test_audio.cpp LIBS skinaid::aid)
skinaid_test(test_aid_weight_set SOURCES test_weight_set.cpp LIBS skinaid::aid)
skinaid_test(test_aid_controller SOURCES test_controller.cpp LIBS skinaid::aid)
skinaid_test(test_aid_replay SOURCES test_replay.cpp LIBS skinaid::aid)
skinaid_test(test_aid_ssm SOURCES test_ssm.cpp LIBS skinaid::aid)

# Generative property tests (RapidCheck, Debian librapidcheck-dev: CMake package `rapidcheck`,
# targets rapidcheck and rapidcheck_gtest). Without it the tests are not built, and configure
# says so.
find_package(rapidcheck CONFIG QUIET)
if(rapidcheck_FOUND)
  skinaid_test(test_aid_properties SOURCES test_properties.cpp
    LIBS skinaid::aid rapidcheck rapidcheck_gtest)
else()
  message(WARNING "rapidcheck not found (install librapidcheck-dev): the aid property tests "
                  "(test_aid_properties, docs/ssm.md) are not built")
endif()
