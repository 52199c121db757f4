#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "common/host_config.hpp"
#include "common/version.hpp"
#include "server/server.hpp"

namespace millkin::server {

int server_main(int argc, char** argv, const std::vector<ProcessInfo>& registry,
                const std::function<void(ServerConfig&)>& adjust) {
  ServerConfig c;
  CLI::App app{"millkin-server: the millkin job service (OGC API - Processes style)"};
  app.set_version_flag("--version", kEngineVersion);
  app.add_option("--host", c.host, "address to bind; 127.0.0.1 unless you mean to expose it")->capture_default_str();
  app.add_option("--port", c.port, "TCP port; 0 picks a free one")->check(CLI::Range(0, 65535))->capture_default_str();
  std::string data_dir = c.data_dir.string(), api_dir, schema_dir;
  app.add_option("--data-dir", data_dir, "job store (SQLite) and result files (HDF5)")->capture_default_str();
  app.add_option("--api-dir", api_dir, "folder with openapi.yaml (default: the source tree's api/)");
  app.add_option("--schema-dir", schema_dir, "folder with the processes' input schemas (default: API dir/schemas)");
  app.add_option("--workers", c.workers, "jobs run at once (default: one per core)")->check(CLI::Range(0, 1024));
  app.add_option("--queue-limit", c.queue_limit, "jobs that may wait; more get 503")->check(CLI::Range(1, 10000000))->capture_default_str();
  app.add_option("--token", c.token, "bearer token that POST and DELETE need (or env MILLKIN_TOKEN)")->envname("MILLKIN_TOKEN");
  app.add_option("--read-token", c.read_token, "bearer token that reads need (or env MILLKIN_READ_TOKEN); the write token also reads")->envname("MILLKIN_READ_TOKEN");
  app.add_option("--max-body-bytes", c.max_body_bytes, "largest request body; larger gets 413")->check(CLI::Range(64, 1 << 30))->capture_default_str();
  app.add_option("--http-threads", c.http_threads, "HTTP connection threads kept")->check(CLI::Range(1, 4096))->capture_default_str();
  app.add_option("--max-connections", c.max_connections, "connections served at once (threads are added when all are busy); more wait")->check(CLI::Range(1, 65536))->capture_default_str();
  long io_timeout = c.io_timeout.count(), job_timeout = c.job_timeout.count();
  app.add_option("--io-timeout", io_timeout, "socket read/write timeout, s")->check(CLI::Range(1, 3600))->capture_default_str();
  app.add_option("--job-timeout", job_timeout, "stop a job running longer than this many s (0: never)")->check(CLI::Range(0L, 30L * 86400L))->capture_default_str();
  long retention_days = c.retention.count() / 86400;
  app.add_option("--max-result-bytes", c.max_result_bytes, "largest result file one job may store (0: no limit)")->capture_default_str();
  app.add_option("--result-quota-bytes", c.result_quota_bytes, "all result files together; at the quota new jobs get 507 (0: no limit)")->capture_default_str();
  app.add_option("--min-free-bytes", c.min_free_bytes, "free disk kept for the job store; below it results are refused and new jobs get 507 (0: none)")->capture_default_str();
  app.add_option("--retention-days", retention_days, "finished jobs older than this are dismissed and their files removed (0: kept)")->check(CLI::Range(0L, 36500L))->capture_default_str();
  app.add_option("--max-attempts", c.max_attempts, "starts of one job across server crashes before it fails")->check(CLI::Range(1, 100))->capture_default_str();
  // The host's Slurm (common/host_config.hpp): a study spec may only choose "kind": "slurm" when it is offered.
  bool slurm = false;
  SlurmHost slurm_host;
  std::string sbatch = "sbatch", squeue = "squeue", scancel = "scancel", sacct = "sacct", slurm_work_root;
  std::string executor = "local";
  SlurmJobConfig slurm_jobs;
  double slurm_poll_seconds = 2.0;
  app.add_option("--executor", executor, "where jobs run: local (this machine's workers) or slurm (one Slurm job each, through the --slurm-* programs)")
      ->check(CLI::IsMember({"local", "slurm"}))->capture_default_str();
  app.add_flag("--slurm", slurm, "offer the Slurm executor to studies (\"executor\": {\"kind\": \"slurm\"}); implied by --executor slurm");
  // The --slurm-* options below need --slurm or --executor slurm (checked after parsing).
  std::vector<CLI::Option*> slurm_options;
  slurm_options.push_back(app.add_option("--slurm-sbatch", sbatch, "sbatch program; run as PATH --parsable SCRIPT")->capture_default_str());
  slurm_options.push_back(app.add_option("--slurm-squeue", squeue, "squeue program")->capture_default_str());
  slurm_options.push_back(app.add_option("--slurm-scancel", scancel, "scancel program")->capture_default_str());
  slurm_options.push_back(app.add_option("--slurm-sacct", sacct, "sacct program, asked how a job that left squeue ended (--executor slurm; \"\": never)")->capture_default_str());
  slurm_options.push_back(app.add_option("--slurm-millkin-run", slurm_host.millkin_run, "millkin-run as the compute nodes find it")->capture_default_str());
  slurm_options.push_back(app.add_option("--slurm-work-root", slurm_work_root, "directory shared with the nodes; a study's own directory and each Slurm job's are made in it (default: DATA/slurm)"));
  slurm_options.push_back(app.add_option("--slurm-cpus-per-job", slurm_jobs.cpus_per_job, "CPUs each job asks Slurm for (--executor slurm)")->check(CLI::Range(1, 1024))->capture_default_str());
  slurm_options.push_back(app.add_option("--slurm-poll-seconds", slurm_poll_seconds, "how often squeue is asked about the jobs (--executor slurm)")->check(CLI::Range(0.05, 3600.0))->capture_default_str());
  slurm_options.push_back(app.add_option("--slurm-partition", slurm_host.default_partition, "partition of jobs and studies that name none (default: the cluster's)")
      ->check([](const std::string& p) {  // it goes into the sbatch script: the study spec's alphabet
        const bool ok = !p.empty() && p.size() <= 64 &&
                        p.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") == std::string::npos;
        return ok ? std::string() : "a partition name is 1 to 64 of A-Z a-z 0-9 _ . -";
      }));
  std::vector<std::string> limits;
  app.add_option("--limit", limits, "resource limit PROCESS:/JSON/POINTER=MAX (repeatable), e.g. dem-impact:/bed/particles=20000");
  CLI11_PARSE(app, argc, argv);
  if (executor == "slurm") slurm = true;
  for (const auto* o : slurm_options)
    if (!slurm && o->count() > 0) {
      std::cerr << "millkin-server: " << o->get_name() << " needs --slurm or --executor slurm\n";
      return 2;
    }
  c.data_dir = data_dir;
  // Engines that keep caches of their own (the DEM's settled beds) keep them under the server's data
  // directory, unless the operator chose another place.
  setenv("MILLKIN_DATA_DIR", std::filesystem::absolute(c.data_dir).c_str(), /*overwrite=*/0);
  // What runs where is the server's configuration alone, set here once, before the first job.
  HostConfig host;
  if (slurm) {
    slurm_host.submit = {sbatch, "--parsable"};
    slurm_host.queue = {squeue};
    slurm_host.cancel = {scancel};
    slurm_host.work_root = slurm_work_root.empty() ? std::filesystem::absolute(c.data_dir) / "slurm"
                                                   : std::filesystem::absolute(slurm_work_root);
    if (executor == "slurm") {
      slurm_jobs.submit = slurm_host.submit;
      slurm_jobs.queue = slurm_host.queue;
      slurm_jobs.cancel = slurm_host.cancel;
      slurm_jobs.accounting = sacct.empty() ? std::vector<std::string>{} : std::vector<std::string>{sacct};
      slurm_jobs.millkin_run = slurm_host.millkin_run;
      slurm_jobs.work_root = slurm_host.work_root;
      slurm_jobs.partition = slurm_host.default_partition;
      slurm_jobs.poll_interval = std::chrono::milliseconds(static_cast<long>(slurm_poll_seconds * 1000));
      c.slurm_jobs = slurm_jobs;
    }
    host.slurm = std::move(slurm_host);
  }
  set_host_config(std::move(host));
  c.api_dir = api_dir;
  c.schema_dir = schema_dir;
  c.io_timeout = std::chrono::seconds(io_timeout);
  c.job_timeout = std::chrono::seconds(job_timeout);
  c.retention = std::chrono::seconds(retention_days * 86400);
  try {
    for (const auto& l : limits) c.limits.push_back(parse_resource_limit(l));
  } catch (const std::exception& e) {
    std::cerr << "millkin-server: " << e.what() << "\n";
    return 2;
  }

  if (adjust) adjust(c);

  // Signals are taken by sigwait below, so every thread started from here on has them blocked.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  try {
    Server server(c, registry);
    const int port = server.start();
    std::cout << "millkin-server " << kEngineVersion << " listening on http://" << c.host << ":" << port
              << " (data " << server.config().data_dir.string() << ", "
              << (c.slurm_jobs ? std::string("jobs on Slurm") : std::to_string(server.config().workers) + " workers")
              << "; recovery: " << server.recovery_summary() << ")" << std::endl;
    if (c.token.empty())
      std::cerr << "millkin-server: warning: no --token (or MILLKIN_TOKEN) set: anyone who reaches " << c.host << ":"
                << port << " can submit and cancel jobs" << std::endl;
    int sig = 0;
    sigwait(&stop_signals, &sig);
    std::cout << "millkin-server: stopping (signal " << sig << ")" << std::endl;
    server.stop();
  } catch (const std::exception& e) {
    std::cerr << "millkin-server: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace millkin::server
