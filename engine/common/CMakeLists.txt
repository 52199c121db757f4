add_library(millkin_common STATIC validation.cpp spec_reader.cpp job_context.cpp run_program.cpp host_config.cpp
            process_result_json.cpp)
target_include_directories(millkin_common PUBLIC ${PROJECT_SOURCE_DIR}/engine ${PROJECT_BINARY_DIR}/engine/generated)
target_link_libraries(millkin_common PUBLIC nlohmann_json::nlohmann_json)
