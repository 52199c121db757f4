add_library(millkin_common STATIC validation.cpp spec_reader.cpp job_context.cpp run_program.cpp host_config.cpp
            process_result_json.cpp)
target_include_directories(millkin_common PUBLIC ${PROJECT_SOURCE_DIR}/engine ${PROJECT_BINARY_DIR}/engine/generated)
target_link_libraries(millkin_common PUBLIC nlohmann_json::nlohmann_json)

# The one place that serialises HDF5 calls when the linked library is not thread-safe (dem bed cache, server
# result files).
add_library(millkin_hdf5 STATIC hdf5_section.cpp)
target_include_directories(millkin_hdf5 PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(millkin_hdf5 PUBLIC hdf5::hdf5)
