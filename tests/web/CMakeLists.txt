# Tests of the browser page: the static serving (unit) and the page in Debian's chromium (integration).
add_executable(test_web_assets web_assets_test.cpp)
target_link_libraries(test_web_assets PRIVATE millkin_server_testing GTest::gtest_main)
target_include_directories(test_web_assets PRIVATE ${PROJECT_SOURCE_DIR}/tests/server)
# harness.hpp (raw_http) names these; this test starts no millkin server of its own.
target_compile_definitions(test_web_assets PRIVATE MILLKIN_API_DIR="${PROJECT_SOURCE_DIR}/api"
  MILLKIN_TEST_SCHEMA_DIR="${PROJECT_SOURCE_DIR}/tests/server/schemas" MILLKIN_TEST_SERVER_BIN="$<TARGET_FILE:millkin-test-server>")
gtest_discover_tests(test_web_assets PROPERTIES LABELS unit)

# web_page: millkin-server with a token, chromium driven by playwright-core (npm ci from the committed
# package-lock.json as a fixture); screenshots of every view go to build/tests/web/screenshots.
option(MILLKIN_WEB_TEST "Test the web page in Debian's chromium (needs node, npm and chromium)" ON)
if(MILLKIN_WEB AND MILLKIN_WEB_TEST)
  find_program(MILLKIN_NODE node)
  find_program(MILLKIN_NPM npm)
  find_program(MILLKIN_CHROMIUM chromium PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(MILLKIN_H5DUMP h5dump)
  set(web_test_dir ${PROJECT_BINARY_DIR}/tests/web)
  set(missing "")
  foreach(tool NODE NPM CHROMIUM H5DUMP)
    if(NOT MILLKIN_${tool} OR NOT EXISTS "${MILLKIN_${tool}}")
      string(TOLOWER ${tool} name)
      string(APPEND missing " ${name}")
    endif()
  endforeach()
  if(missing STREQUAL "")
    foreach(f package.json package-lock.json web_page.test.mjs study-tiny.json)
      configure_file(${CMAKE_CURRENT_SOURCE_DIR}/${f} ${web_test_dir}/${f} COPYONLY)
    endforeach()
    add_test(NAME web_npm_ci COMMAND ${MILLKIN_NPM} ci --no-audit --no-fund --loglevel=error
             WORKING_DIRECTORY ${web_test_dir})
    set_tests_properties(web_npm_ci PROPERTIES FIXTURES_SETUP web_node_modules LABELS integration)
    add_test(NAME web_page
             COMMAND ${MILLKIN_NODE} web_page.test.mjs --server $<TARGET_FILE:millkin-server> --chromium ${MILLKIN_CHROMIUM}
                     --h5dump ${MILLKIN_H5DUMP} --examples ${PROJECT_SOURCE_DIR}/examples --screenshots ${web_test_dir}/screenshots
             WORKING_DIRECTORY ${web_test_dir})
    set_tests_properties(web_page PROPERTIES FIXTURES_REQUIRED web_node_modules LABELS integration TIMEOUT 600)
  else()
    # Not a skip: CI installs these (scripts/install-deps.sh), so their absence is a failure to see.
    add_test(NAME web_page COMMAND sh -c "echo 'web_page cannot run: missing${missing}; bash scripts/install-deps.sh installs them, or configure with -DMILLKIN_WEB_TEST=OFF to leave this test out'; exit 1")
    set_tests_properties(web_page PROPERTIES LABELS integration)
  endif()
endif()
