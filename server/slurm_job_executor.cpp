#include "server/slurm_job_executor.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include "common/process_result_json.hpp"
#include "common/run_program.hpp"
#include "server/bed_from_job.hpp"
#include "server/job_result.hpp"
#include "server/server_paths.hpp"

namespace millkin::server {

namespace fs = std::filesystem;

namespace {

std::string trimmed(std::string s) {
  const auto end = s.find_last_not_of(" \t\r\n");
  s.erase(end == std::string::npos ? 0 : end + 1);
  s.erase(0, std::min(s.size(), s.find_first_not_of(" \t\r\n")));
  return s;
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// sbatch --parsable says "42" or "42;cluster"; plain sbatch "Submitted batch job 42": the last word.
std::string parse_submitted_id(const std::string& output) {
  std::istringstream lines(output);
  std::string line, last;
  while (std::getline(lines, line))
    if (!trimmed(line).empty()) last = trimmed(line);
  const auto space = last.find_last_of(" \t");
  std::string word = last.substr(space == std::string::npos ? 0 : space + 1);
  word = word.substr(0, word.find(';'));
  if (word.empty() || word.size() > 18 || word.find_first_not_of("0123456789") != std::string::npos) return "";
  return word;
}

// Why a job without a result failed, from its log: millkin-run's own error lines ("millkin-run: ...",
// "  /pointer: reason" under "invalid spec") or else the log's last line.
std::string failure_from_log(const fs::path& log) {
  std::istringstream in(read_text(log));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    // Progress lines are rewritten in place with '\r': only the last part of a line is what it says.
    const auto cr = line.find_last_of('\r', line.size() > 1 ? line.size() - 2 : 0);
    if (cr != std::string::npos && cr + 1 < line.size()) line = line.substr(cr + 1);
    if (!trimmed(line).empty()) lines.push_back(trimmed(line));
  }
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i] == "millkin-run: invalid spec") {
      std::string m = "invalid spec:";
      for (std::size_t k = i + 1; k < lines.size() && lines[k].starts_with("/"); ++k) m += " " + lines[k] + ";";
      if (m.back() == ';') m.pop_back();
      return m;
    }
  }
  for (auto it = lines.rbegin(); it != lines.rend(); ++it)
    if (it->starts_with("millkin-run: ")) return "engine error: " + it->substr(13);
  return lines.empty() ? "" : lines.back();
}

void check_script_word(const std::string& what, const std::string& word) {
  for (const char c : word)
    if (c == '\'' || c == '\n' || c == '\r' || c == '\0')
      throw std::invalid_argument("Slurm job script: " + what + " must not contain quotes or line breaks: " + word);
}

}  // namespace

SlurmPhase slurm_phase(const std::string& state) {
  // squeue's long names (%T). CONFIGURING: nodes are being readied for a job that has its allocation;
  // COMPLETING: the script has ended and Slurm is cleaning up, so the result files may still be settling.
  static const char* const waiting[] = {"PENDING", "REQUEUED", "REQUEUE_HOLD", "REQUEUE_FED", "RESV_DEL_HOLD"};
  static const char* const running[] = {"RUNNING",  "CONFIGURING", "COMPLETING", "SUSPENDED", "STOPPED",
                                        "SIGNALING", "STAGE_OUT",  "RESIZING"};
  if (std::any_of(std::begin(waiting), std::end(waiting), [&](const char* s) { return state == s; }))
    return SlurmPhase::kWaiting;
  if (std::any_of(std::begin(running), std::end(running), [&](const char* s) { return state == s; }))
    return SlurmPhase::kRunning;
  return SlurmPhase::kEnded;  // COMPLETED, FAILED, CANCELLED, TIMEOUT, NODE_FAIL, OUT_OF_MEMORY, ...
}

bool slurm_never_starts(const std::string& reason) {
  // The same list as the study's array executor (engine/study/slurm_executor.cpp).
  static const char* const hopeless[] = {"PartitionConfig", "PartitionNodeLimit", "PartitionTimeLimit",
                                         "BadConstraints",  "InvalidAccount",     "InvalidQOS",
                                         "AccountNotAllowed", "QOSNotAllowed",    "DependencyNeverSatisfied"};
  return std::any_of(std::begin(hopeless), std::end(hopeless), [&](const char* h) { return reason == h; });
}

