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
#include "study/packing_groups.hpp"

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
void wait_for_jobs(const SlurmOptions& o, const std::vector<unsigned long>& jobs, std::size_t n_tasks,
                   const JobContext& ctx) {
  std::string id;  // squeue -j takes a comma-separated list
  for (const auto j : jobs) {
    if (!id.empty()) id += ',';
    id += std::to_string(j);
  }
  std::vector<std::string> query = o.queue_command;
  query.insert(query.end(), {"-h", "-j", id, "-o", "%i %T %r"});
  std::vector<std::string> cancel = o.cancel_command;
  for (const auto j : jobs) cancel.push_back(std::to_string(j));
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
        const std::string why = reason == "DependencyNeverSatisfied"
                                    ? "a settle task it depends on failed (see settle_log_*.txt there)"
                                    : "more CPUs per task or a longer time limit than the partition allows?";
        throw std::runtime_error("Slurm job " + task + " (" + o.work_dir.string() + ") cannot start: pending with reason " +
                                 reason + " (" + why + "); cancelled it");
      }
    const std::size_t done = results_present(o, n_tasks);
    ctx.report(static_cast<double>(done) / static_cast<double>(n_tasks),
               "Slurm job " + id + ": " + std::to_string(done) + " of " + std::to_string(n_tasks) + " results");
    // (a settle array's tasks leave no out_K.json: progress counts impacts)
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

namespace {

// The #SBATCH header and set-up every array script shares: ARRAY is Slurm's --array spec (a range or a
// list), OUTPUT Slurm's log of each task (in the work directory), DEPENDENCY empty or e.g. "aftercorr:42".
std::string script_head(const SlurmOptions& o, const std::string& purpose, const std::string& array,
                        const std::string& output, const std::string& dependency) {
  // The spec's reader checks these already; the script is where a stray newline would do harm, so again.
  if (!is_slurm_time_limit(o.time_limit)) throw std::invalid_argument("sbatch_script: bad time limit '" + o.time_limit + "'");
  if (!o.partition.empty() && !is_slurm_partition(o.partition))
    throw std::invalid_argument("sbatch_script: bad partition name '" + o.partition + "'");
  if (!is_job_name(o.job_name)) throw std::invalid_argument("sbatch_script: bad job name '" + o.job_name + "'");
  for (const char c : o.work_dir.string() + o.millkin_run)
    if (c == '\'' || c == '\n') throw std::invalid_argument("Slurm work_dir / millkin_run must not contain quotes or newlines");
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Generated by millkin's study: " << purpose << ".\n"
    << "#SBATCH --job-name=" << o.job_name << "\n"
    << "#SBATCH --array=" << array;
  if (o.max_concurrent > 0) s << "%" << o.max_concurrent;
  s << "\n"
    << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --time=" << o.time_limit << "\n"
    << "#SBATCH --output=" << (o.work_dir / output).string() << "\n";
  if (!dependency.empty()) s << "#SBATCH --dependency=" << dependency << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  s << "set -euo pipefail\n"
    << "export OMP_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\"\n"
    << "cd '" << o.work_dir.string() << "'\n";
  return s.str();
}

// Runs IN (a dem-impact scene) with its summary to OUT, written to a temporary name first: a task killed
// half-way leaves no OUT to be mistaken for a result.
std::string run_line(const SlurmOptions& o, const std::string& in, const std::string& out) {
  return "'" + o.millkin_run + "' dem-impact \"" + in + "\" --json \"" + out + ".part\" --quiet\n" + "mv \"" + out +
         ".part\" \"" + out + "\"\n";
}

}  // namespace

std::string sbatch_script(const SlurmOptions& o, std::size_t n_tasks) {
  if (n_tasks == 0) throw std::invalid_argument("sbatch_script: an array of zero tasks");
  return script_head(o, "one array task per DEM impact", "0-" + std::to_string(n_tasks - 1), "log_%a.txt", "") +
         "K=\"${SLURM_ARRAY_TASK_ID}\"\n" + run_line(o, "task_${K}.json", "out_${K}.json");
}

std::string settle_script(const SlurmOptions& o, std::size_t n_packings) {
  if (n_packings == 0) throw std::invalid_argument("settle_script: an array of zero packings");
  return script_head(o, "one array task per packing, settling it into the bed cache",
                     "0-" + std::to_string(n_packings - 1), "settle_log_%a.txt", "") +
         "P=\"${SLURM_ARRAY_TASK_ID}\"\n" + run_line(o, "settle_${P}.json", "settled_${P}.json");
}

