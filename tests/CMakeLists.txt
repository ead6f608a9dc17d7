find_package(GTest REQUIRED)
include(GoogleTest)

function(demcal_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE demcal_cli GTest::gtest GTest::gtest_main)
  demcal_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endfunction()

demcal_test(measure_test unit dem/measure_test.cpp)
