#include "study/slurm_executor.hpp"

#include <algorithm>
#include <chrono>
#include <iterator>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "common/run_program.hpp"
#include "dem/impact_record_json.hpp"

namespace millkin::study {

namespace fs = std::filesystem;

namespace {

std::string trimmed(std::string s) {
  const auto end = s.find_last_not_of(" \t\r\n");
  s.erase(end == std::string::npos ? 0 : end + 1);
  return s;
}

// The last non-empty line of a file (a task's log says there why it failed), or "" if none.
std::string last_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (!trimmed(line).empty()) last = trimmed(line);
  return last;
}

std::size_t results_present(const SlurmOptions& o, std::size_t n_tasks) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < n_tasks; ++k) n += fs::exists(o.work_dir / ("out_" + std::to_string(k) + ".json"));
  return n;
}

// Pending reasons under which a job never starts on its own: slurmctld (EnforcePartLimits=NO, the default)
// queues a request no node or partition can meet instead of refusing it at submission.
bool never_starts(const std::string& reason) {
  static const char* const hopeless[] = {"PartitionConfig", "PartitionNodeLimit", "PartitionTimeLimit",
                                         "BadConstraints", "InvalidAccount", "InvalidQOS",
                                         "AccountNotAllowed", "QOSNotAllowed", "DependencyNeverSatisfied"};
  return std::any_of(std::begin(hopeless), std::end(hopeless), [&](const char* h) { return reason == h; });
}

// Blocks until squeue lists no task of the job; cancels the job and throws Cancelled if ctx is cancelled,
// or a runtime_error if the job waits for a reason that never resolves.
void wait_for_job(const SlurmOptions& o, unsigned long job, std::size_t n_tasks, const JobContext& ctx) {
  const std::string id = std::to_string(job);
  std::vector<std::string> query = o.queue_command;
  query.insert(query.end(), {"-h", "-j", id, "-o", "%i %T %r"});
  std::vector<std::string> cancel = o.cancel_command;
  cancel.push_back(id);
  int failures_in_a_row = 0;
  for (;;) {
    if (ctx.cancelled()) {
      run_program(cancel);
      throw Cancelled();
    }
    const ProgramResult q = run_program(query);
    // A finished job is listed no more, and once slurmctld has purged it (MinJobAge) squeue calls its id invalid.
    if (q.status == 0 && trimmed(q.output).empty()) return;
    if (q.status != 0 && q.output.find("Invalid job id") != std::string::npos) return;
    if (q.status != 0 && ++failures_in_a_row >= 30)  // slurmctld briefly busy is fine, gone for a minute is not
      throw std::runtime_error(describe_command(query) + " failed 30 times in a row, last: " + trimmed(q.output));
    if (q.status == 0) failures_in_a_row = 0;
    std::istringstream listed(q.output);
    for (std::string task, state, reason; listed >> task >> state >> reason;)
      if (state == "PENDING" && never_starts(reason)) {
        run_program(cancel);
        throw std::runtime_error("Slurm job " + id + " (" + (o.work_dir / "job.sbatch").string() +
                                 ") cannot start: pending with reason " + reason +
                                 " (more CPUs per task or a longer time limit than the partition allows?); cancelled it");
      }
    const std::size_t done = results_present(o, n_tasks);
    ctx.report(static_cast<double>(done) / static_cast<double>(n_tasks),
               "Slurm job " + id + ": " + std::to_string(done) + " of " + std::to_string(n_tasks) + " results");
    std::this_thread::sleep_for(std::chrono::duration<double>(o.poll_seconds));
  }
}

bool is_job_name(const std::string& s) {
  return is_slurm_partition(s);  // the same safe alphabet and length
}

}  // namespace

unsigned long parse_job_id(const std::string& submit_output) {
  std::istringstream lines(submit_output);
  std::string line, last;
  while (std::getline(lines, line))
    if (!trimmed(line).empty()) last = trimmed(line);
  // "Submitted batch job 42" or --parsable's "42" / "42;cluster": the last word, before any ';'.
  std::string word = last.substr(last.find_last_of(" \t") == std::string::npos ? 0 : last.find_last_of(" \t") + 1);
  word = word.substr(0, word.find(';'));
  if (word.empty() || word.size() > 18 || word.find_first_not_of("0123456789") != std::string::npos) return 0;
  return std::stoul(word);
}

dem::ImpactRecord decode_impact_summary(const nlohmann::json& summary) {
  if (!summary.contains("impact_record"))
    throw std::invalid_argument("dem-impact summary has no 'impact_record' member");
  return dem::impact_record_from_json(summary.at("impact_record"));
}

nlohmann::json array_task_scene(const nlohmann::json& scene) {
  nlohmann::json task = scene;
  task["record"]["impact_record"] = true;
  return task;
}

SlurmOptions slurm_options(const SlurmHost& host, const SlurmJobSettings& job, const fs::path& work_dir) {
  SlurmOptions o;
  o.work_dir = work_dir;
  o.millkin_run = host.millkin_run;
  o.submit_command = host.submit;
  o.queue_command = host.queue;
  o.cancel_command = host.cancel;
  o.partition = job.partition.empty() ? host.default_partition : job.partition;
  o.time_limit = job.time_limit;
  o.cpus_per_task = job.cpus_per_task;
  o.max_concurrent = job.max_concurrent;
  return o;
}

