find_package(GTest REQUIRED)
include(GoogleTest)

# Data paths are passed from CMake, never guessed at run time.
set(SKINAID_SOURCE_DIR ${PROJECT_SOURCE_DIR})
if(SKINAID_SANITIZED)
  add_compile_definitions(SKINAID_SANITIZED=1)  # every test target below (tests/support/)
endif()

# skinaid_test(<name> SOURCES ... LIBS ... [LABELS ...])
function(skinaid_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    SKINAID_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SKINAID_CALIB_DIR="${PROJECT_SOURCE_DIR}/calib"
    SKINAID_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    SKINAID_BINARY_DIR="${PROJECT_BINARY_DIR}")
  skinaid_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${name}/"
    PROPERTIES LABELS "${T_LABELS}" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endfunction()

add_subdirectory(core)
add_subdirectory(model)
add_subdirectory(skin)
add_subdirectory(aid)
add_subdirectory(sim)
add_subdirectory(arm)
add_subdirectory(perception)
add_subdirectory(hw)
add_subdirectory(vision)
add_subdirectory(net)
if(SKINAID_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
add_subdirectory(install)
if(SKINAID_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(SKINAID_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