std::string rank_script(const SlurmOptions& o, std::size_t rank,
                        const std::vector<std::pair<std::size_t, std::size_t>>& packing_and_task, unsigned long settle_job) {
  if (packing_and_task.empty()) throw std::invalid_argument("rank_script: an array of zero tasks");
  std::string array, table;
  for (const auto& [p, k] : packing_and_task) {
    if (!array.empty()) array += ',';
    array += std::to_string(p);
    table += " [" + std::to_string(p) + "]=" + std::to_string(k);
  }
  const std::string r = std::to_string(rank);
  return script_head(o, "impact " + r + " of every packing (array index = packing), after its settle task", array,
                     "rank_" + r + "_log_%a.txt", "aftercorr:" + std::to_string(settle_job)) +
         "declare -a TASK_OF=(" + table + " )\n" + "K=\"${TASK_OF[${SLURM_ARRAY_TASK_ID}]}\"\n" +
         "exec >\"log_${K}.txt\" 2>&1\n" + run_line(o, "task_${K}.json", "out_${K}.json");
}

nlohmann::json settle_task_scene(const nlohmann::json& scene) {
  nlohmann::json task = scene;
  task["end"] = {{"max_steps", 1}};
  task.erase("record");  // the defaults: nothing recorded that the settle task would have to write
  return task;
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

void take_array_results(const SlurmOptions& o, const std::vector<ImpactTask>& tasks, const ResultDecoder& decode,
                        const RecordSink& take) {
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
    dem::ImpactRecord record;
    try {
      record = decode(nlohmann::json::parse(in));
    } catch (const std::exception& e) {
      failures.push_back("unreadable result from " + where + ": " + e.what());
      continue;
    }
    take(k, std::move(record));
  }
  if (!failures.empty()) {
    std::string message = std::to_string(failures.size()) + " of " + std::to_string(tasks.size()) + " array tasks failed";
    constexpr std::size_t kShown = 5;  // a whole failed array would be a wall of text
    for (std::size_t i = 0; i < std::min(failures.size(), kShown); ++i) message += "\n  " + failures[i];
    if (failures.size() > kShown) message += "\n  … and " + std::to_string(failures.size() - kShown) + " more";
    throw std::runtime_error(message);
  }
}

std::vector<dem::ImpactRecord> collect_array_results(const SlurmOptions& o, const std::vector<ImpactTask>& tasks,
                                                     const ResultDecoder& decode) {
  std::vector<dem::ImpactRecord> records(tasks.size());
  take_array_results(o, tasks, decode, [&](std::size_t k, dem::ImpactRecord&& r) { records[k] = std::move(r); });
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

std::vector<unsigned long> SlurmExecutor::submit_settle_then_impacts(const std::vector<ImpactTask>& tasks,
                                                                     const JobContext& ctx) {
  const PackingGroups g = packing_groups(tasks);
  write_array_job(options_, tasks);  // task_K.json (and the one-array script, not submitted)
  for (std::size_t p = 0; p < g.packings(); ++p) {
    fs::remove(options_.work_dir / ("settled_" + std::to_string(p) + ".json"));
    std::ofstream(options_.work_dir / ("settle_" + std::to_string(p) + ".json"))
        << settle_task_scene(tasks[g.first[p]].scene).dump(1) << "\n";
  }
  auto submit = [&](const std::string& name, const std::string& text) {
    const fs::path script = options_.work_dir / name;
    std::ofstream(script) << text;
    std::vector<std::string> command = options_.submit_command;
    command.push_back(script.string());
    const ProgramResult submitted = run_program(command);
    const unsigned long job = parse_job_id(submitted.output);
    if (job == 0)  // a dependency needs the id: a submit command that waits and prints none cannot chain
      throw std::runtime_error("'" + describe_command(command) + "' gave no job id (status " +
                               std::to_string(submitted.status) + "): " + trimmed(submitted.output));
    return job;
  };
  std::vector<unsigned long> jobs{submit("settle.sbatch", settle_script(options_, g.packings()))};
  std::vector<std::vector<std::pair<std::size_t, std::size_t>>> by_rank;
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    if (g.rank[k] >= by_rank.size()) by_rank.resize(g.rank[k] + 1);
    by_rank[g.rank[k]].emplace_back(g.packing[k], k);
  }
  for (std::size_t r = 0; r < by_rank.size(); ++r)
    jobs.push_back(submit("rank_" + std::to_string(r) + ".sbatch", rank_script(options_, r, by_rank[r], jobs.front())));
  ctx.report(0.0, "submitted Slurm jobs: settle array " + std::to_string(jobs.front()) + " (" +
                      std::to_string(g.packings()) + " packings), then " + std::to_string(by_rank.size()) +
                      " impact arrays (" + std::to_string(tasks.size()) + " impacts)");
  return jobs;
}

void SlurmExecutor::run_each(const std::vector<ImpactTask>& tasks, const RecordSink& take, const JobContext& ctx) {
  if (tasks.empty()) return;
  ctx.throw_if_cancelled();
  if (packing_groups(tasks).any_shared()) {
    wait_for_jobs(options_, submit_settle_then_impacts(tasks, ctx), tasks.size(), ctx);
    take_array_results(options_, tasks, decode_, take);
    ctx.report(1.0, "collected Slurm array results");
    return;
  }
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
    wait_for_jobs(options_, {job}, tasks.size(), ctx);
  }
  take_array_results(options_, tasks, decode_, take);
  ctx.report(1.0, "collected Slurm array results");
}

}  // namespace millkin::study
