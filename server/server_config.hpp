#pragma once
// Everything the server is started with; filled from the command line by server_main().
#include <cstddef>
#include <cstdint>
#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "server/resource_limits.hpp"
#include "server/slurm_job_config.hpp"

namespace millkin::server {

struct ServerConfig {
  std::string host = "127.0.0.1";  // loopback unless told otherwise
  int port = 8080;                 // 0: any free port
  std::filesystem::path data_dir = "data";
  std::filesystem::path api_dir;     // holds openapi.yaml; empty: the source tree's api/
  std::filesystem::path schema_dir;  // holds the processes' input schemas; empty: api_dir/schemas
  std::size_t workers = 0;           // 0: one per core
  std::size_t queue_limit = 1000;    // jobs waiting for a worker; beyond it 503
  std::string token;                 // non-empty: POST and DELETE need "Authorization: Bearer <token>"
  std::string read_token;            // non-empty: reads need it or the token (/, /health, /openapi.yaml stay public)
  std::size_t max_body_bytes = 1 << 20;
  std::size_t http_threads = 16;       // threads kept for connections
  std::size_t max_connections = 256;   // connections served at once (more threads when busy); more wait
  std::chrono::seconds io_timeout{10};
  std::chrono::seconds job_timeout{12 * 3600};  // 0: no limit; a paper-scale study takes ~3 h on 2 cores
  // Result files: per job and in all (0: no limit). A 2-core server's jobs write MBs; these stop a runaway.
  std::uint64_t max_result_bytes = std::uint64_t{1} << 30;
  std::uint64_t result_quota_bytes = std::uint64_t{20} << 30;
  std::uint64_t min_free_bytes = std::uint64_t{256} << 20;  // disk kept free for the job store
  // Finished jobs older than this are dismissed and their files removed (0: kept for ever); the sweep
  // runs at start and every gc_interval.
  std::chrono::seconds retention{30 * 24 * 3600};
  std::chrono::milliseconds gc_interval{10 * 60 * 1000};
  int max_attempts = 2;                 // starts of one job across server crashes
  int retry_after_s = 5;                // advice on a 503
  std::vector<ResourceLimit> limits;
  // Set (--executor slurm): every job runs as a Slurm job (server/slurm_job_executor.hpp); unset: local workers.
  std::optional<SlurmJobConfig> slurm_jobs;
  // Test hook: called once a submitted job is stored, before the 201 is sent (the crash tests kill the
  // process here). Never set by millkin-server itself.
  std::function<void(const std::string& job_id)> after_job_stored;
};

}  // namespace millkin::server
