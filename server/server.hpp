#pragma once
// The whole service as an object: store, recovery, executor, HTTP. Tests start the real thing on an
// ephemeral loopback port and stop it by scope; millkin-server's main is server_main() below.
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "processes.hpp"
#include "server/server_config.hpp"

namespace httplib {
class Server;
}

namespace millkin::server {

class JobStore;
class JobRunner;
class Executor;
class HttpApi;
class Metrics;
class ResultStorage;
class SchemaValidator;

class Server {
 public:
  // Opens the data directory (refusing one another server holds), creates or opens the store, recovers
  // the jobs a previous server left, and loads every process's input schema. Throws on any failure.
  Server(ServerConfig config, const std::vector<ProcessInfo>& registry);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds (config.port 0: any free port), starts the workers and the listener; returns when requests
  // are being accepted. Returns the bound port.
  int start();
  // Stops the listener and the workers; running jobs are left to run again at the next start.
  void stop();
  int port() const { return port_; }
  const ServerConfig& config() const { return config_; }
  // What recovery did at construction, for the start-up log.
  std::string recovery_summary() const { return recovery_summary_; }

 private:
  ServerConfig config_;
  const std::vector<ProcessInfo>& registry_;
  int lock_fd_ = -1;
  std::unique_ptr<Metrics> metrics_;
  std::unique_ptr<JobStore> store_;
  std::unique_ptr<ResultStorage> storage_;
  std::unique_ptr<std::map<std::string, SchemaValidator>> schemas_;
  std::unique_ptr<JobRunner> runner_;
  std::unique_ptr<Executor> executor_;  // LocalExecutor, or SlurmJobExecutor with config.slurm_jobs
  std::unique_ptr<HttpApi> api_;
  std::unique_ptr<httplib::Server> http_;
  std::vector<std::string> recovered_queue_;
  std::string recovery_summary_;
  std::thread listener_;
  // The retention sweep (server/retention below), every config.gc_interval until stop().
  void sweep_expired();
  std::thread sweeper_;
  std::mutex sweeper_mutex_;
  std::condition_variable sweeper_wake_;
  bool sweeper_stop_ = false;
  int port_ = 0;
  int listen_socket_ = -1;
  bool stopped_ = false;
};

// The millkin-server command line: parses flags, runs until SIGINT/SIGTERM. Returns the exit code.
// `adjust` (tests only) may change the configuration read from the command line before the server starts.
int server_main(int argc, char** argv, const std::vector<ProcessInfo>& registry,
                const std::function<void(ServerConfig&)>& adjust = {});

}  // namespace millkin::server
