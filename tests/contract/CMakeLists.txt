# Schema-vs-engine parity (tests/contract/schema_walk.hpp); the node contract test of the HTTP API is
# registered in tests/server/CMakeLists.txt (it needs the server binary).
add_executable(test_schema_parity dem_impact_schema_test.cpp pbm_study_schema_test.cpp registry_schema_test.cpp)
target_link_libraries(test_schema_parity PRIVATE millkin_study GTest::gtest_main)
target_compile_definitions(test_schema_parity PRIVATE MILLKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# GCC 12 reports a false -Wrestrict inside valijson's json_pointer.hpp (std::string::replace inlined).
target_compile_options(test_schema_parity PRIVATE -Wno-restrict)
gtest_discover_tests(test_schema_parity PROPERTIES LABELS unit)
