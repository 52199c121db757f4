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
  MILLKIN_TEST_SERVER_BIN="$<TARGET_FILE:millkin-test-server>"
  MILLKIN_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

add_executable(test_server_unit store_test.cpp store_readers_test.cpp schema_validator_test.cpp resource_limits_test.cpp result_file_test.cpp
               slurm_job_executor_test.cpp)
target_link_libraries(test_server_unit PRIVATE millkin_server_testing GTest::gtest_main)
target_compile_definitions(test_server_unit PRIVATE ${server_test_definitions})
gtest_discover_tests(test_server_unit PROPERTIES LABELS unit)

add_executable(test_server_api api_test.cpp crash_recovery_test.cpp client_test.cpp engine_jobs_test.cpp
               hostile_request_test.cpp spec_security_test.cpp
               result_storage_test.cpp protocol_test.cpp slow_client_test.cpp)
target_link_libraries(test_server_api PRIVATE millkin_server_testing millkin_engine GTest::gtest_main)
target_compile_definitions(test_server_api PRIVATE ${server_test_definitions})
add_dependencies(test_server_api millkin-test-server millkin)
target_compile_definitions(test_server_api PRIVATE MILLKIN_CLIENT_BIN="$<TARGET_FILE:millkin>")
gtest_discover_tests(test_server_api PROPERTIES LABELS integration)

# Contract test (tests/contract): every response of the real server validated against api/openapi.yaml
# with ajv. `npm ci` (from the committed package-lock.json) runs as a ctest fixture in the build tree.
find_program(MILLKIN_NODE node)
find_program(MILLKIN_NPM npm)
set(contract_dir ${PROJECT_BINARY_DIR}/tests/contract)
if(MILLKIN_NODE AND MILLKIN_NPM)
  foreach(f package.json package-lock.json contract.mjs)
    configure_file(${PROJECT_SOURCE_DIR}/tests/contract/${f} ${contract_dir}/${f} COPYONLY)
  endforeach()
  add_test(NAME contract_npm_ci COMMAND ${MILLKIN_NPM} ci --no-audit --no-fund --loglevel=error
           WORKING_DIRECTORY ${contract_dir})
  set_tests_properties(contract_npm_ci PROPERTIES FIXTURES_SETUP contract_node_modules LABELS integration)
  add_test(NAME contract_openapi
           COMMAND ${MILLKIN_NODE} contract.mjs $<TARGET_FILE:millkin-test-server> ${PROJECT_SOURCE_DIR}/api
                   ${CMAKE_CURRENT_SOURCE_DIR}/schemas
           WORKING_DIRECTORY ${contract_dir})
  set_tests_properties(contract_openapi PROPERTIES FIXTURES_REQUIRED contract_node_modules LABELS integration)
elseif(MILLKIN_ALLOW_NO_CONTRACT_TEST)
  add_test(NAME contract_openapi COMMAND sh -c "echo 'contract test skipped: node and npm are not installed'; exit 77")
  set_tests_properties(contract_openapi PROPERTIES SKIP_RETURN_CODE 77 LABELS integration)
else()
  # The contract test must not quietly vanish from CI: scripts/install-deps.sh installs node and npm.
  message(FATAL_ERROR "node and npm are needed for the contract test (bash scripts/install-deps.sh installs them); "
                      "-DMILLKIN_ALLOW_NO_CONTRACT_TEST=ON builds without it")
endif()

# ThreadSanitizer (-DMILLKIN_SANITIZE=thread, build-tsan/): the HTTP, worker-pool, crash-recovery and client
# tests over the test processes, without the engine (whose OpenMP runtime TSan cannot see into).
if(MILLKIN_SANITIZE STREQUAL "thread")
  add_executable(test_server_tsan api_test.cpp crash_recovery_test.cpp client_test.cpp hostile_request_test.cpp)
  target_link_libraries(test_server_tsan PRIVATE millkin_server_testing GTest::gtest_main)
  target_compile_definitions(test_server_tsan PRIVATE ${server_test_definitions} MILLKIN_CLIENT_BIN="$<TARGET_FILE:millkin>")
  add_dependencies(test_server_tsan millkin-test-server millkin)
  gtest_discover_tests(test_server_tsan TEST_SUFFIX .tsan PROPERTIES LABELS tsan
                       ENVIRONMENT "TSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp")
endif()
