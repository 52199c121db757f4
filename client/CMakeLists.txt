# The thin command-line client (issue 5).
add_executable(millkin client_main.cpp api_client.cpp output.cpp)
target_link_libraries(millkin PRIVATE millkin_checksum PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)