std::string slurm_job_script(const SlurmJobConfig& c, const std::string& job_id, const std::string& process,
                             const fs::path& job_dir, const fs::path& data_dir, std::chrono::seconds time_limit) {
  // The job id is the server's hex, the process a registry id; checked again since they go into the script.
  const auto safe = [](const std::string& s) {
    return !s.empty() && s.size() <= 64 &&
           s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") == std::string::npos;
  };
  if (!safe(job_id)) throw std::invalid_argument("Slurm job script: bad job id '" + job_id + "'");
  if (!safe(process)) throw std::invalid_argument("Slurm job script: bad process id '" + process + "'");
  if (!c.partition.empty() && !safe(c.partition))
    throw std::invalid_argument("Slurm job script: bad partition name '" + c.partition + "'");
  check_script_word("the job directory", job_dir.string());
  check_script_word("the data directory", data_dir.string());
  check_script_word("millkin-run", c.millkin_run);
  check_script_word("the work root", c.work_root.string());
  for (const auto* command : {&c.submit, &c.queue, &c.cancel})
    for (const auto& word : *command) check_script_word("a Slurm command", word);
  const auto q = [](const std::string& s) { return "'" + s + "'"; };
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Generated by millkin-server (server/slurm_job_executor.cpp): job " << job_id << "\n"
    << "#SBATCH --job-name=millkin-" << job_id << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << std::max(1, c.cpus_per_job) << "\n"
    << "#SBATCH --output=" << (job_dir / "slurm-%j.log").string() << "\n";
  if (time_limit.count() > 0) s << "#SBATCH --time=" << (time_limit.count() + 59) / 60 << "\n";  // minutes
  if (!c.partition.empty()) s << "#SBATCH --partition=" << c.partition << "\n";
  s << "cd " << q(job_dir.string()) << " || exit 1\n"
    << "export OMP_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\"\n"
    // The engines' caches (settled DEM beds) are the server's, as for a local job.
    << "export MILLKIN_DATA_DIR=" << q(data_dir.string()) << "\n"
    << "S=\"${SLURM_JOB_ID}\"\n"
    // A study job's impacts go to Slurm arrays through the same programs (when its spec asks for them).
    << q(c.millkin_run) << " " << process << " spec.json --result \"result-${S}.json\""
    << " --slurm-sbatch " << q(c.submit.front()) << " --slurm-squeue " << q(c.queue.front())
    << " --slurm-scancel " << q(c.cancel.front()) << " --slurm-millkin-run " << q(c.millkin_run)
    << " --slurm-work-root " << q(c.work_root.string());
  if (!c.partition.empty()) s << " --slurm-partition " << c.partition;
  s << "\n"
    << "rc=$?\n"
    // Written last: its presence says the runner ended by itself, and with which status.
    << "echo \"$rc\" > \"exit-${S}.part\" && mv \"exit-${S}.part\" \"exit-${S}\"\n"
    << "exit \"$rc\"\n";
  return s.str();
}

std::optional<std::pair<int, std::string>> last_progress(const fs::path& log) {
  std::ifstream in(log, std::ios::binary);
  if (!in) return std::nullopt;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 8192);  // the tail holds the latest line
  in.seekg(from);
  const std::string tail{std::istreambuf_iterator<char>(in), {}};
  // millkin-run writes "\r[%5.1f%%] message" (common: engine/run_main.cpp).
  for (auto at = tail.rfind("\r["); at != std::string::npos; at = at == 0 ? std::string::npos : tail.rfind("\r[", at - 1)) {
    const auto close = tail.find("%]", at);
    if (close == std::string::npos) continue;
    try {
      const double percent = std::stod(tail.substr(at + 2, close - at - 2));
      const auto end = tail.find_first_of("\r\n", close + 2);
      std::string message = trimmed(tail.substr(close + 2, end == std::string::npos ? std::string::npos : end - close - 2));
      return std::make_pair(static_cast<int>(std::clamp(std::floor(percent), 0.0, 100.0)), message);
    } catch (const std::exception&) {
      continue;
    }
  }
  return std::nullopt;
}

