# Tests of dem/ (see tests/CMakeLists.txt for labels).
add_executable(test_dem_unit contact_laws_test.cpp scene_test.cpp bed_test.cpp extremes_test.cpp aggregates_test.cpp
  impact_record_json_test.cpp spec_paths_test.cpp restitution_test.cpp tangential_stiffness_test.cpp
  cost_estimate_test.cpp bed_hash_test.cpp verlet_passes_test.cpp)
target_link_libraries(test_dem_unit PRIVATE millkin_dem GTest::gtest_main)
target_compile_definitions(test_dem_unit PRIVATE MILLKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_dem_unit PROPERTIES LABELS unit)

add_executable(test_dem_integration integration_test.cpp threads_test.cpp)
target_link_libraries(test_dem_integration PRIVATE millkin_dem GTest::gtest_main)
gtest_discover_tests(test_dem_integration PROPERTIES LABELS integration)