std::string sbatch_script(const SlurmOptions& o, std::size_t n_tasks) {
  if (n_tasks == 0) throw std::invalid_argument("sbatch_script: an array of zero tasks");
  // The spec's reader checks these already; the script is where a stray newline would do harm, so again.
  if (!is_slurm_time_limit(o.time_limit)) throw std::invalid_argument("sbatch_script: bad time limit '" + o.time_limit + "'");
  if (!o.partition.empty() && !is_slurm_partition(o.partition))
    throw std::invalid_argument("sbatch_script: bad partition name '" + o.partition + "'");
  if (!is_job_name(o.job_name)) throw std::invalid_argument("sbatch_script: bad job name '" + o.job_name + "'");
  for (const char c : o.work_dir.string() + o.millkin_run)
    if (c == '\'' || c == '\n') throw std::invalid_argument("Slurm work_dir / millkin_run must not contain quotes or newlines");
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Generated by millkin's study: one array task per DEM impact.\n"
    << "#SBATCH --job-name=" << o.job_name << "\n"
    << "#SBATCH --array=0-" << n_tasks - 1;
  if (o.max_concurrent > 0) s << "%" << o.max_concurrent;
  s << "\n"
    << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --time=" << o.time_limit << "\n"
    << "#SBATCH --output=" << (o.work_dir / "log_%a.txt").string() << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  s << "set -euo pipefail\n"
    << "export OMP_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\"\n"
    << "cd '" << o.work_dir.string() << "'\n"
    << "K=\"${SLURM_ARRAY_TASK_ID}\"\n"
    // Written to a temporary name first: a task killed half-way leaves no out_K.json to be mistaken for a result.
    << "'" << o.millkin_run << "' dem-impact \"task_${K}.json\" --json \"out_${K}.json.part\" --quiet\n"
    << "mv \"out_${K}.json.part\" \"out_${K}.json\"\n";
  return s.str();
}

fs::path write_array_job(const SlurmOptions& o, const std::vector<ImpactTask>& tasks) {
  const std::string script_text = sbatch_script(o, tasks.size());  // checks the options before any file is written
  fs::create_directories(o.work_dir);
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    fs::remove(o.work_dir / ("out_" + std::to_string(k) + ".json"));  // never collect a stale result
    std::ofstream(o.work_dir / ("task_" + std::to_string(k) + ".json")) << array_task_scene(tasks[k].scene).dump(1) << "\n";
  }
  nlohmann::json index = nlohmann::json::array();
  for (const auto& t : tasks) index.push_back(t.id);
  std::ofstream(o.work_dir / "tasks.json") << index.dump(1) << "\n";
  const fs::path script = o.work_dir / "job.sbatch";
  std::ofstream(script) << script_text;
  return script;
}

std::vector<dem::ImpactRecord> collect_array_results(const SlurmOptions& o, const std::vector<ImpactTask>& tasks,
                                                     const ResultDecoder& decode) {
  std::vector<dem::ImpactRecord> records;
  records.reserve(tasks.size());
  std::vector<std::string> failures;
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    const fs::path out = o.work_dir / ("out_" + std::to_string(k) + ".json");
    const fs::path log = o.work_dir / ("log_" + std::to_string(k) + ".txt");
    const std::string where = "array task " + std::to_string(k) + " (" + tasks[k].id + "), see " + log.string();
    std::ifstream in(out);
    if (!in) {
      const std::string why = last_line(log);
      failures.push_back("no result from " + where + (why.empty() ? "" : ": " + why));
      continue;
    }
    try {
      records.push_back(decode(nlohmann::json::parse(in)));
    } catch (const std::exception& e) {
      failures.push_back("unreadable result from " + where + ": " + e.what());
    }
  }
  if (!failures.empty()) {
    std::string message = std::to_string(failures.size()) + " of " + std::to_string(tasks.size()) + " array tasks failed";
    constexpr std::size_t kShown = 5;  // a whole failed array would be a wall of text
    for (std::size_t i = 0; i < std::min(failures.size(), kShown); ++i) message += "\n  " + failures[i];
    if (failures.size() > kShown) message += "\n  … and " + std::to_string(failures.size() - kShown) + " more";
    throw std::runtime_error(message);
  }
  return records;
}

SlurmExecutor::SlurmExecutor(SlurmOptions options, ResultDecoder decode)
    : options_(std::move(options)), decode_(std::move(decode)) {
  // The script cd's there and the logs are named from there: a relative path would depend on every cwd.
  options_.work_dir = fs::absolute(options_.work_dir);
}

std::size_t SlurmExecutor::parallelism() const {
  return options_.max_concurrent > 0 ? static_cast<std::size_t>(options_.max_concurrent) : 64;
}

std::vector<dem::ImpactRecord> SlurmExecutor::run(const std::vector<ImpactTask>& tasks, const JobContext& ctx) {
  if (tasks.empty()) return {};
  ctx.throw_if_cancelled();
  const fs::path script = write_array_job(options_, tasks);
  std::vector<std::string> command = options_.submit_command;
  command.push_back(script.string());
  const ProgramResult submitted = run_program(command);
  const unsigned long job = parse_job_id(submitted.output);
  // With a job id, a non-zero status is `sbatch --wait` reporting a failed task: the collection names it.
  if (job == 0 && submitted.status != 0)
    throw std::runtime_error("'" + describe_command(command) + "' failed with status " + std::to_string(submitted.status) + ": " +
                             trimmed(submitted.output));
  if (job != 0) {
    ctx.report(0.0, "submitted Slurm job " + std::to_string(job) + " (" + std::to_string(tasks.size()) + " array tasks)");
    wait_for_job(options_, job, tasks.size(), ctx);
  }
  auto records = collect_array_results(options_, tasks, decode_);
  ctx.report(1.0, "collected Slurm array results");
  return records;
}

}  // namespace millkin::study
