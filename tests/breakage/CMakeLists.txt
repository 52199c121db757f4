# Tests of breakage/ (see tests/CMakeLists.txt for labels). Synthetic impact records, no DEM.
add_executable(test_breakage impact_breakage_rate_test.cpp energy_partition_test.cpp mechanistic_effectiveness_test.cpp
               stopping_rule_test.cpp)
target_link_libraries(test_breakage PRIVATE millkin_breakage GTest::gtest_main)
gtest_discover_tests(test_breakage PROPERTIES LABELS unit)
