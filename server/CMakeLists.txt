# The job service (issue 5). Depends on engine/, never the other way.
# The checksum of result files alone: the client checks downloads with it and needs nothing else of the server.
add_library(millkin_checksum STATIC checksum.cpp)
target_include_directories(millkin_checksum PUBLIC ${PROJECT_SOURCE_DIR})

add_library(millkin_server STATIC
  clock.cpp
  sqlite_db.cpp
  job_store.cpp
  result_file.cpp
  result_storage.cpp
  schema_validator.cpp
  resource_limits.cpp
  job_result.cpp
  bed_from_job.cpp
  server_paths.cpp
  job_runner.cpp
  local_executor.cpp
  slurm_job_executor.cpp
  metrics.cpp
  problem_json.cpp
  elastic_thread_pool.cpp
  http_api.cpp
  server.cpp
  server_main.cpp
  web_assets.cpp)
target_include_directories(millkin_server PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(millkin_server PRIVATE MILLKIN_DEFAULT_API_DIR="${PROJECT_SOURCE_DIR}/api"
                                                   MILLKIN_DEFAULT_WEB_DIR="${PROJECT_BINARY_DIR}/ui")
# The server takes the process registry as a parameter, so the library needs only the engine's shared
# types (millkin_common, processes.hpp); the executable brings the real engine.
target_link_libraries(millkin_server PUBLIC millkin_checksum millkin_common millkin_hdf5 PkgConfig::HTTPLIB SQLite::SQLite3 hdf5::hdf5 Threads::Threads)

add_executable(millkin-server main.cpp)
target_link_libraries(millkin-server PRIVATE millkin_server millkin_engine)

# The browser page (web/, docs/web.md): its files and the npm libraries it loads, copied into build/ui
# and built with the server.
option(MILLKIN_WEB "Build the browser page served under /ui/ (needs npm)" ON)
if(MILLKIN_WEB)
  add_subdirectory(${PROJECT_SOURCE_DIR}/web ${PROJECT_BINARY_DIR}/web)
  add_dependencies(millkin-server millkin-web)
endif()
