add_executable(test_common job_context_test.cpp validation_test.cpp spec_reader_test.cpp run_program_test.cpp
            fnv1a64_test.cpp)
target_link_libraries(test_common PRIVATE millkin_common GTest::gtest_main)
gtest_discover_tests(test_common PROPERTIES LABELS unit)