SlurmJobExecutor::SlurmJobExecutor(JobStore& store, ResultStorage& storage, Metrics& metrics, SlurmJobConfig config,
                                   fs::path data_dir, std::size_t queue_limit, std::chrono::seconds job_timeout)
    : store_(store),
      storage_(storage),
      metrics_(metrics),
      config_(std::move(config)),
      data_dir_(fs::absolute(data_dir)),
      queue_limit_(queue_limit),
      job_timeout_(job_timeout) {
  if (config_.submit.empty() || config_.queue.empty() || config_.cancel.empty())
    throw std::invalid_argument("the Slurm executor needs sbatch, squeue and scancel commands");
  fs::create_directories(config_.work_root);
  thread_ = std::thread([this] { monitor(); });
}

SlurmJobExecutor::~SlurmJobExecutor() { stop(); }

bool SlurmJobExecutor::try_reserve() {
  std::lock_guard lock(mutex_);
  if (stopping_ || tracked_.size() + incoming_.size() + reserved_ >= queue_limit_) return false;
  ++reserved_;
  return true;
}

void SlurmJobExecutor::release_reservation() {
  std::lock_guard lock(mutex_);
  if (reserved_ > 0) --reserved_;
}

void SlurmJobExecutor::submit(const std::string& job_id) {
  {
    std::lock_guard lock(mutex_);
    if (reserved_ > 0) --reserved_;
    incoming_.push_back(job_id);
  }
  wake_.notify_one();
}

void SlurmJobExecutor::resume(const std::string& job_id) {
  {
    std::lock_guard lock(mutex_);
    incoming_.push_back(job_id);
  }
  wake_.notify_one();
}

void SlurmJobExecutor::cancel(const std::string& job_id) {
  {
    std::lock_guard lock(mutex_);
    cancels_.insert(job_id);
  }
  wake_.notify_one();
}

std::size_t SlurmJobExecutor::queued() const {
  std::lock_guard lock(mutex_);
  return incoming_.size() + tracked_.size() - running_count_;
}

std::size_t SlurmJobExecutor::running() const {
  std::lock_guard lock(mutex_);
  return running_count_;
}

void SlurmJobExecutor::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SlurmJobExecutor::monitor() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    lock.unlock();
    try {
      poll();
    } catch (const std::exception& e) {  // a store or file error: tried again at the next poll
      std::cerr << "millkin-server: Slurm executor: " << e.what() << std::endl;
    }
    lock.lock();
    wake_.wait_for(lock, config_.poll_interval, [this] { return stopping_ || !incoming_.empty() || !cancels_.empty(); });
  }
}

void SlurmJobExecutor::scancel(const std::string& slurm_id) {
  std::vector<std::string> command = config_.cancel;
  command.push_back(slurm_id);
  const ProgramResult r = run_program(command);
  if (r.status != 0)
    std::cerr << "millkin-server: Slurm executor: " << describe_command(command) << " failed: " << trimmed(r.output)
              << std::endl;
}

void SlurmJobExecutor::poll() {
  std::vector<std::string> incoming;
  std::set<std::string> cancels;
  {
    std::lock_guard lock(mutex_);
    incoming.swap(incoming_);
    cancels.swap(cancels_);
  }
  for (const auto& id : incoming) {
    try {
      take_up(id);
    } catch (const std::exception& e) {
      store_.finish_failed(id, for_users(std::string("could not submit to Slurm: ") + e.what()));
      metrics_.job_finished("failed", 0);
    }
  }
  std::map<std::string, Tracked> tracked;
  {
    std::lock_guard lock(mutex_);
    tracked = tracked_;
  }
  for (const auto& id : cancels)
    if (const auto it = tracked.find(id); it != tracked.end()) scancel(it->second.slurm_id);
  if (tracked.empty()) return;

  std::vector<std::string> slurm_ids;
  for (const auto& [id, t] : tracked) slurm_ids.push_back(t.slurm_id);
  const auto listed = query(slurm_ids);
  if (!listed) return;  // slurmctld busy or away: asked again at the next poll
  for (const auto& [id, t] : tracked) {
    const auto it = listed->find(t.slurm_id);
    const std::string state = it == listed->end() ? "" : it->second.state;
    const SlurmPhase phase = it == listed->end() ? SlurmPhase::kEnded : slurm_phase(state);
    if (phase == SlurmPhase::kWaiting) {
      if (slurm_never_starts(it->second.reason)) {
        scancel(t.slurm_id);
        store_.finish_failed(id, "Slurm job " + t.slurm_id + " cannot start: pending with reason " + it->second.reason +
                                     " (more CPUs or a longer time limit than the partition allows?); cancelled it");
        finished(id, t, "failed");
      }
      continue;
    }
    if (phase == SlurmPhase::kRunning) {
      if (!t.running) {
        store_.start(id);  // false when cancelled meanwhile: the scancel is on its way
        std::lock_guard lock(mutex_);
        if (auto mine = tracked_.find(id); mine != tracked_.end() && !mine->second.running) {
          mine->second.running = true;
          mine->second.since = std::chrono::steady_clock::now();
          ++running_count_;
        }
      }
      const std::string log = "slurm-" + t.slurm_id + ".log";
      if (const auto p = last_progress(job_dir(id) / log)) store_.set_progress(id, p->first, p->second);
      continue;
    }
    collect(id, t, state);
  }
}

