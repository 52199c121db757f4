#include "server/server.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <iostream>
#include <map>
#include <stdexcept>
#include <thread>

#include <httplib.h>

#include "server/http_api.hpp"
#include "server/job_runner.hpp"
#include "server/job_store.hpp"
#include "server/local_executor.hpp"
#include "server/slurm_job_executor.hpp"
#include "server/clock.hpp"
#include "server/elastic_thread_pool.hpp"
#include "server/metrics.hpp"
#include "server/result_storage.hpp"
#include "server/schema_validator.hpp"
#include "server/web_assets.hpp"

#ifndef MILLKIN_DEFAULT_API_DIR
#define MILLKIN_DEFAULT_API_DIR "api"
#endif

namespace millkin::server {

namespace {

// One server per data directory: recovery re-queues "running" jobs, which is only right when no other
// live server is running them. The lock dies with the process, SIGKILL included.
int lock_data_dir(const std::filesystem::path& dir) {
  const auto file = dir / "server.lock";
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot open " + file.string());
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    throw std::runtime_error("another millkin-server is using the data directory " + dir.string());
  }
  return fd;
}

}  // namespace

Server::Server(ServerConfig config, const std::vector<ProcessInfo>& registry)
    : config_(std::move(config)), registry_(registry) {
  if (config_.api_dir.empty()) config_.api_dir = MILLKIN_DEFAULT_API_DIR;
  if (config_.schema_dir.empty()) config_.schema_dir = config_.api_dir / "schemas";
  if (config_.workers == 0) config_.workers = std::max(1u, std::thread::hardware_concurrency());
  std::filesystem::create_directories(config_.data_dir / "results");
  config_.data_dir = std::filesystem::canonical(config_.data_dir);
  lock_fd_ = lock_data_dir(config_.data_dir);

  try {
    metrics_ = std::make_unique<Metrics>();
    store_ = std::make_unique<JobStore>(config_.data_dir / "jobs.sqlite");
    const RecoveryReport report = store_->recover(config_.max_attempts, config_.slurm_jobs.has_value());
    recovered_queue_ = report.in_slurm;  // re-attached first: they were submitted first
    recovered_queue_.insert(recovered_queue_.end(), report.queued.begin(), report.queued.end());
    recovery_summary_ = std::to_string(report.requeued.size()) + " interrupted job(s) queued again, " +
                        std::to_string(report.failed.size()) + " failed (out of attempts), " +
                        std::to_string(report.queued.size()) + " waiting";
    if (config_.slurm_jobs) recovery_summary_ += ", " + std::to_string(report.in_slurm.size()) + " re-attached in Slurm";

    schemas_ = std::make_unique<std::map<std::string, SchemaValidator>>();
    for (const auto& p : registry_) {
      const auto file = config_.schema_dir / p.schema_file;
      if (std::filesystem::exists(file))
        schemas_->emplace(p.id, SchemaValidator::from_file(file));
      else
        std::cerr << "millkin-server: warning: no input schema " << file << " for process '" << p.id
                  << "'; its specs are checked by the engine only\n";
    }
    storage_ = std::make_unique<ResultStorage>(
        config_.data_dir, StorageLimits{config_.max_result_bytes, config_.result_quota_bytes, config_.min_free_bytes});
    runner_ = std::make_unique<JobRunner>(*store_, registry_, *storage_, *metrics_, config_.job_timeout);
  } catch (...) {
    ::close(lock_fd_);
    throw;
  }
}

