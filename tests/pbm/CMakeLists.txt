# Tests of pbm/ (see tests/CMakeLists.txt for labels).
add_executable(test_pbm
  grid_breakage_test.cpp exact_solver_test.cpp time_warp_test.cpp jacobian_test.cpp robustness_test.cpp
  spec_test.cpp fit_test.cpp process_test.cpp)
target_link_libraries(test_pbm PRIVATE millkin_pbm GTest::gtest_main)
target_compile_definitions(test_pbm PRIVATE MILLKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_pbm PROPERTIES LABELS unit)