void SlurmJobExecutor::take_up(const std::string& job_id) {
  const auto job = store_.get(job_id);
  if (!job) return;
  if (job->slurm_job_id) {  // submitted by an earlier server: re-attach
    std::lock_guard lock(mutex_);
    Tracked t{*job->slurm_job_id};
    t.running = job->status == status::kRunning;
    running_count_ += t.running;
    tracked_[job_id] = t;
    if (job->status == status::kDismissed) cancels_.insert(job_id);  // its scancel may not have been sent
    return;
  }
  if (job->status != status::kAccepted) return;  // cancelled while it waited for the monitor
  const fs::path dir = job_dir(job_id);
  fs::create_directories(dir);
  {
    std::ofstream spec(dir / "spec.json");
    spec << resolve_bed_from_job(job->process, nlohmann::json::parse(job->spec), store_, data_dir_).dump() << "\n";
    if (!spec) throw std::runtime_error("cannot write " + (dir / "spec.json").string());
  }
  const fs::path script = dir / "job.sbatch";
  std::ofstream(script) << slurm_job_script(config_, job_id, job->process, dir, data_dir_, job_timeout_);
  std::vector<std::string> command = config_.submit;
  command.push_back(script.string());
  const ProgramResult r = run_program(command);
  const std::string slurm_id = parse_submitted_id(r.output);
  if (r.status != 0 || slurm_id.empty())
    throw std::runtime_error(describe_command(command) + " exited with status " + std::to_string(r.status) + ": " +
                             trimmed(r.output));
  store_.set_slurm_job_id(job_id, slurm_id);
  std::lock_guard lock(mutex_);
  tracked_[job_id] = Tracked{slurm_id};
}

std::optional<std::map<std::string, SlurmJobState>> SlurmJobExecutor::query(const std::vector<std::string>& slurm_ids) {
  std::string list;
  for (const auto& s : slurm_ids) list += (list.empty() ? "" : ",") + s;
  std::vector<std::string> command = config_.queue;
  command.insert(command.end(), {"-h", "-j", list, "-o", "%i %T %r"});
  const ProgramResult r = run_program(command);
  std::map<std::string, SlurmJobState> listed;
  if (r.status != 0) {
    // squeue asked about one job slurmctld has purged (MinJobAge after its end) calls the id invalid;
    // with several ids it lists those it knows. Several and an error: ask one by one.
    if (r.output.find("Invalid job id") == std::string::npos) {
      std::cerr << "millkin-server: Slurm executor: " << describe_command(command) << " failed: " << trimmed(r.output)
                << std::endl;
      return std::nullopt;
    }
    if (slurm_ids.size() == 1) return listed;
    for (const auto& s : slurm_ids) {
      const auto one = query({s});
      if (!one) return std::nullopt;
      listed.insert(one->begin(), one->end());
    }
    return listed;
  }
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string id, state, reason;
    if (!(words >> id >> state)) continue;
    words >> reason;
    listed[id] = {state, reason};
  }
  return listed;
}

