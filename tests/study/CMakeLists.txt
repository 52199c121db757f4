# Tests of study/ (see tests/CMakeLists.txt for labels).
add_executable(test_study impact_cache_test.cpp local_impact_executor_test.cpp slurm_executor_test.cpp executor_spec_test.cpp study_spec_test.cpp
  bed_sweep_test.cpp effectiveness_fit_test.cpp fit_spec_test.cpp study_runner_test.cpp study_schema_test.cpp
  slurm_dem_end_to_end_test.cpp pbm_bounds_test.cpp bed_analysis_test.cpp)
target_link_libraries(test_study PRIVATE millkin_study GTest::gtest_main)
target_compile_definitions(test_study PRIVATE MILLKIN_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}" MILLKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MILLKIN_RUN="$<TARGET_FILE:millkin-run>")
# slurm_dem_end_to_end_test.cpp runs the real runner as the array tasks' program.
add_dependencies(test_study millkin-run)
gtest_discover_tests(test_study PROPERTIES LABELS unit)
# GCC 12 reports a false -Wrestrict inside valijson's json_pointer.hpp (std::string::replace inlined).
set_source_files_properties(study_schema_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-restrict)
# The study on the real DEM (about 50 s of CPU): integration, so the sanitizer pass (unit only) skips it.
add_executable(test_study_real_dem real_dem_study_test.cpp study_cost_test.cpp)
target_link_libraries(test_study_real_dem PRIVATE millkin_study GTest::gtest_main)
target_compile_definitions(test_study_real_dem PRIVATE MILLKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_study_real_dem PROPERTIES LABELS integration DISCOVERY_TIMEOUT 60)
# Against a real Slurm (scripts/slurm-check.sh starts one and runs it): built, but not registered with ctest.
add_executable(test_study_real_slurm real_slurm_test.cpp)
target_link_libraries(test_study_real_slurm PRIVATE millkin_study GTest::gtest_main)
target_compile_definitions(test_study_real_slurm PRIVATE MILLKIN_RUN="$<TARGET_FILE:millkin-run>")
add_dependencies(test_study_real_slurm millkin-run)