Server::~Server() {
  stop();
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

int Server::start() {
  if (config_.slurm_jobs) {
    SlurmJobConfig slurm = *config_.slurm_jobs;
    if (slurm.work_root.empty()) slurm.work_root = config_.data_dir / "slurm";
    executor_ = std::make_unique<SlurmJobExecutor>(*store_, *storage_, *metrics_, std::move(slurm), config_.data_dir,
                                                   config_.queue_limit, config_.job_timeout);
  } else {
    executor_ = std::make_unique<LocalExecutor>(*runner_, config_.workers, config_.queue_limit);
  }
  for (const auto& id : recovered_queue_) executor_->resume(id);
  api_ = std::make_unique<HttpApi>(config_, registry_, *schemas_, *store_, *storage_, *executor_, *metrics_);
  http_ = std::make_unique<httplib::Server>();
  const std::size_t threads = config_.http_threads, cap = std::max(config_.max_connections, threads);
  http_->new_task_queue = [threads, cap] { return new ElasticThreadPool(threads, cap); };
  http_->set_read_timeout(config_.io_timeout.count(), 0);
  http_->set_write_timeout(config_.io_timeout.count(), 0);
  http_->set_keep_alive_timeout(5);
  // httplib writes headers and body separately; with Nagle on, each answer waits for the client's
  // delayed ACK (~40 ms on Linux).
  http_->set_tcp_nodelay(true);
  http_->set_keep_alive_max_count(1000);
  http_->set_payload_max_length(config_.max_body_bytes);
  // httplib's default adds SO_REUSEPORT, which would let a second server share the port and split the
  // requests between two job stores; a busy port must fail instead.
  http_->set_socket_options([this](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    listen_socket_ = sock;
  });
  api_->install(*http_);
  install_web_assets(*http_, default_web_dir());  // the browser page under /ui/ (docs/web.md)

  port_ = config_.port == 0 ? http_->bind_to_any_port(config_.host) : config_.port;
  if (config_.port != 0 && !http_->bind_to_port(config_.host, config_.port)) port_ = -1;
  if (port_ < 0) {
    executor_->stop();
    throw std::runtime_error("cannot listen on " + config_.host + ":" + std::to_string(config_.port));
  }
  // httplib 0.11 listens with a backlog of 5: a burst of connections overflows it and clients see
  // resets. listen() again on the bound socket raises the backlog (to the kernel's somaxconn cap).
  if (listen_socket_ >= 0) ::listen(listen_socket_, SOMAXCONN);
  listener_ = std::thread([this] { http_->listen_after_bind(); });
  // The socket already accepts connections (they wait in the backlog); wait until the accept loop runs
  // so that stop() can always end it.
  while (!http_->is_running()) std::this_thread::yield();
  if (config_.retention.count() > 0)
    sweeper_ = std::thread([this] {
      std::unique_lock lock(sweeper_mutex_);
      do {
        lock.unlock();
        sweep_expired();
        lock.lock();
      } while (!sweeper_wake_.wait_for(lock, config_.gc_interval, [this] { return sweeper_stop_; }));
    });
  return port_;
}

void Server::sweep_expired() {
  try {
    const auto cutoff = to_rfc3339(std::chrono::system_clock::now() - config_.retention);
    const long s = static_cast<long>(config_.retention.count());
    const std::string period = s % 86400 == 0 ? std::to_string(s / 86400) + " days" : std::to_string(s) + " s";
    const auto expired = store_->expire_finished_before(
        cutoff, "expired: finished more than " + period +
                    " ago (the server's retention period, --retention-days); its results were removed");
    for (const auto& [id, path] : expired)
      if (!path.empty() && !store_->result_path_in_use(path, id)) storage_->remove(path);
    if (!expired.empty()) storage_->recount();
  } catch (const std::exception& e) {  // a sweep that fails is tried again at the next interval
    std::cerr << "millkin-server: retention sweep failed: " << e.what() << "\n";
  }
}

void Server::stop() {
  if (stopped_) return;
  stopped_ = true;
  {
    std::lock_guard lock(sweeper_mutex_);
    sweeper_stop_ = true;
  }
  sweeper_wake_.notify_all();
  if (sweeper_.joinable()) sweeper_.join();
  if (http_) http_->stop();
  if (listener_.joinable()) listener_.join();
  if (executor_) executor_->stop();
}

}  // namespace millkin::server