std::string SlurmJobExecutor::final_state_from_accounting(const std::string& slurm_id) {
  if (config_.accounting.empty()) return "";
  std::vector<std::string> command = config_.accounting;
  command.insert(command.end(), {"-n", "-X", "-P", "-j", slurm_id, "-o", "State"});
  try {
    const ProgramResult r = run_program(command);
    if (r.status != 0) return "";  // accounting is often not set up (scripts/slurm-local-cluster.sh has none)
    const std::string state = trimmed(r.output);
    return state.substr(0, state.find_first_of(" \n"));  // "CANCELLED by 0": the state word
  } catch (const std::exception&) {
    return "";
  }
}

void SlurmJobExecutor::collect(const std::string& job_id, const Tracked& t, const std::string& listed_state) {
  const auto job = store_.get(job_id);
  if (!job) {
    finished(job_id, t, "");
    return;
  }
  if (job->status == status::kDismissed) {
    store_.finish_cancelled(job_id);
    finished(job_id, t, "dismissed");
    return;
  }
  const fs::path dir = job_dir(job_id);
  const fs::path log = dir / ("slurm-" + t.slurm_id + ".log");
  const fs::path result = dir / ("result-" + t.slurm_id + ".json");
  const fs::path exit_file = dir / ("exit-" + t.slurm_id);
  const std::string exit_status = trimmed(read_text(exit_file));
  if (job->status == status::kAccepted) store_.start(job_id);  // it ran between two polls
  std::string end = "failed";
  if (exit_status == "0" && fs::exists(result)) {
    try {
      const ProcessResult r = process_result_from_json(nlohmann::json::parse(read_text(result)));
      end = store_job_result(store_, storage_, *store_.get(job_id), r) ? "successful" : "dismissed";
    } catch (const StorageRefused& e) {
      store_.finish_failed(job_id, for_users(e.what()));
    } catch (const std::exception& e) {
      store_.finish_failed(job_id, for_users("the result of Slurm job " + t.slurm_id + " (" + result.string() +
                                             ") is unreadable: " + e.what()));
    }
    if (end == "successful") {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
    finished(job_id, t, end);
    return;
  }
  const std::string state = listed_state.empty() ? final_state_from_accounting(t.slurm_id) : listed_state;
  std::string message;
  if (state == "TIMEOUT")
    message = "stopped: exceeded the server's job time limit of " + std::to_string(job_timeout_.count()) +
              " s (Slurm job " + t.slurm_id + " timed out)";
  else if (state == "CANCELLED" && exit_status.empty())
    message = "Slurm job " + t.slurm_id + " was cancelled outside the server";
  else {
    message = failure_from_log(log);
    if (message.empty())
      message = "Slurm job " + t.slurm_id + " ended" + (state.empty() ? "" : " (" + state + ")") +
                (exit_status.empty() ? " before its runner did" : " with status " + exit_status) + " and left no result";
  }
  store_.finish_failed(job_id, for_users(message + " [log: " + log.string() + " in the Slurm work directory]"));
  finished(job_id, t, end);
}

// What the job's message may say: files named in the work or data directory, programs by their names
// (the log, the runner and sbatch name them by where they are).
std::string SlurmJobExecutor::for_users(const std::string& message) const {
  std::vector<ServerRoot> roots = {{config_.work_root, "the Slurm work directory"}, {data_dir_, "the data directory"}};
  for (const auto* program : {&config_.submit, &config_.queue, &config_.cancel, &config_.accounting})
    if (!program->empty() && fs::path(program->front()).is_absolute()) roots.push_back({fs::path(program->front()).parent_path(), ""});
  if (fs::path(config_.millkin_run).is_absolute()) roots.push_back({fs::path(config_.millkin_run).parent_path(), ""});
  return without_server_paths(message, roots);
}

void SlurmJobExecutor::finished(const std::string& job_id, const Tracked& t, const std::string& end) {
  {
    std::lock_guard lock(mutex_);
    if (auto it = tracked_.find(job_id); it != tracked_.end()) {
      if (it->second.running) --running_count_;
      tracked_.erase(it);
    }
  }
  if (!end.empty())
    metrics_.job_finished(end, t.running ? std::chrono::duration<double>(std::chrono::steady_clock::now() - t.since).count() : 0.0);
}

}  // namespace millkin::server
