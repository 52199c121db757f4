# Tests of server/ (see tests/CMakeLists.txt for labels).
add_library(millkin_server_testing STATIC test_processes.cpp)
target_link_libraries(millkin_server_testing PUBLIC millkin_server)
target_include_directories(millkin_server_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# The real server binary over the test processes (crash recovery, contract test, benchmark).
add_executable(millkin-test-server test_server_main.cpp)
target_link_libraries(millkin-test-server PRIVATE millkin_server_testing)

set(server_test_definitions
  MILLKIN_API_DIR="${PROJECT_SOURCE_DIR}/api"
  MILLKIN_TEST_SCHEMA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/schemas"
  MILLKIN_TEST_SERVER_BIN="$<TARGET_FILE:millkin-test-server>")

add_executable(test_server_unit store_test.cpp schema_validator_test.cpp resource_limits_test.cpp result_file_test.cpp)
target_link_libraries(test_server_unit PRIVATE millkin_server_testing GTest::gtest_main)
target_compile_definitions(test_server_unit PRIVATE ${server_test_definitions})
gtest_discover_tests(test_server_unit PROPERTIES LABELS unit)

add_executable(test_server_api api_test.cpp crash_recovery_test.cpp)
target_link_libraries(test_server_api PRIVATE millkin_server_testing GTest::gtest_main)
target_compile_definitions(test_server_api PRIVATE ${server_test_definitions})
add_dependencies(test_server_api millkin-test-server)
gtest_discover_tests(test_server_api PROPERTIES LABELS integration)
