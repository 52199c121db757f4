# Fuzz targets (issue 11): one per spec reader and one for the HTTP request path. Each entry point
# (LLVMFuzzerTestOneInput) is built twice:
#   fuzz_<name>         the libFuzzer binary; only with -DMILLKIN_FUZZ=ON and clang (scripts/fuzz.sh)
#   fuzz_replay_<name>  a plain main() feeding it the seed corpus and every crash regression input; a
#                       "unit" test, so CI replays them in the Release and the ASan/UBSan builds with gcc
set(fuzz_definitions MILLKIN_API_DIR="${PROJECT_SOURCE_DIR}/api" MILLKIN_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

function(millkin_fuzz_target name source)
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  add_executable(fuzz_replay_${name} replay_main.cpp ${source})
  target_link_libraries(fuzz_replay_${name} PRIVATE millkin_engine millkin_server)
  target_compile_definitions(fuzz_replay_${name} PRIVATE ${fuzz_definitions})
  add_test(NAME fuzz_replay_${name} COMMAND fuzz_replay_${name} ${inputs})
  set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS unit)
  if(MILLKIN_FUZZ)
    add_executable(fuzz_${name} ${source})
    target_link_libraries(fuzz_${name} PRIVATE millkin_engine millkin_server)
    target_compile_definitions(fuzz_${name} PRIVATE ${fuzz_definitions})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()

millkin_fuzz_target(pbm_spec pbm_spec_fuzzer.cpp)
millkin_fuzz_target(dem_impact_spec dem_impact_spec_fuzzer.cpp)
millkin_fuzz_target(study_spec study_spec_fuzzer.cpp)
millkin_fuzz_target(http_request http_request_fuzzer.cpp)
