# Tests of pbm/ (see tests/CMakeLists.txt for labels). The fits and the largest grid run as "integration".
add_executable(test_pbm
  grid_breakage_test.cpp exact_solver_test.cpp time_warp_test.cpp jacobian_test.cpp robustness_test.cpp
  spec_test.cpp schema_test.cpp fit_test.cpp process_test.cpp bounded_solve_test.cpp mass_balance_test.cpp
  geometric_breakage_test.cpp sensitivity_test.cpp power_avx2_test.cpp blocked_columns_test.cpp weighted_sums_test.cpp
  fit_shared_errors_test.cpp vectorised_serial_ops_test.cpp)
target_link_libraries(test_pbm PRIVATE millkin_pbm GTest::gtest_main)
target_compile_definitions(test_pbm PRIVATE MILLKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_pbm TEST_FILTER "-*Fit*:*FourHundred*" PROPERTIES LABELS unit)
gtest_discover_tests(test_pbm TEST_FILTER "*Fit*:*FourHundred*" TEST_SUFFIX .integration PROPERTIES LABELS integration)
# GCC 12 false positive inside libstdc++ when inlining valijson: -Wrestrict in std::string (GCC bug 105329).
# (-Wmaybe-uninitialized in std::regex under the sanitizers is silenced centrally.)
set_source_files_properties(schema_test.cpp PROPERTIES COMPILE_OPTIONS "-Wno-restrict")
